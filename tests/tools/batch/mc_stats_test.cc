#include "tools/batch/mc_stats.h"

#include <cmath>

#include <gtest/gtest.h>

namespace gvo::tools {
namespace {

// Upper critical values t_{1-a, nu} of Student's t distribution, from the table
// of the NIST/SEMATECH e-Handbook of Statistical Methods, sec. 1.3.6.7.2
// ("Critical Values of the Student's t Distribution"), given to 3 decimals.
TEST(McStats, StudentTQuantileMatchesTheNistTable) {
  struct Row {
    double nu, p, t;
  };
  for (const Row& r : {Row{1, 0.975, 12.706}, Row{2, 0.975, 4.303}, Row{4, 0.975, 2.776}, Row{5, 0.975, 2.571},
                       Row{10, 0.975, 2.228}, Row{30, 0.975, 2.042}, Row{100, 0.975, 1.984}, Row{1, 0.95, 6.314},
                       Row{10, 0.95, 1.812}, Row{3, 0.999, 10.215}, Row{20, 0.995, 2.845}})
    EXPECT_NEAR(StudentTQuantile(r.p, r.nu), r.t, 5e-4) << "nu " << r.nu << " p " << r.p;
  // the same table's infinite row: the normal quantile 1.960
  EXPECT_NEAR(StudentTQuantile(0.975, 1e7), 1.960, 5e-4);
  EXPECT_NEAR(StudentTQuantile(0.025, 10), -2.228, 5e-4);
  EXPECT_EQ(StudentTQuantile(0.5, 3), 0.0);
  EXPECT_THROW(StudentTQuantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(StudentTQuantile(0.9, 0), std::invalid_argument);
}

TEST(McStats, MeanConfidenceIsTheStudentTInterval) {
  // {1, 2, 3, 4, 5}: mean 3, s = sqrt(2.5); t_{0.975, 4} = 2.776 (NIST table above)
  const MeanCi c = MeanConfidence({1, 2, 3, 4, 5});
  EXPECT_EQ(c.n, 5u);
  EXPECT_DOUBLE_EQ(c.mean, 3.0);
  EXPECT_NEAR(c.sd, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(c.hi - c.mean, 2.776 * std::sqrt(2.5) / std::sqrt(5.0), 1e-3);
  EXPECT_NEAR(c.mean - c.lo, c.hi - c.mean, 1e-12);
  // NaN and infinite values are left out; one sample has no interval
  const MeanCi one = MeanConfidence({2.0, NAN, INFINITY});
  EXPECT_EQ(one.n, 1u);
  EXPECT_EQ(one.mean, 2.0);
  EXPECT_TRUE(std::isnan(one.lo) && std::isnan(one.hi) && std::isnan(one.sd));
  EXPECT_TRUE(std::isnan(MeanConfidence({}).mean));
}

// The exact sign test against the cumulative binomial table for p = 1/2
// (e.g. CRC Standard Probability and Statistics Tables, binomial distribution):
// n = 10: P(X <= 0) = 0.0010, P(X <= 1) = 0.0107, P(X <= 2) = 0.0547; n = 20: P(X <= 5) = 0.0207.
TEST(McStats, SignTestMatchesTheBinomialTable) {
  EXPECT_NEAR(SignTestP(10, 0), 2 * 0.0010, 1e-4);
  EXPECT_NEAR(SignTestP(1, 9), 2 * 0.0107, 1e-4);
  EXPECT_NEAR(SignTestP(8, 2), 2 * 0.0547, 1e-4);
  EXPECT_NEAR(SignTestP(15, 5), 2 * 0.0207, 1e-4);
  EXPECT_EQ(SignTestP(5, 5), 1.0);
  EXPECT_EQ(SignTestP(0, 0), 1.0);
}

TEST(McStats, PairedDifferences) {
  const std::vector<double> base = {1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  const std::vector<double> cand = {1.5, 2.5, 3.0, 4.7, 5.1, 6.2};
  const PairedStats p = Paired(base, cand);
  EXPECT_EQ(p.n_pos, 5u);
  EXPECT_EQ(p.n_neg, 0u);
  EXPECT_EQ(p.n_tied, 1u);
  EXPECT_NEAR(p.diff.mean, (0.5 + 0.5 + 0.0 + 0.7 + 0.1 + 0.2) / 6.0, 1e-12);
  EXPECT_EQ(p.diff.n, 6u);
  EXPECT_NEAR(p.sign_p, 2.0 / 32.0, 1e-12);  // P(X <= 0), n = 5
  EXPECT_GT(p.diff.lo, 0.0);
  EXPECT_THROW(Paired({1.0}, {1.0, 2.0}), std::invalid_argument);
}

}  // namespace
}  // namespace gvo::tools
