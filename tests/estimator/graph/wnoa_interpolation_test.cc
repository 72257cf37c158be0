// WNOA posterior-mean interpolation: exact for a constant twist, the
// endpoints, the GP posterior-mean formula it stands for, and a circle driven
// at a varying speed, against linear interpolation.
#include "estimator/graph/wnoa_interpolation.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "estimator/graph/factors.h"
#include "sensors/common/rng.h"

namespace gvo::est {
namespace {

using Eigen::Matrix4d;
using Eigen::Vector3d;

Vector6d RandomVector6(Rng* rng, double lin, double ang) {
  Vector6d v;
  for (int i = 0; i < 3; ++i) v[i] = rng->Uniform(-lin, lin);
  for (int i = 3; i < 6; ++i) v[i] = rng->Uniform(-ang, ang);
  return v;
}

double PoseError(const Matrix4d& A, const Matrix4d& B) { return Se3Log(A * Se3Inverse(B)).norm(); }

TEST(WnoaInterpolation, ExactForAConstantTwist) {
  Rng rng(1);
  for (int trial = 0; trial < 10; ++trial) {
    WnoaState a, b;
    a.t_s = 1290866400.0 + trial;  // GPS seconds, as the evaluation uses them
    b.t_s = a.t_s + rng.Uniform(0.2, 2.0);
    a.T_vg = Se3Exp(RandomVector6(&rng, 100.0, 3.0));
    const Vector6d w = RandomVector6(&rng, 10.0, 0.8);  // up to 10 m/s and 0.8 rad/s on every axis
    a.w = b.w = w;
    b.T_vg = Se3Exp(-(b.t_s - a.t_s) * w) * a.T_vg;
    for (double f : {0.0, 0.1, 0.25, 0.5, 0.77, 1.0}) {
      const double t = a.t_s + f * (b.t_s - a.t_s);
      const WnoaState m = InterpolateWnoa(a, b, t);
      EXPECT_LT(PoseError(m.T_vg, Se3Exp(-(t - a.t_s) * w) * a.T_vg), 1e-9) << f;
      EXPECT_LT((m.w - w).norm(), 1e-9) << f;
      EXPECT_EQ(m.t_s, t);
    }
  }
}

TEST(WnoaInterpolation, MatchesTheEndpoints) {
  Rng rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    WnoaState a, b;
    a.t_s = rng.Uniform(0.0, 1e3);
    b.t_s = a.t_s + rng.Uniform(0.1, 3.0);
    a.T_vg = Se3Exp(RandomVector6(&rng, 50.0, 3.0));
    b.T_vg = Se3Exp(RandomVector6(&rng, 5.0, 1.0)) * a.T_vg;
    a.w = RandomVector6(&rng, 5.0, 1.0);
    b.w = RandomVector6(&rng, 5.0, 1.0);
    const WnoaState ma = InterpolateWnoa(a, b, a.t_s), mb = InterpolateWnoa(a, b, b.t_s);
    EXPECT_EQ(ma.T_vg, a.T_vg);
    EXPECT_EQ(ma.w, a.w);
    EXPECT_LT(PoseError(mb.T_vg, b.T_vg), 1e-10);
    EXPECT_LT((mb.w - b.w).norm(), 1e-10);
  }
}

TEST(WnoaInterpolation, IsTheGpPosteriorMeanForAnyDiagonalQc) {
  // gamma(tau) = Lambda gamma1 + Psi gamma2 per degree of freedom, with Phi
  // and Q of WNOA; the interpolated state gives gamma through
  // xi = Log(T T1^-1), xi_dot = -J^-1(xi) w.
  Rng rng(3);
  auto Phi = [](double d) { return (Eigen::Matrix2d() << 1.0, d, 0.0, 1.0).finished(); };
  auto Q = [](double d, double qc) {
    return (qc * (Eigen::Matrix2d() << d * d * d / 3.0, d * d / 2.0, d * d / 2.0, d).finished()).eval();
  };
  for (int trial = 0; trial < 10; ++trial) {
    WnoaState a, b;
    a.t_s = 10.0;
    b.t_s = a.t_s + rng.Uniform(0.5, 2.0);
    a.T_vg = Se3Exp(RandomVector6(&rng, 50.0, 3.0));
    b.T_vg = Se3Exp(RandomVector6(&rng, 5.0, 0.8)) * a.T_vg;
    a.w = RandomVector6(&rng, 5.0, 1.0);
    b.w = RandomVector6(&rng, 5.0, 1.0);
    const double T = b.t_s - a.t_s;
    const Vector6d xi21 = Se3Log(b.T_vg * Se3Inverse(a.T_vg));
    const Vector6d xi_dot2 = -(Se3LeftJacobianInverse(xi21) * b.w);
    const double tau = a.t_s + rng.Uniform(0.05, 0.95) * T;
    const WnoaState m = InterpolateWnoa(a, b, tau);
    const Vector6d xi = Se3Log(m.T_vg * Se3Inverse(a.T_vg));
    const Vector6d xi_dot = -(Se3LeftJacobianInverse(xi) * m.w);
    for (int dof = 0; dof < 6; ++dof) {
      const double qc = rng.Uniform(0.01, 10.0);  // any Qc: it cancels
      const Eigen::Matrix2d Psi = Q(tau - a.t_s, qc) * Phi(b.t_s - tau).transpose() * Q(T, qc).inverse();
      const Eigen::Matrix2d Lambda = Phi(tau - a.t_s) - Psi * Phi(T);
      const Eigen::Vector2d gamma1(0.0, -a.w[dof]), gamma2(xi21[dof], xi_dot2[dof]);
      const Eigen::Vector2d gamma = Lambda * gamma1 + Psi * gamma2;
      EXPECT_NEAR(xi[dof], gamma[0], 1e-9) << dof;
      EXPECT_NEAR(xi_dot[dof], gamma[1], 1e-9) << dof;
    }
  }
}

TEST(WnoaInterpolation, CostsNothingUnderTheWnoaFactorForAConstantTwist) {
  // the interpolated state is consistent with the motion prior: between it
  // and either end, a constant twist has zero WNOA error
  WnoaState a, b;
  a.t_s = 0.0;
  b.t_s = 1.0;
  Vector6d w;
  w << 3.0, 0.0, 0.0, 0.0, 0.0, 0.3;
  a.w = b.w = w;
  b.T_vg = Se3Exp(-w) * a.T_vg;
  const WnoaState m = InterpolateWnoa(a, b, 0.4);
  EXPECT_LT(WnoaFactor(0.4, Vector6d::Ones()).Error(a.T_vg, a.w, m.T_vg, m.w).norm(), 1e-12);
  EXPECT_LT(WnoaFactor(0.6, Vector6d::Ones()).Error(m.T_vg, m.w, b.T_vg, b.w).norm(), 1e-12);
}

// A vehicle driving counter-clockwise round a circle of radius R, heading
// along the circle, at the speed v(t); the antenna sits at the lever arm.
struct Circle {
  double R = 20.0;
  double Speed(double t) const { return 5.0 + 2.0 * std::sin(0.7 * t); }
  double Arc(double t) const { return 5.0 * t + (2.0 / 0.7) * (1.0 - std::cos(0.7 * t)); }
  WnoaState At(double t) const {
    const double th = Arc(t) / R;
    const Eigen::Matrix3d C_gv = Eigen::AngleAxisd(th + M_PI / 2, Vector3d::UnitZ()).toRotationMatrix();
    WnoaState s;
    s.t_s = t;
    s.T_vg = Se3Inverse(MakeTransform(C_gv, Vector3d(R * std::cos(th), R * std::sin(th), 0.0)));
    s.w << Speed(t), 0.0, 0.0, 0.0, 0.0, Speed(t) / R;
    return s;
  }
};

Vector3d Antenna(const Matrix4d& T_vg, const Vector3d& r_rv_inv) {
  const Matrix4d T_gv = Se3Inverse(T_vg);
  return T_gv.topLeftCorner<3, 3>() * r_rv_inv + T_gv.topRightCorner<3, 1>();
}

TEST(WnoaInterpolation, FollowsACircleBetterThanLinearInterpolation) {
  const Circle c;
  const Vector3d arm(0.6, 0.0, 0.52);
  // the states are the truth at 1 Hz; the truth is sampled at 100 Hz
  double worst_wnoa = 0.0, worst_linear = 0.0, sum_wnoa = 0.0, sum_linear = 0.0;
  int n = 0;
  for (int k = 0; k < 30; ++k) {
    const WnoaState a = c.At(k), b = c.At(k + 1);
    const Vector3d pa = Antenna(a.T_vg, arm), pb = Antenna(b.T_vg, arm);
    for (int j = 1; j < 100; ++j) {
      const double t = k + j / 100.0;
      const Vector3d truth = Antenna(c.At(t).T_vg, arm);
      const double e_wnoa = (Antenna(InterpolateWnoa(a, b, t).T_vg, arm) - truth).norm();
      const double e_linear = (pa + (t - k) * (pb - pa) - truth).norm();
      worst_wnoa = std::max(worst_wnoa, e_wnoa);
      worst_linear = std::max(worst_linear, e_linear);
      sum_wnoa += e_wnoa * e_wnoa;
      sum_linear += e_linear * e_linear;
      ++n;
    }
  }
  // linear cuts the chord: ~v^2 dt^2 / (8 R) = 0.3 m at 7 m/s
  EXPECT_GT(worst_linear, 0.1);
  EXPECT_LT(worst_wnoa, 0.01);
  EXPECT_LT(std::sqrt(sum_wnoa / n), 0.05 * std::sqrt(sum_linear / n));
}

TEST(WnoaInterpolation, RejectsTimesOutsideTheInterval) {
  WnoaState a, b;
  a.t_s = 1.0;
  b.t_s = 2.0;
  EXPECT_THROW(InterpolateWnoa(a, b, 0.999), std::invalid_argument);
  EXPECT_THROW(InterpolateWnoa(a, b, 2.001), std::invalid_argument);
  EXPECT_THROW(InterpolateWnoa(b, a, 1.5), std::invalid_argument);
  EXPECT_THROW(InterpolateWnoa(a, a, 1.0), std::invalid_argument);
  EXPECT_THROW(InterpolateWnoa(a, b, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace gvo::est
