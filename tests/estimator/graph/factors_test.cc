// Every factor's Jacobian against numerical differentiation, through the one
// shared checker (tests/testing/numeric_jacobian.h), at random states.
#include "estimator/graph/factors.h"
#include "estimator/graph/stereo_factors.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "estimator/graph/wnoa_interpolation.h"
#include "sensors/common/rng.h"
#include "tests/testing/numeric_jacobian.h"
#include "tests/testing/synthetic_stereo.h"

namespace gvo::est {
namespace {

Eigen::Matrix4d RandomPose(Rng* rng, double trans, double rot) {
  Vector6d xi;
  for (int i = 0; i < 3; ++i) xi[i] = rng->Uniform(-trans, trans);
  for (int i = 3; i < 6; ++i) xi[i] = rng->Uniform(-rot, rot);
  return Se3Exp(xi);
}

Vector6d RandomVector6(Rng* rng, double s) {
  Vector6d v;
  for (int i = 0; i < 6; ++i) v[i] = rng->Uniform(-s, s);
  return v;
}

// Checks a factor's tangent Jacobians by perturbing each block on its manifold.
void CheckFactor(const Factor& f, std::vector<std::vector<double>> blocks, double abs_tol, double rel_tol,
                 double step = 1e-6) {
  const auto is_pose = f.BlockIsPose();
  const auto sizes = f.BlockSizes();
  ASSERT_EQ(is_pose.size(), blocks.size());
  ASSERT_EQ(sizes.size(), blocks.size());
  const int m = f.ResidualSize();
  std::vector<const double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());
  std::vector<std::vector<double>> jac;
  for (int n : sizes) jac.emplace_back(m * n);
  std::vector<double*> jptr;
  for (auto& j : jac) jptr.push_back(j.data());
  std::vector<double> r(m);
  ASSERT_TRUE(f.Evaluate(ptrs.data(), r.data(), jptr.data()));
  // the residual does not depend on whether Jacobians are asked for
  std::vector<double> r2(m);
  ASSERT_TRUE(f.Evaluate(ptrs.data(), r2.data(), nullptr));
  for (int i = 0; i < m; ++i) EXPECT_EQ(r[i], r2[i]);
  const PoseManifold manifold;
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    auto fun = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      std::vector<std::vector<double>> pb = blocks;
      if (is_pose[bi]) {
        manifold.Plus(blocks[bi].data(), d.data(), pb[bi].data());
      } else {
        for (int k = 0; k < sizes[bi]; ++k) pb[bi][k] += d[k];
      }
      std::vector<const double*> pp;
      for (auto& b : pb) pp.push_back(b.data());
      Eigen::VectorXd out(m);
      f.Evaluate(pp.data(), out.data(), nullptr);
      return out;
    };
    const int n = sizes[bi];
    const Eigen::MatrixXd num = testing::NumericJacobian(fun, Eigen::VectorXd::Zero(n), 0.0, step);
    const Eigen::MatrixXd ana =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jac[bi].data(), m, n);
    EXPECT_TRUE(testing::JacobianNear(ana, num, abs_tol, rel_tol)) << "block " << bi;
  }
}

std::vector<double> Block(const Eigen::Matrix4d& T) {
  std::vector<double> b(7);
  PoseToBlock(T, b.data());
  return b;
}
std::vector<double> Block(const Vector6d& v) { return std::vector<double>(v.data(), v.data() + 6); }

TEST(Factors, PoseManifoldPlusMinus) {
  Rng rng(1);
  const PoseManifold m;
  for (int i = 0; i < 20; ++i) {
    const auto x = Block(RandomPose(&rng, 50, 3));
    const Vector6d d = RandomVector6(&rng, 0.3);
    std::vector<double> y(7);
    m.Plus(x.data(), d.data(), y.data());
    Vector6d back;
    m.Minus(y.data(), x.data(), back.data());
    EXPECT_LT((back - d).norm(), 1e-10);
    EXPECT_LT((PoseFromBlock(y.data()) - Se3Exp(d) * PoseFromBlock(x.data())).norm(), 1e-10);
  }
}

TEST(Factors, WnoaJacobians) {
  Rng rng(2);
  Vector6d qc;
  qc << 1.0, 0.1, 0.1, 0.1, 0.1, 0.1;
  for (int i = 0; i < 10; ++i) {
    const WnoaFactor f(rng.Uniform(0.2, 2.0), qc);
    const Eigen::Matrix4d T1 = RandomPose(&rng, 30, 3);
    const Eigen::Matrix4d T2 = RandomPose(&rng, 2, 0.5) * T1;
    CheckFactor(f, {Block(T1), Block(RandomVector6(&rng, 1.0)), Block(T2), Block(RandomVector6(&rng, 1.0))}, 1e-6, 1e-6);
  }
}

