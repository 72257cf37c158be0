// The shared sample statistics against published values: quantiles against the worked
// values of R's and NumPy's default (Hyndman and Fan type 7), Student's t against the
// NIST table, the mean's interval against a hand computation.
#include "sensors/common/statistics.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace gvo {
namespace {

// Hyndman and Fan (1996), "Sample quantiles in statistical packages", The American
// Statistician 50(4), definition 7 (R's quantile(type = 7), NumPy's percentile default):
// quantile(c(1, 2, 3, 4), c(0.25, 0.5, 0.9)) is 1.75, 2.5, 3.7 in R 4.x.
TEST(Statistics, QuantileIsHyndmanFanType7) {
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 1.0), 4.0);
  // the median of an odd count is the middle value, of an even count the mean of the two
  EXPECT_EQ(Median({5, 1, 3}), 3.0);
  EXPECT_EQ(Median({0.1, 0.7}), 0.5 * (0.1 + 0.7));
  EXPECT_EQ(QuantileSorted({7.0}, 0.3), 7.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

// The nearest sample: position round(p (n - 1)), halves up, so always a sample.
TEST(Statistics, NearestQuantileIsASample) {
  EXPECT_EQ(NearestQuantile({4, 1, 3, 2}, 0.5), 3.0);   // position 1.5 -> 2
  EXPECT_EQ(NearestQuantile({4, 1, 3, 2}, 0.25), 2.0);  // position 0.75 -> 1
  EXPECT_EQ(NearestQuantile({4, 1, 3, 2}, 0.95), 4.0);  // position 2.85 -> 3
  EXPECT_EQ(NearestQuantile({5, 1, 3}, 0.5), 3.0);
  EXPECT_TRUE(std::isnan(NearestQuantile({}, 0.5)));
}

// Upper critical values t_{1-a, nu} of Student's t distribution, from the table of the
// NIST/SEMATECH e-Handbook of Statistical Methods, sec. 1.3.6.7.2 ("Critical Values of the
// Student's t Distribution"), given to 3 decimals.
TEST(Statistics, StudentTQuantileMatchesTheNistTable) {
  struct Row {
    double nu, p, t;
  };
  for (const Row& r : {Row{1, 0.975, 12.706}, Row{2, 0.975, 4.303}, Row{3, 0.975, 3.182}, Row{4, 0.975, 2.776},
                       Row{5, 0.975, 2.571}, Row{10, 0.975, 2.228}, Row{14, 0.975, 2.145}, Row{30, 0.975, 2.042},
                       Row{60, 0.975, 2.000}, Row{100, 0.975, 1.984}, Row{1, 0.95, 6.314}, Row{10, 0.95, 1.812},
                       Row{3, 0.999, 10.215}, Row{20, 0.995, 2.845}})
    EXPECT_NEAR(StudentTQuantile(r.p, r.nu), r.t, 5e-4) << "nu " << r.nu << " p " << r.p;
  // the same table's infinite row: the normal quantile 1.960
  EXPECT_NEAR(StudentTQuantile(0.975, 1e7), 1.960, 5e-4);
  EXPECT_NEAR(StudentTQuantile(0.025, 10), -2.228, 5e-4);
  EXPECT_EQ(StudentTQuantile(0.5, 3), 0.0);
  EXPECT_NEAR(StudentTCdf(2.228, 10), 0.975, 5e-5);
  EXPECT_NEAR(StudentTCdf(-12.706, 1), 0.025, 5e-5);
  EXPECT_THROW(StudentTQuantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(StudentTQuantile(0.9, 0), std::invalid_argument);
  EXPECT_THROW(StudentTCdf(1.0, -1), std::invalid_argument);
}

TEST(Statistics, MeanConfidenceIsTheStudentTInterval) {
  // {1, 2, 3, 4, 5}: mean 3, s = sqrt(2.5); t_{0.975, 4} = 2.776 (NIST table above)
  const MeanCi c = MeanConfidence({1, 2, 3, 4, 5});
  EXPECT_EQ(c.n, 5u);
  EXPECT_DOUBLE_EQ(c.mean, 3.0);
  EXPECT_NEAR(c.sd, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(c.half, 2.776 * std::sqrt(2.5) / std::sqrt(5.0), 1e-3);
  EXPECT_EQ(c.hi, c.mean + c.half);
  EXPECT_EQ(c.lo, c.mean - c.half);
  // NaN and infinite values are left out; one sample has no interval
  const MeanCi one = MeanConfidence({2.0, NAN, INFINITY});
  EXPECT_EQ(one.n, 1u);
  EXPECT_EQ(one.mean, 2.0);
  EXPECT_TRUE(std::isnan(one.lo) && std::isnan(one.hi) && std::isnan(one.sd) && std::isnan(one.half));
  EXPECT_TRUE(std::isnan(MeanConfidence({}).mean));
  EXPECT_THROW(MeanConfidence({1, 2}, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace gvo
