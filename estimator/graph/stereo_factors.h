// The stereo factors of VO and of the tight TDCP+VO fusion, on the one Factor interface of
// estimator/graph/factors.h: the rectified rig, a landmark's stereo reprojection, and a landmark
// seen from two states with the point eliminated.
#pragma once

#include <string>

#include <Eigen/Core>

#include "estimator/graph/factors.h"

namespace gvo::est {

// A rectified stereo pair seen from the vehicle: the left camera c sits at
// T_cv, the right one is baseline_m along c's x. A point p_c = T_cv T_vg p_g
// projects to u_l = fx x/z + cx, v = fy y/z + cy, u_r = fx (x - b)/z + cx.
struct StereoRig {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // px, for both (rectified) images
  double baseline_m = 0.0;
  int width_px = 0, height_px = 0;
  Eigen::Matrix4d T_cv = Eigen::Matrix4d::Identity();  // left camera from vehicle
  bool IsValid(std::string* why) const;
  // [u_l, v, u_r] of a point in c (z > 0 is the caller's to check).
  Eigen::Vector3d Project(const Eigen::Vector3d& p_c) const;
  // The point in c of a stereo observation (disparity u_l - u_r > 0).
  Eigen::Vector3d Triangulate(const Eigen::Vector3d& obs) const;
};

// A landmark's stereo observation [u_l, v, u_r] (px), whitened by sigma_px:
//   e = (obs - Project(T_cv T_vg p_g)) / sigma.
// Evaluate() returns false for a point within min_depth_m of the camera
// plane or behind it (the solver then rejects the step). Blocks: T_vg, p_g (3).
class StereoReprojectionFactor : public Factor {
 public:
  StereoReprojectionFactor(const StereoRig& rig, const Eigen::Vector3d& obs_px, double sigma_px,
                           double min_depth_m = 0.05);
  int ResidualSize() const override { return 3; }
  std::vector<bool> BlockIsPose() const override { return {true, false}; }
  std::vector<int> BlockSizes() const override { return {6, 3}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  StereoRig rig_;
  Eigen::Vector3d obs_;
  double inv_sigma_, min_depth_;
};

// A landmark seen in stereo from two states a and b: the tight coupling of VO
// into the TDCP graph, with the landmark eliminated as in the MSCKF
// (Mourikis and Roumeliotis, ICRA 2007). The point p_g that best explains
// both observations is solved inside (Gauss-Newton on its 3 coordinates,
// from the triangulation at a); the residual is the 6 whitened reprojection
// errors at that point, and the Jacobian is the variable-projection one,
// (I - H (H^T H)^-1 H^T) [dr/dT_a, dr/dT_b] with H = dr/dp: exact at zero
// residual (Golub and Pereyra 1973), the Gauss-Newton approximation
// elsewhere. Evaluate() returns false when the point falls behind a camera.
// Blocks: T_a, T_b.
class StereoPairFactor : public Factor {
 public:
  StereoPairFactor(const StereoRig& rig, const Eigen::Vector3d& obs_a, const Eigen::Vector3d& obs_b, double sigma_px);
  int ResidualSize() const override { return 6; }
  std::vector<bool> BlockIsPose() const override { return {true, true}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  StereoRig rig_;
  StereoReprojectionFactor fa_, fb_;
  Eigen::Vector3d obs_a_;
};

}  // namespace gvo::est