TEST(Factors, WnoaWhiteningIsTheSquareRootOfTheInformation) {
  // |r|^2 = e^T Q^-1 e with Q = [dt^3/3 Qc, dt^2/2 Qc; dt^2/2 Qc, dt Qc]
  Rng rng(12);
  Vector6d qc;
  qc << 0.5, 0.01, 0.1, 0.01, 0.01, 1.0;
  for (double dt : {0.1, 1.0, 2.5}) {
    const WnoaFactor f(dt, qc);
    const Eigen::Matrix4d T1 = RandomPose(&rng, 30, 3), T2 = RandomPose(&rng, 2, 0.5) * T1;
    const Vector6d w1 = RandomVector6(&rng, 1.0), w2 = RandomVector6(&rng, 1.0);
    Matrix12d Q;
    Q << std::pow(dt, 3) / 3 * Matrix6d(qc.asDiagonal()), dt * dt / 2 * Matrix6d(qc.asDiagonal()),
        dt * dt / 2 * Matrix6d(qc.asDiagonal()), dt * Matrix6d(qc.asDiagonal());
    const Vector12d e = f.Error(T1, w1, T2, w2);
    const auto b1 = Block(T1), b2 = Block(w1), b3 = Block(T2), b4 = Block(w2);
    const double* b[] = {b1.data(), b2.data(), b3.data(), b4.data()};
    Vector12d r;
    ASSERT_TRUE(f.Evaluate(b, r.data(), nullptr));
    const double chi2 = e.dot(Q.ldlt().solve(e));
    EXPECT_NEAR(r.squaredNorm(), chi2, 1e-9 * chi2) << dt;
  }
}

TEST(Factors, WnoaIsZeroForConstantVelocity) {
  Vector6d qc = Vector6d::Ones(), w;
  w << 1.0, 0.0, 0.0, 0.0, 0.0, 0.2;  // 1 m/s forward, turning at 0.2 rad/s
  Rng rng(3);
  const Eigen::Matrix4d T1 = Se3Exp(RandomVector6(&rng, 5.0));
  const double dt = 1.0;
  const Eigen::Matrix4d T2 = Se3Exp(-dt * w) * T1;
  const WnoaFactor f(dt, qc);
  EXPECT_LT(f.Error(T1, w, T2, w).norm(), 1e-12);
  // driving forward: the vehicle origin advances along its own x axis
  const Eigen::Vector3d p1 = Se3Inverse(T1).topRightCorner<3, 1>(), p2 = Se3Inverse(T2).topRightCorner<3, 1>();
  EXPECT_GT((p2 - p1).dot(Se3Inverse(T1).topLeftCorner<3, 3>().col(0)), 0.9);
}

// The conditional mean of the WNOA prior: a middle state free between two
// fixed states, and the two factors that join them, minimised by Ceres. For
// a translation along one axis the prior is once-integrated white noise per
// axis, and its posterior mean is the cubic Hermite spline through the end
// positions and velocities (Barfoot, Tong and Sarkka, "Batch continuous-time
// trajectory estimation as exactly sparse Gaussian process regression", RSS
// 2014, sec. IV; Barfoot, "State Estimation for Robotics", sec. 3.4): at the
// midpoint of [0, 2h], x = (x0 + x2)/2 + h (v0 - v2)/4 and
// v = 3 (x2 - x0)/(4 h) - (v0 + v2)/4. This is a second derivation, not the
// factor's own error: the sign of the velocity row decides it.
struct WnoaMidpoint {
  Eigen::Matrix4d T;
  Vector6d w;
};
WnoaMidpoint MinimiseWnoaMidpoint(const Eigen::Matrix4d& T0, const Vector6d& w0, const Eigen::Matrix4d& T2,
                                  const Vector6d& w2, double h, const Vector6d& qc) {
  std::vector<double> b0 = Block(T0), v0 = Block(w0), b2 = Block(T2), v2 = Block(w2);
  // the start guess: the first state
  std::vector<double> b1 = b0, v1 = v0;
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  PoseManifold manifold;
  for (double* p : {b0.data(), b1.data(), b2.data()}) problem.AddParameterBlock(p, kPoseSize, &manifold);
  for (double* v : {v0.data(), v1.data(), v2.data()}) problem.AddParameterBlock(v, kVelocitySize);
  problem.AddResidualBlock(MakeCeresCost(std::make_shared<WnoaFactor>(h, qc)), nullptr, b0.data(), v0.data(),
                           b1.data(), v1.data());
  problem.AddResidualBlock(MakeCeresCost(std::make_shared<WnoaFactor>(h, qc)), nullptr, b1.data(), v1.data(),
                           b2.data(), v2.data());
  for (double* p : {b0.data(), v0.data(), b2.data(), v2.data()}) problem.SetParameterBlockConstant(p);
  ceres::Solver::Options so;
  so.max_num_iterations = 50;
  so.function_tolerance = 1e-16;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return {PoseFromBlock(b1.data()), Eigen::Map<const Vector6d>(v1.data())};
}

