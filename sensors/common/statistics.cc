#include "sensors/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>

namespace gvo {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

double QuantileSorted(const std::vector<double>& v, double p) {
  if (v.empty()) return kNaN;
  const double h = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(h));
  if (i + 1 >= v.size()) return v.back();
  const double f = h - static_cast<double>(i);
  return (1.0 - f) * v[i] + f * v[i + 1];
}

double Quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return QuantileSorted(v, p);
}

double Median(std::vector<double> v) { return Quantile(std::move(v), 0.5); }

double NearestQuantile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::floor(p * (v.size() - 1) + 0.5)));
  return v[i];
}

double StudentTCdf(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("StudentTCdf: dof must be > 0");
  if (std::isnan(t)) return kNaN;
  return boost::math::cdf(boost::math::students_t_distribution<double>(dof), t);
}

double StudentTQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0)) throw std::invalid_argument("StudentTQuantile: need 0 < p < 1, dof > 0");
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

MeanCi MeanConfidence(const std::vector<double>& x, double level) {
  if (!(level > 0.0 && level < 1.0)) throw std::invalid_argument("MeanConfidence: need 0 < level < 1");
  MeanCi r;
  double sum = 0.0;
  for (double v : x)
    if (std::isfinite(v)) {
      sum += v;
      ++r.n;
    }
  r.mean = r.n ? sum / r.n : kNaN;
  r.sd = r.half = r.lo = r.hi = kNaN;
  if (r.n < 2) return r;
  double ss = 0.0;
  for (double v : x)
    if (std::isfinite(v)) ss += (v - r.mean) * (v - r.mean);
  r.sd = std::sqrt(ss / (r.n - 1));
  r.half = StudentTQuantile(0.5 * (1.0 + level), static_cast<double>(r.n - 1)) * r.sd / std::sqrt(double(r.n));
  r.lo = r.mean - r.half;
  r.hi = r.mean + r.half;
  return r;
}

}  // namespace gvo
