#include "tools/batch/mc_stats.h"

#include <cmath>

#include <gtest/gtest.h>

namespace gvo::tools {
namespace {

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