TEST(Factors, WnoaConditionalMeanIsTheCubicHermiteSpline) {
  Vector6d qc;
  qc << 0.5, 0.01, 0.1, 0.01, 0.01, 1.0;
  const double h = 1.0;
  struct Case {
    double x0, v0, x2, v2;
  };
  // from rest, moved forward by d: the prior's mean velocity at the middle is
  // forward (+0.75 d/h), never backwards; then general end states
  for (const Case& c : {Case{0.0, 0.0, 2.0, 0.0}, Case{0.0, 0.0, 1.0, 1.0}, Case{3.0, 1.0, 5.5, 1.5},
                        Case{-1.0, 2.0, 1.0, -0.5}}) {
    auto pose = [](double x) {  // T_vg of a vehicle at x along g's x axis, unrotated
      return Se3Inverse(MakeTransform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, 0, 0)));
    };
    auto vel = [](double v) {
      Vector6d w = Vector6d::Zero();
      w[0] = v;
      return w;
    };
    const WnoaMidpoint m = MinimiseWnoaMidpoint(pose(c.x0), vel(c.v0), pose(c.x2), vel(c.v2), h, qc);
    const double x_hermite = 0.5 * (c.x0 + c.x2) + h * (c.v0 - c.v2) / 4.0;
    const double v_hermite = 3.0 * (c.x2 - c.x0) / (4.0 * h) - (c.v0 + c.v2) / 4.0;
    const Eigen::Vector3d p1 = Se3Inverse(m.T).topRightCorner<3, 1>();
    EXPECT_NEAR(p1.x(), x_hermite, 1e-6) << c.x0 << " " << c.v0 << " " << c.x2 << " " << c.v2;
    EXPECT_NEAR(m.w[0], v_hermite, 1e-6) << c.x0 << " " << c.v0 << " " << c.x2 << " " << c.v2;
    EXPECT_NEAR(p1.tail<2>().norm(), 0.0, 1e-9);
    EXPECT_NEAR(m.w.tail<5>().norm(), 0.0, 1e-9);
  }
}

TEST(Factors, WnoaConditionalMeanMatchesTheInterpolatedMeanWhileTurning) {
  // with rotation, the two-factor minimiser and the single-interval posterior
  // mean (wnoa_interpolation, the Lambda/Psi form) use different local
  // variables, and agree to second order in the motion: a car turning at
  // 0.2 rad/s and accelerating
  Vector6d qc = Vector6d::Ones();
  Rng rng(21);
  for (int i = 0; i < 5; ++i) {
    const double h = 0.5;
    Vector6d w0 = Vector6d::Zero(), w2 = Vector6d::Zero();
    w0[0] = rng.Uniform(0.5, 2.0);
    w0[5] = rng.Uniform(-0.2, 0.2);
    w2[0] = w0[0] + rng.Uniform(-0.3, 0.3);
    w2[5] = w0[5] + rng.Uniform(-0.05, 0.05);
    const Eigen::Matrix4d T0 = Se3Exp(RandomVector6(&rng, 5.0));
    const Eigen::Matrix4d T2 = Se3Exp(-h * (w0 + w2)) * T0;
    const WnoaMidpoint m = MinimiseWnoaMidpoint(T0, w0, T2, w2, h, qc);
    const WnoaState interp = InterpolateWnoa({0.0, T0, w0}, {2 * h, T2, w2}, h);
    EXPECT_LT(Se3Log(m.T * Se3Inverse(interp.T_vg)).norm(), 2e-3) << i;
    EXPECT_LT((m.w - interp.w).norm(), 1e-2) << i;
  }
}

TEST(Factors, NonholonomicJacobianAndValue) {
  const NonholonomicFactor f(0.1, 0.1, 0.05, 0.05);
  Vector6d w;
  w << 1.0, 0.2, -0.1, 0.05, 0.0, 0.3;
  CheckFactor(f, {Block(w)}, 1e-8, 0);
  double r[4];
  const double* b[] = {w.data()};
  f.Evaluate(b, r, nullptr);
  EXPECT_NEAR(r[0], 2.0, 1e-12);
  EXPECT_NEAR(r[1], -1.0, 1e-12);
  EXPECT_NEAR(r[2], 1.0, 1e-12);
  EXPECT_NEAR(r[3], 0.0, 1e-12);
}

TEST(Factors, ZeroVelocityJacobianAndValue) {
  const ZeroVelocityFactor f(0.01, 0.02);
  Vector6d w;
  w << 0.01, -0.02, 0.0, 0.04, 0.0, -0.02;
  CheckFactor(f, {Block(w)}, 1e-8, 0);
  double r[6];
  const double* b[] = {w.data()};
  f.Evaluate(b, r, nullptr);
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_NEAR(r[3], 2.0, 1e-12);
  EXPECT_NEAR(r[5], -1.0, 1e-12);
}

