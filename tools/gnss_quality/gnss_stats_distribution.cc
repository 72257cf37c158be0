#include "tools/gnss_quality/gnss_stats_distribution.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/observation.h"  // kNaN

namespace gvo::tools {

using gnss::kNaN;

double Percentile(const std::vector<double>& v, double pct) {
  if (v.empty()) return kNaN;
  const double pos = pct / 100.0 * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return v.back();
  const double f = pos - static_cast<double>(i);
  return v[i] + f * (v[i + 1] - v[i]);
}

Distribution Summarise(std::vector<double> v) {
  Distribution d;
  d.count = v.size();
  if (v.empty()) {
    d.mean = d.rms = d.median = d.median_abs = d.p10 = d.p90 = d.min = d.max = kNaN;
    return d;
  }
  std::sort(v.begin(), v.end());
  double sum = 0, sq = 0;
  for (double x : v) sum += x, sq += x * x;
  const double n = static_cast<double>(v.size());
  d.mean = sum / n;
  d.rms = std::sqrt(sq / n);
  d.median = Percentile(v, 50.0);
  d.p10 = Percentile(v, 10.0);
  d.p90 = Percentile(v, 90.0);
  d.min = v.front();
  d.max = v.back();
  for (double& x : v) x = std::fabs(x);
  std::sort(v.begin(), v.end());
  d.median_abs = Percentile(v, 50.0);
  return d;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return Percentile(v, 50.0);
}

}  // namespace gvo::tools
