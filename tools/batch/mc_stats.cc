#include "tools/batch/mc_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gvo::tools {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The continued fraction of the regularized incomplete beta function I_x(a, b)
// (modified Lentz evaluation), valid for x < (a + 1) / (a + b + 2).
double BetaFraction(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double f = d;
  for (int m = 1; m <= 1000; ++m) {
    // even step
    double num = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
    d = 1.0 + num * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + num / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    f *= d * c;
    // odd step
    num = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
    d = 1.0 + num * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + num / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double step = d * c;
    f *= step;
    if (std::fabs(step - 1.0) < 1e-15) break;
  }
  return f;
}

double RegularizedBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                                b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * BetaFraction(a, b, x) / a;
  return 1.0 - front * BetaFraction(b, a, 1.0 - x) / b;
}

}  // namespace

double StudentTCdf(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("StudentTCdf: dof must be > 0");
  if (std::isnan(t)) return kNaN;
  const double x = dof / (dof + t * t);
  const double tail = 0.5 * RegularizedBeta(0.5 * dof, 0.5, x);  // P(T > |t|)
  return t >= 0.0 ? 1.0 - tail : tail;
}

double StudentTQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0)) throw std::invalid_argument("StudentTQuantile: need 0 < p < 1, dof > 0");
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -StudentTQuantile(1.0 - p, dof);
  double lo = 0.0, hi = 1.0;
  while (StudentTCdf(hi, dof) < p && hi < 1e12) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (StudentTCdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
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
  r.sd = r.lo = r.hi = kNaN;
  if (r.n < 2) return r;
  double ss = 0.0;
  for (double v : x)
    if (std::isfinite(v)) ss += (v - r.mean) * (v - r.mean);
  r.sd = std::sqrt(ss / (r.n - 1));
  const double h = StudentTQuantile(0.5 * (1.0 + level), static_cast<double>(r.n - 1)) * r.sd / std::sqrt(double(r.n));
  r.lo = r.mean - h;
  r.hi = r.mean + h;
  return r;
}

double SignTestP(size_t n_pos, size_t n_neg) {
  const size_t n = n_pos + n_neg, k = std::min(n_pos, n_neg);
  if (n == 0) return 1.0;
  // P(X <= k) for X ~ Binomial(n, 1/2), summed in logs
  double sum = 0.0;
  for (size_t i = 0; i <= k; ++i)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0));
  return std::min(1.0, 2.0 * sum);
}

PairedStats Paired(const std::vector<double>& baseline, const std::vector<double>& candidate, double level) {
  if (baseline.size() != candidate.size()) throw std::invalid_argument("Paired: the two sides differ in size");
  std::vector<double> d;
  PairedStats r;
  for (size_t i = 0; i < baseline.size(); ++i) {
    const double di = candidate[i] - baseline[i];
    if (!std::isfinite(di)) continue;
    d.push_back(di);
    if (di > 0.0) ++r.n_pos;
    else if (di < 0.0) ++r.n_neg;
    else ++r.n_tied;
  }
  r.diff = MeanConfidence(d, level);
  r.sign_p = SignTestP(r.n_pos, r.n_neg);
  return r;
}

}  // namespace gvo::tools