TEST(Factors, DopplerVelocityJacobiansAndValue) {
  Rng rng(10);
  const Eigen::Vector3d arm(0.6, 0.0, 0.52);
  for (int i = 0; i < 5; ++i) {
    const DopplerVelocityFactor f(Eigen::Vector3d(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(-0.2, 0.2)), arm, 0.1);
    CheckFactor(f, {Block(RandomPose(&rng, 20, 2)), Block(RandomVector6(&rng, 1))}, 1e-7, 1e-7);
    // with a full covariance in g (a velocity solution's, elongated and tilted)
    Eigen::Matrix3d A;
    for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = rng.Uniform(-0.3, 0.3);
    const Eigen::Matrix3d Sigma = A * A.transpose() + 0.01 * Eigen::Matrix3d::Identity();
    const DopplerVelocityFactor fc(Eigen::Vector3d(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(-0.2, 0.2)), arm,
                                   Sigma);
    CheckFactor(fc, {Block(RandomPose(&rng, 20, 2)), Block(RandomVector6(&rng, 1))}, 1e-7, 1e-7);
  }
  // the whitened squared residual is the Mahalanobis distance e^T Sigma^-1 e of the velocity
  // error in g, whatever the vehicle's attitude
  {
    const Eigen::Matrix3d Sigma = (Eigen::Matrix3d() << 0.09, 0.02, 0.0, 0.02, 0.04, 0.01, 0.0, 0.01, 0.25).finished();
    const Eigen::Vector3d v_g(1.0, -0.5, 0.2);
    const DopplerVelocityFactor f(v_g, arm, Sigma);
    const Eigen::Matrix4d T = Se3Exp((Vector6d() << 3, -1, 0.5, 0.1, -0.2, 1.3).finished());
    Vector6d w;
    w << 1.2, 0.1, 0.0, 0.0, 0.0, 0.3;
    const Eigen::Vector3d v_model_g = T.topLeftCorner<3, 3>().transpose() * (w.head<3>() + w.tail<3>().cross(arm));
    const auto bt = Block(T), bw = Block(w);
    const double* b[] = {bt.data(), bw.data()};
    double r[3];
    f.Evaluate(b, r, nullptr);
    const Eigen::Vector3d e = v_g - v_model_g;
    EXPECT_NEAR(Eigen::Map<Eigen::Vector3d>(r).squaredNorm(), e.dot(Sigma.ldlt().solve(e)), 1e-12);
    EXPECT_THROW(DopplerVelocityFactor(v_g, arm, Eigen::Matrix3d::Zero()), std::invalid_argument);
  }
  // a vehicle driving forward at 2 m/s while turning: the antenna also moves sideways
  Vector6d w;
  w << 2.0, 0.0, 0.0, 0.0, 0.0, 0.5;
  const Eigen::Matrix4d T = Se3Exp((Vector6d() << 1, 2, 0, 0, 0, 0.7).finished());
  const Eigen::Vector3d v_antenna_v = w.head<3>() + w.tail<3>().cross(arm);
  const DopplerVelocityFactor f(T.topLeftCorner<3, 3>().transpose() * v_antenna_v, arm, 0.1);
  const auto bt = Block(T), bw = Block(w);
  const double* b[] = {bt.data(), bw.data()};
  double r[3];
  f.Evaluate(b, r, nullptr);
  EXPECT_LT(Eigen::Map<Eigen::Vector3d>(r).norm(), 1e-12);
}

// The level-ground prior against the ZYX Euler angles (the random poses reach 0.4 rad of pitch
// and 0.3 of roll, so the deadband case is both inside and beyond its edge): for
// C_gv = Rz(yaw) Ry(pitch) Rx(roll),
// the up axis of g seen in v is C_gv's third row, (-sin pitch, cos pitch sin roll, cos pitch
// cos roll) (e.g. Diebel, "Representing attitude: Euler angles, unit quaternions, and rotation
// vectors", 2006, eq. 67), a derivation independent of the factor's.
TEST(Factors, LevelGroundIsTheGradeAndCrossSlope) {
  const double sigma = 0.1;
  const LevelGroundFactor f(sigma);
  Rng rng(12);
  for (int i = 0; i < 20; ++i) {
    const double yaw = rng.Uniform(-3, 3), pitch = rng.Uniform(-0.4, 0.4), roll = rng.Uniform(-0.3, 0.3);
    const Eigen::Matrix3d C_gv = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    Eigen::Matrix4d T_gv = Eigen::Matrix4d::Identity();
    T_gv.topLeftCorner<3, 3>() = C_gv;
    T_gv.topRightCorner<3, 1>() = Eigen::Vector3d(rng.Uniform(-50, 50), rng.Uniform(-50, 50), rng.Uniform(-5, 5));
    const auto block = Block(Se3Inverse(T_gv));
    double r[2];
    const double* b[] = {block.data()};
    ASSERT_TRUE(f.Evaluate(b, r, nullptr));
    EXPECT_NEAR(r[0], -std::sin(pitch) / sigma, 1e-12);
    EXPECT_NEAR(r[1], std::cos(pitch) * std::sin(roll) / sigma, 1e-12);
    CheckFactor(f, {block}, 1e-7, 1e-7);
    // with a deadband of 0.1: only the part beyond it counts, with the same sign
    const LevelGroundFactor fd(sigma, 0.1);
    double rd[2];
    ASSERT_TRUE(fd.Evaluate(b, rd, nullptr));
    const double ux = -std::sin(pitch), uy = std::cos(pitch) * std::sin(roll);
    EXPECT_NEAR(rd[0], std::copysign(std::max(0.0, std::fabs(ux) - 0.1), ux) / sigma, 1e-12);
    EXPECT_NEAR(rd[1], std::copysign(std::max(0.0, std::fabs(uy) - 0.1), uy) / sigma, 1e-12);
    // away from the kink at the deadband's edge, where the derivative jumps
    if (std::fabs(std::fabs(ux) - 0.1) > 1e-3 && std::fabs(std::fabs(uy) - 0.1) > 1e-3) CheckFactor(fd, {block}, 1e-7, 1e-7);
  }
}

