// Sample statistics that the estimator and the tools share: quantiles, the median, and
// the mean with its Student-t confidence interval (Student's t from Boost.Math).
//
// Quantile is the linear interpolation between order statistics that Hyndman and Fan
// (1996, "Sample quantiles in statistical packages", The American Statistician 50(4))
// call type 7, the default of R and NumPy: with the n values sorted, x(h) at
// h = p (n - 1), interpolated as (1 - f) x[floor h] + f x[floor h + 1]. Its p = 0.5 is the
// median (the mean of the two middle values for even n, exactly). NearestQuantile takes the
// sample at the nearest position instead, round(p (n - 1)) with halves rounded up: a sample
// itself, as a robust test wants (the TDCP slip test compares with a value that occurred).
#pragma once

#include <cstddef>
#include <vector>

namespace gvo {

// The p-quantile (0 <= p <= 1) of values sorted ascending (type 7); NaN for none.
double QuantileSorted(const std::vector<double>& sorted, double p);
// The same of unsorted values.
double Quantile(std::vector<double> values, double p);
// Quantile(values, 0.5).
double Median(std::vector<double> values);
// The sample at position round(p (n - 1)) of the sorted values; NaN for none.
double NearestQuantile(std::vector<double> values, double p);

// Student's t distribution with dof > 0 degrees of freedom: the CDF and the p-quantile
// (0 < p < 1). Bad arguments throw std::invalid_argument.
double StudentTCdf(double t, double dof);
double StudentTQuantile(double p, double dof);

struct MeanCi {
  size_t n = 0;
  double mean = 0.0;          // NaN when n == 0
  double sd = 0.0;            // sample standard deviation (n - 1); NaN when n < 2
  double half = 0.0;          // its half-width t s / sqrt(n); NaN when n < 2
  double lo = 0.0, hi = 0.0;  // the interval, mean -+ half; NaN when n < 2
};

// The mean of the finite values and its two-sided `level` (0 < level < 1) Student-t
// interval, mean +- t_{(1 + level) / 2, n - 1} s / sqrt(n).
MeanCi MeanConfidence(const std::vector<double>& values, double level = 0.95);

}  // namespace gvo
