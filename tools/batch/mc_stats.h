// Statistics of Monte Carlo runs and of paired comparisons (`gvo run --seeds`,
// `gvo compare`).
//
// The mean and its Student-t interval are gvo::MeanConfidence (sensors/common/statistics.h).
//
// Paired: for the same seeds on both sides, the differences d_i = candidate_i
// - baseline_i; their mean and Student-t interval, and the exact two-sided
// sign test: ties (d_i == 0) are dropped, and p = min(1, 2 P(X <= min(n+, n-)))
// with X ~ Binomial(n+ + n-, 1/2).
#pragma once

#include <cstddef>
#include <vector>

#include "sensors/common/statistics.h"

namespace gvo::tools {

// Exact two-sided sign-test p-value for n_pos positive and n_neg negative differences (1 for none).
double SignTestP(size_t n_pos, size_t n_neg);

struct PairedStats {
  MeanCi diff;               // of candidate - baseline
  size_t n_pos = 0, n_neg = 0, n_tied = 0;
  double sign_p = 1.0;       // exact two-sided sign test
};

// Paired statistics of candidate - baseline; the two vectors have the same size (std::invalid_argument otherwise).
PairedStats Paired(const std::vector<double>& baseline, const std::vector<double>& candidate, double level = 0.95);

}  // namespace gvo::tools