TEST(Factors, ZeroMotionJacobians) {
  Rng rng(9);
  const ZeroMotionFactor f(0.001, 0.001);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Matrix4d Ta = RandomPose(&rng, 20, 2), Tb = RandomPose(&rng, 0.01, 0.01) * Ta;
    CheckFactor(f, {Block(Ta), Block(Tb)}, 1e-4, 1e-6);
  }
}

TEST(Factors, TdcpJacobiansAndExactRange) {
  Rng rng(4);
  TdcpGeometry geo;
  geo.r_origin_ecef = Eigen::Vector3d(843230.0, -4534643.0, 4390739.0);
  geo.C_eg = Eigen::Matrix3d(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 0.9).normalized()));
  geo.r_rv_inv = Eigen::Vector3d(0.6, 0.0, 0.52);
  for (int i = 0; i < 10; ++i) {
    auto sat = [&] { return Eigen::Vector3d(rng.Uniform(-2e7, 2e7), rng.Uniform(-2e7, 2e7), rng.Uniform(1e7, 2.5e7)); };
    const Eigen::Vector3d ska = sat(), sra = sat();
    const Eigen::Vector3d skb = ska + Eigen::Vector3d(3000, -1000, 500), srb = sra + Eigen::Vector3d(-2000, 1500, 300);
    const Eigen::Matrix4d Ta = RandomPose(&rng, 50, 3), Tb = RandomPose(&rng, 1, 0.1) * Ta;
    // the residual is the exact range double difference
    const TdcpFactor probe(geo, Eigen::Vector3d::Zero(), ska, skb, sra, srb, 0.0, 0.01);
    const Eigen::Vector3d pa = probe.Antenna(Ta, nullptr), pb = probe.Antenna(Tb, nullptr);
    const double dd = ((skb - pb).norm() - (ska - pa).norm()) - ((srb - pb).norm() - (sra - pa).norm());
    // anchored at the true p_a, the factor is the exact range double difference
    const TdcpFactor exact(geo, pa, ska, skb, sra, srb, dd, 0.01);
    const auto ba = Block(Ta), bb = Block(Tb);
    const double* b[] = {ba.data(), bb.data()};
    double r;
    exact.Evaluate(b, &r, nullptr);
    EXPECT_NEAR(r, 0.0, 1e-4);  // 1e-6 m: the plain norms above resolve 4e-9 m each
    // Jacobians at a realistic residual (5 cm)
    const TdcpFactor f(geo, pa + Eigen::Vector3d(3.0, -2.0, 1.0), ska, skb, sra, srb, dd + 0.05, 0.01);
    // kilometre double differences resolve ~1e-12 m: a 1e-4 step keeps the quotient exact to 1e-8
    CheckFactor(f, {Block(Ta), Block(Tb)}, 1e-6, 1e-6, 1e-4);
    // the factor depends on the relative pose only: moving both poses together changes nothing
    const Eigen::Matrix4d shift = MakeTransform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(5.0, -3.0, 2.0));
    const auto ba2 = Block(Eigen::Matrix4d(Ta * shift)), bb2 = Block(Eigen::Matrix4d(Tb * shift));
    const double* b2[] = {ba2.data(), bb2.data()};
    double r2, r1;
    exact.Evaluate(b2, &r2, nullptr);
    exact.Evaluate(b, &r1, nullptr);
    EXPECT_NEAR(r2, r1, 1e-6);
    // the antenna is the lever arm carried by the vehicle pose into ECEF
    const Eigen::Matrix4d Tinv = Se3Inverse(Ta);
    const Eigen::Vector3d expect = geo.r_origin_ecef + geo.C_eg * (Tinv.topLeftCorner<3, 3>() * geo.r_rv_inv + Tinv.topRightCorner<3, 1>());
    EXPECT_LT((pa - expect).norm(), 1e-6);
  }
}

// A clock-free group of n satellites seen from Ta and Tb: exact range changes plus a common
// clock change plus noise, and an extra error on satellite `bad` (if >= 0).
std::vector<TdcpPhaseChange> ClockFreeSatellites(Rng* rng, const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, int n,
                                                 int bad, double bad_m) {
  const double clock_m = rng->Uniform(-3e5, 3e5);  // common to every satellite
  std::vector<TdcpPhaseChange> sats;
  for (int j = 0; j < n; ++j) {
    TdcpPhaseChange c;
    c.s_a = Eigen::Vector3d(rng->Uniform(-2e7, 2e7), rng->Uniform(-2e7, 2e7), rng->Uniform(1e7, 2.5e7));
    c.s_b = c.s_a + Eigen::Vector3d(rng->Uniform(-3e3, 3e3), rng->Uniform(-3e3, 3e3), rng->Uniform(-3e3, 3e3));
    c.sd_m = ((c.s_b - pb).norm() - (c.s_a - pa).norm()) + clock_m + rng->Uniform(-0.02, 0.02) + (j == bad ? bad_m : 0.0);
    c.sigma_m = rng->Uniform(0.005, 0.02);
    sats.push_back(c);
  }
  return sats;
}

