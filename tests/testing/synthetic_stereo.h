// A synthetic rectified stereo sequence with exact geometry, for the VO tests:
// a fronto-parallel textured wall at z_wall_m (in the world frame w: x right,
// y down, z forward, the OpenCV camera convention), seen by a pinhole pair
// whose left camera sits at a given position with the identity rotation. The
// image of a plane parallel to the image is an affine map of its texture, so
// each pixel is sampled exactly (bilinear) from the texture: the disparity is
// fx b / (z_wall - z_cam) everywhere, and a camera motion moves every point
// by a known amount. The texture is smoothed noise (band-limited, no
// repetition), drawn from a fixed seed.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/graph/factors.h"
#include "estimator/graph/stereo_factors.h"

namespace gvo::testing {

// The Bumblebee-like rig of the simulation: 512x384, 66 deg horizontal, 24 cm;
// T_cv maps a forward-looking vehicle frame (x forward, y left, z up) to c.
inline est::StereoRig SimulationRig() {
  est::StereoRig rig;
  rig.fx = rig.fy = 256.0 / std::tan(33.0 * M_PI / 180.0);
  rig.cx = 255.5;
  rig.cy = 191.5;
  rig.baseline_m = 0.24;
  rig.width_px = 512;
  rig.height_px = 384;
  rig.T_cv.setIdentity();
  rig.T_cv.topLeftCorner<3, 3>() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return rig;
}

// The same rig on the vehicle's mast: the left camera 0.35 m ahead, 0.12 m left and
// 1.45 m above the vehicle origin (sim/mjcf_world.h VehicleOptions::r_cv_inv).
inline est::StereoRig MastRig() {
  est::StereoRig rig = SimulationRig();
  rig.T_cv.topRightCorner<3, 1>() = -rig.T_cv.topLeftCorner<3, 3>() * Eigen::Vector3d(0.35, 0.12, 1.45);
  return rig;
}

class SyntheticWall {
 public:
  // texture of side_m x side_m metres at texel_m per texel, centred on the optical axis
  SyntheticWall(double z_wall_m, double side_m = 24.0, double texel_m = 0.015) : z_(z_wall_m), texel_(texel_m) {
    const int n = static_cast<int>(side_m / texel_m);
    cv::Mat noise(n, n, CV_32F);
    cv::RNG rng(12345);
    rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::Mat smooth;
    cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 3.0);  // blobs of ~5 cm
    cv::Mat coarse;
    cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 10.0);
    cv::Mat tex = smooth * 1.0 + coarse * 2.0;
    cv::normalize(tex, tex, 20, 235, cv::NORM_MINMAX);
    tex.convertTo(texture_, CV_8U);
    origin_ = 0.5 * side_m;
  }
  // The image of camera centre r_w (metres, world frame) with the identity rotation.
  cv::Mat Render(const est::StereoRig& rig, const Eigen::Vector3d& r_w) const {
    const double depth = z_ - r_w.z();
    // texture column = ((u - cx) depth / fx + r_x + origin) / texel
    const double sx = depth / (rig.fx * texel_), sy = depth / (rig.fy * texel_);
    cv::Mat A = (cv::Mat_<double>(2, 3) << sx, 0, (-rig.cx * depth / rig.fx + r_w.x() + origin_) / texel_,  //
                 0, sy, (-rig.cy * depth / rig.fy + r_w.y() + origin_) / texel_);
    cv::Mat out;
    cv::warpAffine(texture_, out, A, cv::Size(rig.width_px, rig.height_px), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(128));
    return out;
  }
  double z() const { return z_; }

 private:
  double z_, texel_, origin_ = 0.0;
  cv::Mat texture_;
};

}  // namespace gvo::testing
