#include "sensors/gnss/models/range_model.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/default_constellation.h"
#include "tests/testing/numeric_jacobian.h"

namespace gvo::gnss {
namespace {

class RangeModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    t_ = GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
    nav_ = testing::DefaultBroadcast(t_, t_ + 3600.0);
    rx_ = GeodeticToEcef({DegToRad(43.782), DegToRad(-79.466), 150.0});
  }
  GpsTime t_;
  NavData nav_;
  Eigen::Vector3d rx_;
};

TEST_F(RangeModelTest, SolvesTheLightTimeEquationInTheReceptionFrame) {
  int n = 0;
  for (const auto& e : nav_.ephemerides) {
    if (std::fabs(e.toe - t_) > 3600) continue;
    const RangeSolution rs = SolveRange(e, rx_, t_);
    // t_tx is a GpsTime: at tow 223200 s its resolution is 2.9e-11 s, 9 mm of light travel
    const double tau = t_ - rs.t_tx;
    EXPECT_NEAR(rs.range_m, kSpeedOfLight_mps * tau, 2e-2);
    // the satellite at t_tx, rotated by the earth's turn during transit
    const Eigen::Vector3d r_tx = EvaluateEphemeris(e, rs.t_tx).r_ecef_m;
    const double th = kOmegaEarth_radps * tau;
    const Eigen::Vector3d rot(std::cos(th) * r_tx.x() + std::sin(th) * r_tx.y(),
                              -std::sin(th) * r_tx.x() + std::cos(th) * r_tx.y(), r_tx.z());
    EXPECT_LT((rot - rs.sat.r_ecef_m).norm(), 1e-6);
    // the Sagnac term agrees with the first-order formula omega (x_s y_r - y_s x_r) / c
    const double plain = (r_tx - rx_).norm();
    const double sagnac = kOmegaEarth_radps * (r_tx.x() * rx_.y() - r_tx.y() * rx_.x()) / kSpeedOfLight_mps;
    EXPECT_NEAR(rs.range_m - plain, sagnac, 1e-3);
    ++n;
  }
  EXPECT_GT(n, 40);
}

TEST_F(RangeModelTest, RangeRateIsTheDerivativeOfTheRange) {
  const Eigen::Vector3d v_rx(1.2, -0.4, 0.3);
  for (const auto& e : nav_.ephemerides) {
    if (std::fabs(e.toe - t_) > 3600) continue;
    auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      Eigen::VectorXd out(1);
      out[0] = SolveRange(e, rx_ + v_rx * x[0], t_ + x[0]).range_m;
      return out;
    };
    const Eigen::MatrixXd J = testing::NumericJacobian(f, Eigen::VectorXd::Zero(1), 0.0, 1e-3);
    Eigen::MatrixXd a(1, 1);
    a(0, 0) = SolveRange(e, rx_, t_).RangeRate(v_rx);
    EXPECT_TRUE(testing::JacobianNear(a, J, 2e-4)) << e.sat.ToString();
  }
}

TEST(RangeChange, EqualsTheDifferenceOfTheRangesInExtendedPrecision) {
  // a GPS satellite 2.2e7 m away moving 3.9 km in 1 s, a receiver moving 10 m: the two ranges
  // subtracted in long double (64-bit mantissa, 1e-12 m at this size) against the form
  // without cancellation
  const Eigen::Vector3d p_a(-2419238.3, 5385491.0, 2405343.9), s_a(-1.2e7, 1.8e7, 0.9e7);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d ds(3900.0 * std::cos(0.3 * k), 400.0 * k - 3000.0, 1200.0), dp(7.0, -6.0 + k, 0.4 * k);
    const Eigen::Vector3d s_b = s_a + ds, p_b = p_a + dp;
    auto norm_ld = [](const Eigen::Vector3d& v) {
      const long double x = v.x(), y = v.y(), z = v.z();
      return std::sqrt(x * x + y * y + z * z);
    };
    const long double direct = norm_ld(s_b - p_b) - norm_ld(s_a - p_a);
    EXPECT_NEAR(RangeChange(s_a - p_a, s_b - p_b, ds, dp), static_cast<double>(direct), 1e-6) << k;
  }
}

}  // namespace
}  // namespace gvo::gnss
