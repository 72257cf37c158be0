// Image realism for the rendered stereo pair: each effect has its own off
// switch, and all off (the default) leaves the ideal image untouched.
//
//   exposure      automatic exposure that hunts: a log2 gain that follows an
//                 Ornstein-Uhlenbeck process (stationary sigma, time constant),
//                 one per camera, sampled at each frame;
//   vignetting    the cos^4 law of natural vignetting, I = I0 cos^4(theta),
//                 theta the angle of the pixel's ray from the optical axis,
//                 blended by `vignetting_strength` (1 = the full law);
//   motion blur   each pixel stretched along its own image motion during the
//                 exposure: its ray, its depth and the camera's motion over
//                 exposure_time_s give where it moves; the pixel is the mean
//                 of the image sampled along that segment;
//   optics blur   the lens's point spread, a Gaussian of sigma optics_blur_px;
//   rectification the residual of a stereo rectification (right camera only):
//                 the image rotated by rectification_roll_deg about its centre
//                 and shifted down by rectification_dy_px, resampled bilinearly
//                 (cv::warpAffine), as a real rectification resamples;
//   distortion    a residual radial lens distortion that the rectification left (both
//                 images): an ideal pixel at normalised x lands at x (1 + distortion_k1 |x|^2),
//                 resampled bilinearly (cv::remap);
//   noise         the linear camera model of EMVA 1288: electrons
//                 = grey / 255 x full_well_e, shot noise (Poisson, drawn as a
//                 normal of variance equal to the mean) and read noise (normal,
//                 read_noise_e), then quantised to 8 bits. Both normals are drawn by
//                 the ziggurat sampler (Rng::ZigguratNormal), one per pixel and stream.
// Order: motion blur, optics blur, distortion, rectification, vignetting, exposure gain, noise, quantisation. The
// random streams (exposure, shot, read) are separate Rngs, seeded from the
// scenario, one sub-stream per camera (left 0, right 1).
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "sensors/common/rng.h"
#include "sensors/common/validation.h"

namespace gvo::camera {

struct ImageEffectsOptions {
  bool noise = false;                 // shot and read noise
  double full_well_e = 6000.0;        // electrons at grey 255
  double read_noise_e = 8.0;          // read noise, electrons RMS
  bool exposure = false;              // hunting automatic exposure
  double exposure_sigma_log2 = 0.25;  // stationary sigma of the log2 gain
  double exposure_tau_s = 3.0;        // its time constant
  bool vignetting = false;            // cos^4 fall-off
  double vignetting_strength = 1.0;   // 0 none .. 1 the full cos^4 law
  bool motion_blur = false;           // stretch along the image motion
  double exposure_time_s = 0.008;     // shutter time for the blur
  double optics_blur_px = 0.0;        // lens PSF sigma, px; 0: off
  double rectification_dy_px = 0.0;   // right image: vertical misalignment, px
  double rectification_roll_deg = 0.0;  // right image: roll about its centre
  double distortion_k1 = 0.0;         // residual radial distortion (normalised radius); 0: off
  // The ranges, each key by its scenario name under camera.effects: (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
  bool Rectification() const { return rectification_dy_px != 0.0 || rectification_roll_deg != 0.0; }
  bool Any() const {
    return noise || exposure || vignetting || motion_blur || optics_blur_px > 0.0 || Rectification() || distortion_k1 != 0.0;
  }
};

// The random state of one camera's effects.
class ImageEffects {
 public:
  // stream seeds: the scenario's streams "camera_exposure", "camera_shot_noise"
  // and "camera_read_noise", and the camera index (0 left, 1 right)
  ImageEffects(const ImageEffectsOptions& options, uint64_t base_seed, int camera_index);
  // Applies the effects to one CV_8UC1 image taken dt_s after the previous one.
  // K: the pinhole matrix. For motion blur, depth_m (CV_32FC1, 0 = far) and
  // T_c1_c0, the camera's motion over the exposure (c0 at its start, c1 at
  // its end; maps c0-coordinates into c1).
  void Apply(cv::Mat* image, double dt_s, const Eigen::Matrix3d& K, const cv::Mat& depth_m,
             const Eigen::Isometry3d& T_c1_c0);
  double log2_gain() const { return log2_gain_; }

 private:
  ImageEffectsOptions o_;
  int camera_ = 0;
  Rng exposure_, shot_, read_;
  double log2_gain_ = 0.0;
  bool started_ = false;
  cv::Mat distortion_map_x_, distortion_map_y_;  // built at the first image
  cv::Mat vignetting_gain_;                       // likewise: each pixel's cos^4 factor
  Eigen::Matrix3d tables_K_ = Eigen::Matrix3d::Zero();  // the K of both tables (rebuilt when it changes)
};

// Both cameras' effects on one stereo pair: the right image's on a second thread while the
// left's run on this one. Each camera's state and random streams are its own, so the bytes are
// those of applying the left and then the right (tested); it halves the effects' wall time on
// two cores, where they cost about as much as the render itself. K, depth and T_c1_c0 as in
// ImageEffects::Apply, per camera. An exception of either is rethrown here.
struct PairInputs {
  Eigen::Matrix3d K_left = Eigen::Matrix3d::Identity(), K_right = Eigen::Matrix3d::Identity();
  cv::Mat depth_left_m, depth_right_m;  // empty without motion blur
  Eigen::Isometry3d T_c1_c0_left = Eigen::Isometry3d::Identity(), T_c1_c0_right = Eigen::Isometry3d::Identity();
};
void ApplyPairEffects(ImageEffects* left, ImageEffects* right, cv::Mat* image_left, cv::Mat* image_right, double dt_s,
                      const PairInputs& in);

// The residual distortion's remap tables (exposed for tests): for each output pixel, the
// ideal image's pixel that lands there (the inverse of x -> x (1 + k1 |x|^2), by fixed-point
// iteration), K the pinhole matrix.
void DistortionMaps(const Eigen::Matrix3d& K, cv::Size size, double k1, cv::Mat* map_x, cv::Mat* map_y);

// The rectification residual alone (exposed for tests): image_f (CV_32F) rotated by roll_deg
// about its centre and shifted down by dy_px, bilinear, the border replicated.
cv::Mat RectificationResidual(const cv::Mat& image_f, double dy_px, double roll_deg);

// The motion blur alone (exposed for tests): each pixel averaged along its
// image motion from the start to the end of the exposure.
cv::Mat MotionBlur(const cv::Mat& image_f, const Eigen::Matrix3d& K, const cv::Mat& depth_m,
                   const Eigen::Isometry3d& T_c1_c0);

}  // namespace gvo::camera
