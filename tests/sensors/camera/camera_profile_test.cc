// Camera profiles: ideal is today's camera; kitti's geometry against the KITTI calibration
// (Geiger et al., IJRR 2013; the shared clip's calib.txt); its noise against the EMVA 1288
// formula it was calibrated with (a second derivation: the model applied to a flat image and
// measured by Immerkaer's estimator); xb3 is the paper's geometry with kitti's sensor.
#include "sensors/camera/camera_profile.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace gvo::camera {
namespace {

TEST(CameraProfile, IdealIsTodaysCamera) {
  CameraProfile p;
  ASSERT_TRUE(CameraProfileByName("ideal", &p));
  const StereoCameraOptions defaults;
  EXPECT_EQ(p.width_px, defaults.width_px);
  EXPECT_EQ(p.height_px, defaults.height_px);
  EXPECT_DOUBLE_EQ(p.rate_hz, defaults.rate_hz);
  EXPECT_DOUBLE_EQ(p.hfov_deg, defaults.hfov_deg);
  EXPECT_DOUBLE_EQ(p.baseline_m, 0.24);
  EXPECT_FALSE(p.effects.Any());
  EXPECT_FALSE(CameraProfileByName("bumblebee", &p));
  EXPECT_EQ(CameraProfileNames(), (std::vector<std::string>{"ideal", "xb3", "kitti"}));
}

TEST(CameraProfile, KittiGeometryFromItsCalibration) {
  CameraProfile p;
  ASSERT_TRUE(CameraProfileByName("kitti", &p));
  EXPECT_EQ(p.width_px, 1241);
  EXPECT_EQ(p.height_px, 376);
  EXPECT_DOUBLE_EQ(p.rate_hz, 10.0);
  // fx = 718.856 px: the pinhole's focal length from the field of view
  EXPECT_NEAR(0.5 * p.width_px / std::tan(0.5 * p.hfov_deg * M_PI / 180.0), 718.856, 1e-9);
  EXPECT_NEAR(p.baseline_m, 0.5372, 1e-4);  // KITTI's 54 cm rig, as rectified
  StereoCameraOptions o;
  o.enabled = true;
  ApplyCameraProfile(p, &o);
  EXPECT_TRUE(o.enabled);  // the scenario's switches stay
  EXPECT_EQ(o.width_px, 1241);
  EXPECT_TRUE(o.effects.noise);
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

// Immerkaer's estimator (CVIU 64(2), 1996) on a flat image.
double NoiseSigma(const cv::Mat& grey) {
  const cv::Mat kernel = (cv::Mat_<double>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat conv;
  cv::filter2D(grey, conv, CV_64F, kernel);
  const cv::Mat inner = conv(cv::Rect(1, 1, grey.cols - 2, grey.rows - 2));
  return std::sqrt(M_PI / 2.0) * cv::sum(cv::abs(inner))[0] / (6.0 * (grey.cols - 2) * (grey.rows - 2));
}

TEST(CameraProfile, KittiNoiseIsTheCalibratedSigma) {
  CameraProfile p;
  ASSERT_TRUE(CameraProfileByName("kitti", &p));
  p.effects.exposure = false;  // the gain alone would move the grey level
  ImageEffects fx(p.effects, 11, 0);
  cv::Mat img(376, 1241, CV_8UC1, cv::Scalar(86));
  fx.Apply(&img, 0.1, Eigen::Matrix3d::Identity(), cv::Mat(), Eigen::Isometry3d::Identity());
  // EMVA 1288: sigma^2 = 255 g / FW + (255 r / FW)^2 grey^2, plus 1/12 of quantisation
  const double x = 255.0 / p.effects.full_well_e;
  const double expected = std::sqrt(86.0 * x + std::pow(p.effects.read_noise_e * x, 2) + 1.0 / 12.0);
  EXPECT_NEAR(expected, std::sqrt(2.27 * 2.27 - 0.51 * 0.51 + 1.0 / 12.0), 0.01);  // the calibration target
  EXPECT_NEAR(NoiseSigma(img), expected, 0.03 * expected);
}

TEST(CameraProfile, Xb3IsThePapersGeometryWithKittisSensor) {
  CameraProfile xb3, kitti;
  ASSERT_TRUE(CameraProfileByName("xb3", &xb3));
  ASSERT_TRUE(CameraProfileByName("kitti", &kitti));
  EXPECT_EQ(xb3.width_px, 512);
  EXPECT_DOUBLE_EQ(xb3.hfov_deg, 66.0);
  EXPECT_DOUBLE_EQ(xb3.baseline_m, 0.24);
  EXPECT_DOUBLE_EQ(xb3.rate_hz, 16.0);
  EXPECT_DOUBLE_EQ(xb3.effects.full_well_e, kitti.effects.full_well_e);
  EXPECT_DOUBLE_EQ(xb3.effects.exposure_sigma_log2, kitti.effects.exposure_sigma_log2);
}

}  // namespace
}  // namespace gvo::camera
