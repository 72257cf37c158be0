#include "sensors/common/rng.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace gvo {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    EXPECT_NE(x, c.NextU64());
  }
}

TEST(Rng, NormalMomentsAndUniformRange) {
  Rng r(7);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    s += x;
    s2 += x * x;
    const double u = r.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
}

// The ziggurat sampler against the normal law: the two-sided tail probabilities
// P(|X| > k) for k = 1..4 of Abramowitz and Stegun, Handbook of Mathematical Functions,
// Table 26.1 (1 - 2 P(k) with P(1) = 0.8413447461, P(2) = 0.9772498681, P(3) = 0.9986501020,
// P(4) = 0.9999683288), the mass beyond the base strip's R = 3.4426 (where the tail sampler
// takes over) from the C library's erfc, and a Kolmogorov-Smirnov statistic under its 1 %
// critical value 1.63 / sqrt(n). Each fraction within 4 binomial standard errors.
TEST(Rng, ZigguratNormalFollowsTheNormalLaw) {
  Rng r(11);
  const int n = 4000000;
  std::vector<double> x(n);
  double s = 0, s2 = 0, s4 = 0;
  for (double& v : x) {
    v = r.ZigguratNormal();
    s += v, s2 += v * v, s4 += v * v * v * v;
  }
  EXPECT_NEAR(s / n, 0.0, 0.002);
  EXPECT_NEAR(s2 / n, 1.0, 0.003);
  EXPECT_NEAR(s4 / n, 3.0, 0.02);  // the kurtosis
  const std::vector<std::pair<double, double>> tails = {
      {1.0, 2.0 * (1.0 - 0.8413447461)}, {2.0, 2.0 * (1.0 - 0.9772498681)}, {3.0, 2.0 * (1.0 - 0.9986501020)},
      {4.0, 2.0 * (1.0 - 0.9999683288)}, {3.442619855899, std::erfc(3.442619855899 / std::sqrt(2.0))}};
  for (const auto& [k, p] : tails) {
    const double share = static_cast<double>(std::count_if(x.begin(), x.end(), [k = k](double v) { return std::fabs(v) > k; })) / n;
    EXPECT_NEAR(share, p, 4.0 * std::sqrt(p * (1.0 - p) / n)) << "beyond " << k;
  }
  // both halves of the tail beyond R are drawn
  EXPECT_GT(std::count_if(x.begin(), x.end(), [](double v) { return v < -3.6; }), 0);
  EXPECT_GT(std::count_if(x.begin(), x.end(), [](double v) { return v > 3.6; }), 0);
  x.resize(200000);
  std::sort(x.begin(), x.end());
  double d = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double cdf = 0.5 * std::erfc(-x[i] / std::sqrt(2.0));
    d = std::max({d, std::fabs(cdf - static_cast<double>(i) / x.size()), std::fabs(cdf - static_cast<double>(i + 1) / x.size())});
  }
  EXPECT_LT(d, 1.63 / std::sqrt(static_cast<double>(x.size())));
  // deterministic: the same seed gives the same draws
  Rng a(3), b(3);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.ZigguratNormal(), b.ZigguratNormal());
}

// The ziggurat's layers all have Marsaglia and Tsang's area V = 9.91256303526217e-3: each
// rectangle x[i] (f(x[i+1]) - f(x[i])), and the base strip R f(R) plus the tail beyond R,
// whose mass sqrt(pi / 2) erfc(R / sqrt 2) comes from the C library's erfc, not the tables.
TEST(Rng, ZigguratLayersHaveEqualAreas) {
  constexpr double kV = 9.91256303526217e-3;
  const std::array<double, 129>& x = ZigguratEdges();
  const auto f = [](double t) { return std::exp(-0.5 * t * t); };
  for (int i = 1; i < 128; ++i) EXPECT_NEAR(x[i] * (f(x[i + 1]) - f(x[i])), kV, 1e-8 * kV) << "layer " << i;
  const double R = x[1];
  EXPECT_NEAR(R * f(R) + std::sqrt(std::acos(-1.0) / 2.0) * std::erfc(R / std::sqrt(2.0)), kV, 1e-8 * kV);
  EXPECT_NEAR(x[0] * f(R), kV, 1e-12);
  EXPECT_EQ(x[128], 0.0);
  for (int i = 0; i < 128; ++i) EXPECT_GT(x[i], x[i + 1]);
}

TEST(Rng, UniformIntIsInclusiveAndCoversRange) {
  Rng r(3);
  int seen[5] = {0};
  for (int i = 0; i < 5000; ++i) {
    const int64_t v = r.UniformInt(-2, 2);
    ASSERT_GE(v, -2);
    ASSERT_LE(v, 2);
    ++seen[v + 2];
  }
  for (int k : seen) EXPECT_GT(k, 800);
}

TEST(Rng, DerivedSeedsDifferByNameAndIndex) {
  EXPECT_NE(DeriveSeed(1, "noise"), DeriveSeed(1, "multipath"));
  EXPECT_NE(DeriveSeed(1, "noise"), DeriveSeed(2, "noise"));
  EXPECT_NE(DeriveSeed(uint64_t{5}, uint64_t{1}), DeriveSeed(uint64_t{5}, uint64_t{2}));
  EXPECT_EQ(DeriveSeed(9, "orbit"), DeriveSeed(9, "orbit"));
  // FNV-1a 64 of "a" (reference value of the FNV specification).
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(Fnv1a64Hex(""), "cbf29ce484222325");  // the offset basis
}

}  // namespace
}  // namespace gvo