TdcpGeometry ClockFreeGeometry() {
  TdcpGeometry geo;
  geo.r_origin_ecef = Eigen::Vector3d(-2418000.0, 5385000.0, 2405000.0);
  geo.C_eg = Eigen::Matrix3d(Eigen::AngleAxisd(1.9, Eigen::Vector3d(-0.4, 0.1, 0.8).normalized()));
  geo.r_rv_inv = Eigen::Vector3d(0.3, -0.1, 1.2);
  return geo;
}

// The clock-free factors against the double differences with their full covariance, a second
// derivation: d = D e (against satellite 0, from TdcpFactor), Cov(d) = D Sigma D^T, and
// sum_k r_k^2 must equal d^T Cov(d)^-1 d (Schaffrin and Grafarend 1986: differencing and
// estimating the clock give the same least squares).
TEST(Factors, TdcpClockFreeIsTheCorrelatedDoubleDifference) {
  Rng rng(14);
  const TdcpGeometry geo = ClockFreeGeometry();
  const TdcpFactor probe(geo, Eigen::Vector3d::Zero(), {}, {}, {}, {}, 0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 2 + trial;  // 2 .. 7 satellites
    const Eigen::Matrix4d Ta = RandomPose(&rng, 50, 3), Tb = RandomPose(&rng, 8, 0.3) * Ta;
    const Eigen::Vector3d pa = probe.Antenna(Ta, nullptr), pb = probe.Antenna(Tb, nullptr);
    const Eigen::Vector3d anchor = pa + Eigen::Vector3d(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-3, 3));
    const auto grp = std::make_shared<TdcpClockFreeGroup>(geo, anchor, ClockFreeSatellites(&rng, pa, pb, n, -1, 0.0), nullptr);
    const auto ba = Block(Ta), bb = Block(Tb);
    const double* b[] = {ba.data(), bb.data()};
    double sum_sq = 0.0;
    for (int k = 0; k < n; ++k) {
      const TdcpClockFreeFactor f(grp, k);
      double r;
      f.Evaluate(b, &r, nullptr);
      sum_sq += r * r;
      CheckFactor(f, {Block(Ta), Block(Tb)}, 1e-6, 1e-6, 1e-4);
    }
    // the double differences against satellite 0 and their covariance
    Eigen::VectorXd d(n - 1);
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n - 1, n), Sigma = Eigen::MatrixXd::Zero(n, n);
    const auto& sats = grp->sats();
    for (int j = 0; j < n; ++j) Sigma(j, j) = sats[j].sigma_m * sats[j].sigma_m;
    for (int k = 1; k < n; ++k) {
      const TdcpFactor dd(geo, anchor, sats[k].s_a, sats[k].s_b, sats[0].s_a, sats[0].s_b, sats[k].sd_m - sats[0].sd_m, 1.0);
      dd.Evaluate(b, &d[k - 1], nullptr);
      D(k - 1, 0) = -1.0;
      D(k - 1, k) = 1.0;
    }
    const Eigen::MatrixXd C = D * Sigma * D.transpose();
    const double mahalanobis = d.dot(C.ldlt().solve(d));
    EXPECT_NEAR(sum_sq, mahalanobis, 1e-9 * mahalanobis + 1e-9) << n << " satellites";
    // ignoring the correlation (the diagonal form) gives another figure
    const double diagonal = d.dot(C.diagonal().cwiseInverse().cwiseProduct(d));
    if (n > 2) {
      EXPECT_GT(std::fabs(diagonal - mahalanobis), 1e-3 * mahalanobis);
    }
  }
}

// Under a robust loss the clock change is the loss's own location estimate: a 1 m slip on one
// of five satellites stays on that satellite, where a weighted mean would spread a fifth of it
// (about 0.2 m, 10-40 sigma) over the other four. The Jacobian, with the clock's implicit
// derivative, against numerical differentiation.
TEST(Factors, TdcpClockFreeKeepsAnOutlierOnItsSatellite) {
  Rng rng(15);
  const TdcpGeometry geo = ClockFreeGeometry();
  const TdcpFactor probe(geo, Eigen::Vector3d::Zero(), {}, {}, {}, {}, 0.0, 1.0);
  const ceres::CauchyLoss cauchy(2.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix4d Ta = RandomPose(&rng, 50, 3), Tb = RandomPose(&rng, 8, 0.3) * Ta;
    const Eigen::Vector3d pa = probe.Antenna(Ta, nullptr), pb = probe.Antenna(Tb, nullptr);
    const int bad = trial % 5;
    const auto sats = ClockFreeSatellites(&rng, pa, pb, 5, bad, 1.0);
    const auto robust = std::make_shared<TdcpClockFreeGroup>(geo, pa, sats, &cauchy);
    const auto plain = std::make_shared<TdcpClockFreeGroup>(geo, pa, sats, nullptr);
    const auto ba = Block(Ta), bb = Block(Tb);
    const double* b[] = {ba.data(), bb.data()};
    for (int k = 0; k < 5; ++k) {
      const TdcpClockFreeFactor f(robust, k), g(plain, k);
      double r, r_plain;
      f.Evaluate(b, &r, nullptr);
      g.Evaluate(b, &r_plain, nullptr);
      if (k == bad) {
        EXPECT_GT(std::fabs(r), 40.0);  // 1 m at sigma 5-20 mm
      } else {
        EXPECT_LT(std::fabs(r), 5.0) << "satellite " << k;  // 2 cm of noise at most
        EXPECT_GT(std::fabs(r_plain), 5.0) << "satellite " << k;
      }
      // the clock's dependence is nonlinear on the scale of a sigma (1 cm): a 1e-4 step leaves
      // 3e-5 of truncation in the central difference, a 1e-5 step 3e-7
      CheckFactor(f, {Block(Ta), Block(Tb)}, 1e-5, 1e-5, 1e-5);
    }
  }
}

