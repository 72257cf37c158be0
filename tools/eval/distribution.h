// The distribution summary that the quality reports share (gvo gnss-stats, gvo image-stats):
// count, mean, RMS, median, median |x|, p10, p90, min and max of a set of values.
//
// The median and percentiles are gvo::Quantile's (sensors/common/statistics.h: linear
// between order statistics, the median of an even count the mean of the two middle values);
// figures over no values are NaN.
#pragma once

#include <cstddef>
#include <vector>

namespace gvo::tools {

// Summary of a set of values. NaN figures when count == 0.
struct Distribution {
  size_t count = 0;
  double mean = 0, rms = 0, median = 0, median_abs = 0, p10 = 0, p90 = 0, min = 0, max = 0;
};
Distribution Summarise(std::vector<double> values);

}  // namespace gvo::tools
