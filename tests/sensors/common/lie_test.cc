// SO(3)/SE(3): invariants, closed forms against series expansions, and
// Jacobians against numerical differentiation near 0 and near pi.
#include "sensors/common/lie.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/testing/numeric_jacobian.h"

namespace gvo {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Series sum_{n>=0} (x^)^n / (n + 1)! of an SO(3) or se(3) curly-hat matrix,
// the defining series of the left Jacobian (Barfoot 2017, eq. 7.40 / 7.95).
template <typename M>
M JacobianSeries(const M& xi_hat) {
  M sum = M::Identity(), term = M::Identity();
  for (int n = 1; n < 40; ++n) {
    term = term * xi_hat / static_cast<double>(n + 1);
    sum += term;
  }
  return sum;
}

template <typename M>
M ExpSeries(const M& x) {
  M sum = M::Identity(), term = M::Identity();
  for (int n = 1; n < 40; ++n) {
    term = term * x / static_cast<double>(n);
    sum += term;
  }
  return sum;
}

class So3AngleTest : public ::testing::TestWithParam<double> {};

TEST_P(So3AngleTest, ExpLogRoundTripAndSeries) {
  const double angle = GetParam();
  const Vector3d axis = Vector3d(0.3, -0.5, 0.81).normalized();
  const Vector3d phi = angle * axis;
  const Matrix3d C = So3Exp(phi);
  EXPECT_LT((C * C.transpose() - Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_NEAR(C.determinant(), 1.0, 1e-14);
  EXPECT_LT((C - ExpSeries<Matrix3d>(Hat(phi))).norm(), 1e-13);
  const Vector3d back = So3Log(C);
  if (angle < M_PI - 1e-9) {
    EXPECT_LT((back - phi).norm(), 1e-12 * std::max(1.0, angle)) << back.transpose();
  } else {
    EXPECT_LT((So3Exp(back) - C).norm(), 1e-12);  // at pi the sign of the axis is arbitrary
  }
  // closed forms against the defining series
  EXPECT_LT((So3LeftJacobian(phi) - JacobianSeries<Matrix3d>(Hat(phi))).norm(), 1e-12);
  EXPECT_LT((So3LeftJacobianInverse(phi) * So3LeftJacobian(phi) - Matrix3d::Identity()).norm(), 1e-11);
  // identities: C = I + phi^ J_l, J_l(phi) = C J_r(phi)
  EXPECT_LT((C - (Matrix3d::Identity() + Hat(phi) * So3LeftJacobian(phi))).norm(), 1e-12);
  EXPECT_LT((So3LeftJacobian(phi) - C * So3RightJacobian(phi)).norm(), 1e-12);
}

TEST_P(So3AngleTest, LeftJacobianMatchesNumericalDifferentiation) {
  const double angle = GetParam();
  if (angle > M_PI - 1e-3) GTEST_SKIP() << "log is not differentiable across the pi cut";
  const Vector3d phi = angle * Vector3d(-0.2, 0.9, 0.4).normalized();
  // J_l: Exp(phi + d) Exp(phi)^-1 = Exp(J_l d), i.e. J_l = d Log(Exp(phi + d) Exp(phi)^T) / d d
  const Matrix3d C0t = So3Exp(phi).transpose();
  auto f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return So3Log(So3Exp(phi + d.head<3>()) * C0t); };
  const Eigen::MatrixXd J = testing::NumericJacobian(f, Eigen::VectorXd::Zero(3));
  EXPECT_LT((J - So3LeftJacobian(phi)).norm(), 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Angles, So3AngleTest,
                         ::testing::Values(0.0, 1e-9, 1e-6, 0.9 * kSmallAngle, 1.1 * kSmallAngle, 1e-3, 0.5, 2.0,
                                           M_PI - 1e-4, M_PI - 1e-8, M_PI));

class Se3AngleTest : public ::testing::TestWithParam<double> {};

TEST_P(Se3AngleTest, ExpLogJacobians) {
  const double angle = GetParam();
  Vector6d xi;
  xi << 1.5, -0.7, 2.2, angle * Vector3d(0.6, 0.1, -0.79).normalized();
  const Eigen::Matrix4d T = Se3Exp(xi);
  EXPECT_LT((T - ExpSeries<Eigen::Matrix4d>(Hat6(xi))).norm(), 1e-12);
  EXPECT_LT((Se3Inverse(T) * T - Eigen::Matrix4d::Identity()).norm(), 1e-13);
  if (angle < M_PI - 1e-6) {
    EXPECT_LT((Se3Log(T) - xi).norm(), 1e-10);
  } else {
    EXPECT_LT((Se3Exp(Se3Log(T)) - T).norm(), 1e-10);
  }
  EXPECT_LT((Se3LeftJacobian(xi) - JacobianSeries<Matrix6d>(CurlyHat(xi))).norm(), 1e-10);
  EXPECT_LT((Se3LeftJacobianInverse(xi) * Se3LeftJacobian(xi) - Matrix6d::Identity()).norm(), 1e-9);
  // adjoint identity: T Exp(x) T^-1 = Exp(Ad(T) x)
  Vector6d x;
  x << 0.1, 0.2, -0.3, 0.05, -0.02, 0.04;
  EXPECT_LT((T * Se3Exp(x) * Se3Inverse(T) - Se3Exp(Se3Adjoint(T) * x)).norm(), 1e-12);
  // Ad(Exp(xi)) = Exp(curlyhat(xi))
  EXPECT_LT((Se3Adjoint(T) - ExpSeries<Matrix6d>(CurlyHat(xi))).norm(), 1e-10);
}

TEST_P(Se3AngleTest, LeftJacobianMatchesNumericalDifferentiation) {
  const double angle = GetParam();
  if (angle > M_PI - 1e-3) GTEST_SKIP() << "log is not differentiable across the pi cut";
  Vector6d xi;
  xi << -0.4, 1.1, 0.3, angle * Vector3d(0.2, -0.5, 0.84).normalized();
  const Eigen::Matrix4d Tinv = Se3Inverse(Se3Exp(xi));
  auto f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    return Se3Log(Se3Exp(xi + Vector6d(d)) * Tinv);
  };
  const Eigen::MatrixXd J = testing::NumericJacobian(f, Eigen::VectorXd::Zero(6));
  EXPECT_LT((J - Se3LeftJacobian(xi)).norm(), 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Angles, Se3AngleTest,
                         ::testing::Values(0.0, 1e-8, 0.9 * kSmallAngle, 1.1 * kSmallAngle, 1e-2, 0.99 * kSeriesAngle,
                                           1.01 * kSeriesAngle, 1.0, 3.0,
                                           M_PI - 1e-7, M_PI));

// d(J^-1(xi) w)/d xi: the Bernoulli series (and the numeric fallback beyond
// kSeriesDerivativeAngle) against central differences of the closed form, at
// a car's translation per epoch (10 m).
class Se3InverseDerivativeTest : public ::testing::TestWithParam<double> {};

TEST_P(Se3InverseDerivativeTest, MatchesNumericalDifferentiation) {
  const double angle = GetParam();
  Vector6d xi, w;
  xi << 8.0, -3.0, 1.5, angle * Vector3d(0.3, 0.4, -0.87).normalized();
  w << 10.0, 0.3, -0.2, 0.05, -0.1, 0.6;
  auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return Se3LeftJacobianInverse(Vector6d(x)) * w; };
  // a 1e-4 step: truncation ~1e-9, rounding ~1e-11
  const Eigen::MatrixXd num = testing::NumericJacobian(f, xi, 0.0, 1e-4);
  EXPECT_TRUE(testing::JacobianNear(Se3LeftJacobianInverseDerivative(xi, w), num, 1e-8, 1e-8));
  // linear in w
  EXPECT_LT((Se3LeftJacobianInverseDerivative(xi, 2.0 * w) - 2.0 * Se3LeftJacobianInverseDerivative(xi, w)).norm(),
            1e-12 * Se3LeftJacobianInverseDerivative(xi, w).norm());
}

INSTANTIATE_TEST_SUITE_P(Angles, Se3InverseDerivativeTest,
                         ::testing::Values(0.0, 1e-9, 0.9 * kSmallAngle, 1.1 * kSmallAngle, 1e-2, kSeriesAngle, 0.5,
                                           1.0, 0.99 * kSeriesDerivativeAngle, 1.01 * kSeriesDerivativeAngle, 3.0,
                                           M_PI - 1e-3));

TEST(Lie, InverseDerivativeAtZeroRotationIsExact) {
  // at phi = 0, J^-1 w = w - (1/2) xi^curlywedge w + (1/12) (xi^curlywedge)^2 w, and the square vanishes
  Vector6d xi, w;
  xi << 1.0, 2.0, -3.0, 0.0, 0.0, 0.0;
  w << 0.5, -1.0, 2.0, 0.1, 0.2, -0.3;
  const Matrix6d expect = 0.5 * CurlyHat(w) + (1.0 / 12.0) * (-CurlyHat(xi) * CurlyHat(w) - CurlyHat(CurlyHat(xi) * w));
  EXPECT_LT((Se3LeftJacobianInverseDerivative(xi, w) - expect).norm(), 1e-14);
}

TEST(Lie, HatVeeAreInverse) {
  const Vector3d v(1, -2, 3);
  EXPECT_EQ(Vee(Hat(v)), v);
  EXPECT_LT((Hat(v) * Vector3d(4, 5, 6) - v.cross(Vector3d(4, 5, 6))).norm(), 1e-15);
}

}  // namespace
}  // namespace gvo
