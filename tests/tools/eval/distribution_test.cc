// gnss_stats_distribution: the summary figures of a handful of values.
#include "tools/eval/distribution.h"

#include <cmath>

#include <gtest/gtest.h>

namespace gvo::tools {
namespace {

TEST(GnssStatsSynthetic, DistributionFigures) {
  const Distribution d = Summarise({4, -1, 3, -2, 10});
  EXPECT_EQ(d.count, 5u);
  EXPECT_DOUBLE_EQ(d.median, 3.0);
  EXPECT_DOUBLE_EQ(d.median_abs, 3.0);
  EXPECT_DOUBLE_EQ(d.p90, 7.6);  // between 4 and 10
  EXPECT_DOUBLE_EQ(d.rms, std::sqrt(130.0 / 5.0));
  EXPECT_TRUE(std::isnan(Summarise({}).median));
}

}  // namespace
}  // namespace gvo::tools