TEST(Factors, PriorJacobians) {
  Rng rng(5);
  Matrix12d R = Matrix12d::Zero();
  for (int i = 0; i < 12; ++i)
    for (int j = i; j < 12; ++j) R(i, j) = rng.Uniform(-1, 1) + (i == j ? 3.0 : 0.0);
  Vector12d b;
  for (int i = 0; i < 12; ++i) b[i] = rng.Uniform(-1, 1);
  const Eigen::Matrix4d Tbar = RandomPose(&rng, 20, 2);
  const PoseVelocityPriorFactor f(Tbar, RandomVector6(&rng, 1), R, b);
  const Eigen::Matrix4d T = RandomPose(&rng, 0.5, 0.3) * Tbar;
  CheckFactor(f, {Block(T), Block(RandomVector6(&rng, 1))}, 1e-6, 1e-7);
}

// The simulation's Bumblebee-like rig (24 cm, 66 deg horizontal at 512x384), on the mast.
StereoRig TestRig() { return testing::MastRig(); }

TEST(Factors, StereoReprojectionJacobians) {
  Rng rng(7);
  const StereoRig rig = TestRig();
  for (int i = 0; i < 20; ++i) {
    const Eigen::Matrix4d T_vg = RandomPose(&rng, 5, 0.5);
    // a point 2-30 m ahead of the camera, inside the view
    const Eigen::Vector3d p_c(rng.Uniform(-3, 3), rng.Uniform(-2, 2), rng.Uniform(2, 30));
    const Eigen::Matrix4d T_gc = Se3Inverse(rig.T_cv * T_vg);
    const Eigen::Vector3d p_g = T_gc.topLeftCorner<3, 3>() * p_c + T_gc.topRightCorner<3, 1>();
    const Eigen::Vector3d obs = rig.Project(p_c) + Eigen::Vector3d(rng.Uniform(-2, 2), rng.Uniform(-2, 2), 0.5);
    const StereoReprojectionFactor f(rig, obs, 0.7);
    CheckFactor(f, {Block(T_vg), std::vector<double>(p_g.data(), p_g.data() + 3)}, 1e-5, 1e-6);
  }
}

TEST(Factors, StereoProjectionGivesTheDisparityOfThePinholeStereoModel) {
  // Hartley and Zisserman (2004), sec. 9.2 / 11.1: for a rectified pair with baseline B and
  // focal length f (px), a point at depth Z has disparity d = f B / Z. With the rig's numbers a
  // point 10 m ahead has d = 394.2 * 0.24 / 10 = 9.46 px; a point on the optical axis projects
  // to the principal point in the left image.
  const StereoRig rig = TestRig();
  const Eigen::Vector3d obs = rig.Project(Eigen::Vector3d(0, 0, 10));
  EXPECT_NEAR(obs[0], rig.cx, 1e-12);
  EXPECT_NEAR(obs[1], rig.cy, 1e-12);
  EXPECT_NEAR(obs[0] - obs[2], 9.4612, 1e-3);
  // and the factor refuses a point behind the camera
  const StereoReprojectionFactor f(rig, obs, 1.0);
  const Eigen::Matrix4d T_vg = Eigen::Matrix4d::Identity();
  const auto pose = Block(T_vg);
  const Eigen::Vector3d behind_g(-5, 0, 1.45);  // behind the vehicle
  const double* blocks[2] = {pose.data(), behind_g.data()};
  double r[3];
  EXPECT_FALSE(f.Evaluate(blocks, r, nullptr));
}

