#include "tools/batch/mc_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gvo::tools {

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
