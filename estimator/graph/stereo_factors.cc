#include "estimator/graph/stereo_factors.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace gvo::est {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;

// ---------------------------------------------------------------- stereo

bool StereoRig::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(fx > 0.0 && fy > 0.0 && std::isfinite(fx) && std::isfinite(fy))) return fail("focal lengths must be > 0");
  if (!(std::isfinite(cx) && std::isfinite(cy))) return fail("principal point must be finite");
  if (!(baseline_m > 0.0 && baseline_m < 10.0)) return fail("baseline must be in (0, 10) m");
  if (width_px <= 0 || height_px <= 0) return fail("image size must be > 0");
  if (!T_cv.allFinite()) return fail("T_cv must be finite");
  return true;
}

Vector3d StereoRig::Project(const Vector3d& p) const {
  const double iz = 1.0 / p.z();
  return {fx * p.x() * iz + cx, fy * p.y() * iz + cy, fx * (p.x() - baseline_m) * iz + cx};
}

Vector3d StereoRig::Triangulate(const Vector3d& obs) const {
  const double z = fx * baseline_m / (obs[0] - obs[2]);
  return {(obs[0] - cx) * z / fx, (obs[1] - cy) * z / fy, z};
}

StereoReprojectionFactor::StereoReprojectionFactor(const StereoRig& rig, const Vector3d& obs, double sigma,
                                                   double min_depth)
    : rig_(rig), obs_(obs), inv_sigma_(1.0 / sigma), min_depth_(min_depth) {}

bool StereoReprojectionFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const Matrix4d T_vg = PoseFromBlock(b[0]);
  const Eigen::Map<const Vector3d> p_g(b[1]);
  const Vector3d p_v = T_vg.topLeftCorner<3, 3>() * p_g + T_vg.topRightCorner<3, 1>();
  const Matrix3d C_cv = rig_.T_cv.topLeftCorner<3, 3>();
  const Vector3d p_c = C_cv * p_v + rig_.T_cv.topRightCorner<3, 1>();
  if (!(p_c.z() > min_depth_)) return false;
  Eigen::Map<Vector3d>{residual} = inv_sigma_ * (obs_ - rig_.Project(p_c));
  if (!jac) return true;
  // d[u_l v u_r]/d p_c
  const double iz = 1.0 / p_c.z(), iz2 = iz * iz;
  Matrix3d P;
  P << rig_.fx * iz, 0.0, -rig_.fx * p_c.x() * iz2,  //
      0.0, rig_.fy * iz, -rig_.fy * p_c.y() * iz2,   //
      rig_.fx * iz, 0.0, -rig_.fx * (p_c.x() - rig_.baseline_m) * iz2;
  const Matrix3d A = -inv_sigma_ * P * C_cv;
  if (jac[0]) {
    // d p_v / d left perturbation of T_vg = [I, -p_v^]
    Eigen::Map<Eigen::Matrix<double, 3, 6, Eigen::RowMajor>> J(jac[0]);
    J.leftCols<3>() = A;
    J.rightCols<3>() = -A * Hat(p_v);
  }
  if (jac[1]) Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jac[1]} = A * T_vg.topLeftCorner<3, 3>();
  return true;
}

// ---------------------------------------------------------------- stereo pair

StereoPairFactor::StereoPairFactor(const StereoRig& rig, const Vector3d& obs_a, const Vector3d& obs_b, double sigma)
    : rig_(rig), fa_(rig, obs_a, sigma), fb_(rig, obs_b, sigma), obs_a_(obs_a) {}

bool StereoPairFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  using Mat36 = Eigen::Matrix<double, 3, 6, Eigen::RowMajor>;
  using Mat33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  // the point from a's stereo, then Gauss-Newton on both observations
  const Matrix4d T_gc = Se3Inverse(rig_.T_cv * PoseFromBlock(b[0]));
  const Vector3d p_c = rig_.Triangulate(obs_a_);
  if (!(p_c.z() > 0.0) || !p_c.allFinite()) return false;
  Vector3d p = T_gc.topLeftCorner<3, 3>() * p_c + T_gc.topRightCorner<3, 1>();
  Eigen::Matrix<double, 6, 1> r;
  Eigen::Matrix<double, 6, 3> H;
  Mat36 Ja, Jb;
  Mat33 Hp;
  auto eval = [&](bool pose_jac) {
    const double* ba[2] = {b[0], p.data()};
    const double* bb[2] = {b[1], p.data()};
    double* ja[2] = {pose_jac ? Ja.data() : nullptr, Hp.data()};
    if (!fa_.Evaluate(ba, r.data(), ja)) return false;
    H.topRows<3>() = Hp;
    double* jb[2] = {pose_jac ? Jb.data() : nullptr, Hp.data()};
    if (!fb_.Evaluate(bb, r.data() + 3, jb)) return false;
    H.bottomRows<3>() = Hp;
    return true;
  };
  for (int it = 0; it < 8; ++it) {
    if (!eval(false)) return false;
    const Eigen::Matrix3d N = H.transpose() * H;
    const Vector3d dp = -N.ldlt().solve(H.transpose() * r);
    if (!dp.allFinite()) return false;
    p += dp;
    if (dp.norm() < 1e-10 * (1.0 + p.norm())) break;
  }
  if (!eval(jac != nullptr)) return false;
  Eigen::Map<Eigen::Matrix<double, 6, 1>>{residual} = r;
  if (!jac) return true;
  const Eigen::Matrix<double, 6, 6> P =
      Eigen::Matrix<double, 6, 6>::Identity() - H * (H.transpose() * H).ldlt().solve(H.transpose());
  if (jac[0]) {
    Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
    J.topRows<3>() = Ja;
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>{jac[0]} = P * J;
  }
  if (jac[1]) {
    Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
    J.bottomRows<3>() = Jb;
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>{jac[1]} = P * J;
  }
  return true;
}

}  // namespace gvo::est