TEST(Factors, StereoPairJacobiansAtTheTruthAndTheEliminatedPoint) {
  Rng rng(5);
  const StereoRig rig = TestRig();
  for (int i = 0; i < 20; ++i) {
    const Eigen::Matrix4d Ta = RandomPose(&rng, 5, 0.3);
    // b: about a metre ahead, turned a little
    const Eigen::Matrix4d Tb = Se3Exp((Vector6d() << -1.0, 0.05, 0.0, 0.0, 0.0, 0.05).finished()) *
                               Se3Exp(RandomVector6(&rng, 0.02)) * Ta;
    const Eigen::Vector3d p_ca(rng.Uniform(-2, 2), rng.Uniform(-1, 1), rng.Uniform(4, 20));
    const Eigen::Matrix4d T_ga = Se3Inverse(rig.T_cv * Ta);
    const Eigen::Vector3d p_g = T_ga.topLeftCorner<3, 3>() * p_ca + T_ga.topRightCorner<3, 1>();
    const Eigen::Vector3d p_cb = (rig.T_cv * Tb * p_g.homogeneous()).head<3>();
    ASSERT_GT(p_cb.z(), 1.0);
    // exact observations: zero residual at the truth, and there the projected Jacobian is exact
    const StereoPairFactor f(rig, rig.Project(p_ca), rig.Project(p_cb), 0.5);
    const auto a = Block(Ta), b = Block(Tb);
    const double* blocks[2] = {a.data(), b.data()};
    double r[6];
    ASSERT_TRUE(f.Evaluate(blocks, r, nullptr));
    EXPECT_LT((Eigen::Map<Eigen::Matrix<double, 6, 1>>(r).norm()), 1e-7);
    CheckFactor(f, {a, b}, 1e-4, 1e-5);
    // with noisy observations the residual is the smallest over the point: a second
    // derivation, by brute force over a grid of points around the truth
    const Eigen::Vector3d na(0.3, -0.2, 0.4), nb(-0.25, 0.3, -0.1);
    const StereoPairFactor g(rig, rig.Project(p_ca) + na, rig.Project(p_cb) + nb, 0.5);
    ASSERT_TRUE(g.Evaluate(blocks, r, nullptr));
    const double best = Eigen::Map<Eigen::Matrix<double, 6, 1>>(r).squaredNorm();
    const StereoReprojectionFactor ra(rig, rig.Project(p_ca) + na, 0.5), rb(rig, rig.Project(p_cb) + nb, 0.5);
    double brute = 1e30;
    for (int dx = -10; dx <= 10; ++dx)
      for (int dy = -10; dy <= 10; ++dy)
        for (int dz = -10; dz <= 10; ++dz) {
          const Eigen::Vector3d q = p_g + 0.002 * p_ca.z() * Eigen::Vector3d(dx, dy, dz);
          const double* ba[2] = {a.data(), q.data()};
          const double* bb[2] = {b.data(), q.data()};
          double e[3], e2[3];
          if (!ra.Evaluate(ba, e, nullptr) || !rb.Evaluate(bb, e2, nullptr)) continue;
          brute = std::min(brute, Eigen::Map<Eigen::Vector3d>(e).squaredNorm() + Eigen::Map<Eigen::Vector3d>(e2).squaredNorm());
        }
    EXPECT_LE(best, brute + 1e-9);
    EXPECT_GT(best, 0.2 * brute);  // and it is the minimum, not an unrelated value
  }
}

TEST(Factors, RelativePoseJacobiansAndMinimiser) {
  Rng rng(11);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Matrix4d Ta = RandomPose(&rng, 20, 2), Tb = RandomPose(&rng, 20, 2);
    const Eigen::Matrix4d meas = RandomPose(&rng, 2, 0.5);
    Matrix6d R = Matrix6d::Identity() * 3.0;
    R(0, 4) = 0.5;
    const RelativePoseFactor f(meas, R);
    CheckFactor(f, {Block(Ta), Block(Tb)}, 1e-6, 1e-6);
    // the minimiser over T_b is meas T_a (zero residual), a second derivation of the error
    const auto a = Block(Ta), b = Block(Eigen::Matrix4d(meas * Ta));
    const double* blocks[2] = {a.data(), b.data()};
    double r[6];
    ASSERT_TRUE(f.Evaluate(blocks, r, nullptr));
    EXPECT_LT(Eigen::Map<Vector6d>(r).norm(), 1e-9);
  }
}

TEST(Factors, DcsLossMatchesTheDcsWeight) {
  // Agarwal et al. 2013: scale s = min(1, 2 phi / (phi + chi2)); the weight is s^2
  const double k = 2.0, phi = k * k;
  const DcsLoss loss(k);
  for (double chi2 : {0.0, 1.0, 3.9, 4.0, 4.1, 10.0, 100.0, 1e4}) {
    double rho[3];
    loss.Evaluate(chi2, rho);
    const double s = std::min(1.0, 2.0 * phi / (phi + chi2));
    EXPECT_NEAR(rho[1], s * s, 1e-12) << chi2;
    // rho is continuous with its derivative
    double lo[3], hi[3];
    loss.Evaluate(chi2 - 1e-6, lo);
    loss.Evaluate(chi2 + 1e-6, hi);
    EXPECT_NEAR((hi[0] - lo[0]) / 2e-6, rho[1], 1e-5);
    if (chi2 > phi + 1e-3) {
      EXPECT_NEAR((hi[1] - lo[1]) / 2e-6, rho[2], 1e-5);
    }
  }
}

}  // namespace
}  // namespace gvo::est
