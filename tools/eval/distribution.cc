#include "tools/eval/distribution.h"

#include <algorithm>
#include <cmath>

#include "sensors/common/statistics.h"
#include "sensors/gnss/observation.h"  // kNaN

namespace gvo::tools {

using gnss::kNaN;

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
  d.median = QuantileSorted(v, 0.5);
  d.p10 = QuantileSorted(v, 0.1);
  d.p90 = QuantileSorted(v, 0.9);
  d.min = v.front();
  d.max = v.back();
  for (double& x : v) x = std::fabs(x);
  std::sort(v.begin(), v.end());
  d.median_abs = QuantileSorted(v, 0.5);
  return d;
}

}  // namespace gvo::tools
