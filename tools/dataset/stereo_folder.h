// Stereo image folders: the input of `gvo estimate --stereo DIR`.
//
// Layouts, recognised in this order:
// - a DATASET (DESIGN.md): DIR/stereo/ (or DIR itself) with left/ and right/
//   NNNNNN.png, frames.csv ("frame,gps_week,tow_s": the GPS time of each
//   exposure, t_s = seconds since the GPS epoch) and calib.yaml (OpenCV camera
//   YAML, sensors/camera/stereo_calib.h; the images must be rectified: zero
//   distortion, equal K, the same orientation);
// - KITTI odometry: image_0/ and image_1/ (or image_l/ and image_r/), PNG files
//   NNNNNN.png; calib.txt with the 3x4 projection matrices P0 and P1 (lines
//   "P0: 12 numbers" as KITTI ships them, or two unlabelled lines of 12
//   numbers); times.txt (one time in seconds per frame) when present, else
//   frames at kitti_rate_hz from t = 0. fx, fy, cx, cy come from P0 and the
//   baseline from P1[0][3] = -fx * baseline. There is no vehicle: T_cv is the
//   axis permutation of a forward-looking camera at the vehicle origin
//   (c: x right, y down, z forward; v: x forward, y left, z up).
// Every frame is checked when it is loaded: a missing file, an unreadable or
// corrupt PNG, a colour or 16-bit image, or a size that differs from frame 0
// throws InputError naming the file and the frame index.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "estimator/graph/factors.h"
#include "estimator/graph/stereo_factors.h"

namespace gvo::tools {

struct StereoFolder {
  std::string dir;
  std::string layout;                 // "dataset" or "kitti"
  est::StereoRig rig;
  std::vector<std::string> left, right;  // image paths per frame
  std::vector<double> t_s;               // frame times (s)
};

// Opens DIR; throws InputError naming the file (and line) on a bad layout or calibration.
StereoFolder OpenStereoFolder(const std::string& dir, double kitti_rate_hz = 10.0);

// The calibration and frame times of a DATASET's stereo/ folder (calib.yaml and
// frames.csv with n_frames rows) without its images: for pairs that are handed
// over in memory (tools/simulate/stereo_pipeline.h). `left`/`right` stay empty.
StereoFolder OpenStereoCalibration(const std::string& stereo_dir, size_t n_frames);

// Loads frame i (left or right) as 8-bit grayscale; throws InputError.
cv::Mat LoadStereoImage(const StereoFolder& folder, size_t i, bool right);

// KITTI poses.txt: one row-major 3x4 [R | t] per line, the left camera of each
// frame in the first frame's camera frame (T_c0_ck). Throws InputError naming
// file and line.
std::vector<Eigen::Matrix4d> ReadKittiPoses(const std::string& path);

// KITTI times.txt: one time in seconds a line (blank lines skipped), strictly increasing.
// Throws InputError naming file and line.
std::vector<double> ReadKittiTimes(const std::string& path);

}  // namespace gvo::tools
