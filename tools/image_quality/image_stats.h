// `gvo image-stats`: the statistics of a stereo image folder that decide how visual odometry
// behaves on it, measured by the same code on simulated (a DATASET's stereo/) and real (KITTI)
// images, so that a simulated camera can be compared with a real one (docs/image_stats.md).
//
// Per frame of the left camera (every `stride`-th, at most max_frames):
// - photometry: the grey level's mean and histogram, the shares at or below 2 and at or above
//   253 (saturation), the noise sigma by Immerkaer's method ("Fast Noise Variance Estimation",
//   Computer Vision and Image Understanding 64(2), 1996: the Laplacian-difference mask
//   [1 -2 1; -2 4 -2; 1 -2 1], sigma = sqrt(pi/2) / (6 (W-2)(H-2)) sum |I * N|), the sharpness
//   (the variance of the 3x3 Laplacian), the exposure change from the frame before (the change
//   of the log mean grey), the vignetting profile (the mean grey in rings of the normalised
//   radius, over the centre ring's, averaged over the frames);
// - features: GFTT corners (the VO front end's quality level and spacing, up to gftt_max)
//   and ORB keypoints per image, the share of grid cells with a corner, the corner strength
//   (the smaller eigenvalue of the 3x3 structure tensor at each corner, cv::cornerMinEigenVal);
// - tracking: cohorts of GFTT corners started every cohort_every_frames, tracked frame to frame
//   by pyramidal Lucas-Kanade with the front end's window and levels and a forward-backward
//   check of fb_max_px; their survival after 1, 2, 5 and 10 frames, the forward-backward error
//   and the flow magnitude of the one-frame tracks (px per frame); with the camera's motion
//   (a KITTI folder's poses.txt, a DATASET's truth.csv), the speed and the flow per metre
//   travelled (the median flow of a frame step over the distance of that step, steps of 1 cm
//   or more): the flow against speed, comparable across platforms of different speeds;
// - stereo: the VO front end (estimator/vo/stereo_frontend.h) on each pair from scratch: the
//   share of its corners matched in the right image, their disparities and the matches' peak
//   normalised cross-correlation;
// - VO internals: the stereo VO (estimator/vo/stereo_vo.h, default options) over the scored
//   frames: the share of frames it tracks (status ok), the share of keyframes, and per tracked
//   frame the inlier ratio (pose inliers over the features carried over from the frame before)
//   and the inliers' median left-image reprojection error at the frame's pose;
//   with the camera's motion, its scale: the VO's path length over the reference's, summed over
//   the steps between tracked frames (1.0 for a VO whose stereo depth agrees with the motion;
//   a log's calibration that disagrees with its reference poses shows here).
//
// Pitfalls: the tracking cohorts need frames in order at a fixed stride; a folder shorter than
// 11 sampled frames gives no 10-frame survival (NaN).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "estimator/vo/stereo_frontend.h"
#include "estimator/vo/stereo_vo.h"
#include "sensors/common/validation.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/eval/distribution.h"

namespace gvo::tools {

struct ImageStatsOptions {
  int max_frames = 0;            // frames scored (0: all)
  int stride = 1;                // every stride-th frame
  int grid_cols = 8, grid_rows = 6;  // the cells of the corner coverage
  int gftt_max = 1000;           // corners per image at most
  int orb_max = 1000;            // ORB keypoints per image at most
  int vignetting_rings = 10;     // rings of the normalised radius (0 centre .. 1 corner)
  int cohort_every_frames = 10;  // a tracking cohort starts every this many sampled frames
  est::FrontEndOptions frontend; // GFTT, KLT and stereo settings (the VO's defaults)
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

constexpr std::array<int, 4> kSurvivalLags = {1, 2, 5, 10};

struct ImageStats {
  ImageStatsOptions options;
  std::string folder, layout;    // the folder and its layout ("dataset" or "kitti")
  int width_px = 0, height_px = 0;
  size_t frames_total = 0, frames_scored = 0;
  double frame_interval_s = 0.0; // median interval between scored frames
  // photometry
  std::array<double, 256> grey_histogram{};  // shares of the pixels of all scored frames
  Distribution grey_mean, dark_share, bright_share, noise_sigma, sharpness, exposure_change;
  std::vector<double> vignetting;            // per ring: mean grey / the centre ring's
  // features
  Distribution gftt_count, orb_count, cell_coverage, corner_strength;
  // tracking
  std::array<double, kSurvivalLags.size()> survival{};  // NaN where no cohort reached the lag
  std::array<size_t, kSurvivalLags.size()> survival_started{};
  Distribution fb_error_px, flow_px;
  // one-frame tracks alive after one frame, of those that started in the upper and in the lower
  // half of the image (NaN where none started): the sky and far scene against the near ground
  std::array<double, 2> survival_by_half{};
  std::string motion_source;     // "poses.txt", "truth.csv" or "" (no speed figures)
  Distribution speed_mps, flow_per_m;
  // stereo
  Distribution stereo_match_rate, disparity_px, stereo_ncc;
  // VO internals
  double vo_ok_share = 0.0, vo_keyframe_share = 0.0;  // NaN with fewer than 2 frames
  double vo_scale = 0.0;         // VO path over the reference path (NaN without poses)
  Distribution vo_inlier_ratio, vo_reprojection_px;
  // the values behind the histograms
  std::vector<double> flow_values_px, disparity_values_px, corner_strength_values;
  std::vector<std::string> notes;
};

// Scores the folder (tools/dataset/stereo_folder.h); throws InputError for a bad folder or
// frame (naming the file and frame) and for invalid options.
ImageStats ComputeImageStats(const StereoFolder& folder, const ImageStatsOptions& options);

// The noise sigma of a grey image by Immerkaer's method (the top of this file).
double ImmerkaerNoiseSigma(const cv::Mat& grey);
// The mean grey in `rings` rings of the normalised radius (0 at the centre, 1 at a corner).
std::vector<double> RingMeans(const cv::Mat& grey, int rings);

}  // namespace gvo::tools
