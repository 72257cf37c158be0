// Statistics of Monte Carlo runs and of paired comparisons (`gvo run --seeds`,
// `gvo compare`).
//
// MeanConfidence: the sample mean and a two-sided Student-t confidence
// interval, mean +- t_{(1+level)/2, n-1} s / sqrt(n) (s: the sample standard
// deviation, n - 1 in the denominator). One sample has no interval (NaN).
//
// Paired: for the same seeds on both sides, the differences d_i = candidate_i
// - baseline_i; their mean and Student-t interval, and the exact two-sided
// sign test: ties (d_i == 0) are dropped, and p = min(1, 2 P(X <= min(n+, n-)))
// with X ~ Binomial(n+ + n-, 1/2).
#pragma once

#include <cstddef>
#include <vector>

namespace gvo::tools {

// The p-quantile of Student's t distribution with `dof` degrees of freedom
// (0 < p < 1, dof > 0), from its CDF (the regularized incomplete beta function)
// by bisection to 1e-12 relative.
double StudentTQuantile(double p, double dof);
// The CDF of Student's t distribution.
double StudentTCdf(double t, double dof);

struct MeanCi {
  size_t n = 0;
  double mean = 0.0;  // NaN when n == 0
  double sd = 0.0;    // sample standard deviation; NaN when n < 2
  double lo = 0.0, hi = 0.0;  // the interval; NaN when n < 2
};

// Mean and two-sided `level` (e.g. 0.95) Student-t interval of the finite values.
MeanCi MeanConfidence(const std::vector<double>& x, double level = 0.95);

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
