#include "sensors/camera/image_effects.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace gvo::camera {
namespace {

Eigen::Matrix3d K() {
  Eigen::Matrix3d k;
  k << 400.0, 0.0, 255.5, 0.0, 400.0, 191.5, 0.0, 0.0, 1.0;
  return k;
}

TEST(ImageEffects, AllOffLeavesTheIdealImage) {
  cv::Mat img(384, 512, CV_8UC1);
  cv::randu(img, 0, 256);
  const cv::Mat before = img.clone();
  ImageEffects fx(ImageEffectsOptions{}, 1, 0);
  fx.Apply(&img, 0.0625, K(), cv::Mat(), Eigen::Isometry3d::Identity());
  EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0);
}

// EMVA 1288 (release 3.1, section 2.4) linear camera model: the temporal
// variance of the digital signal is sigma_y^2 = K^2 sigma_d^2 + K (mu_y - mu_y.dark)
// + 1/12 (quantisation), K the overall gain in DN per electron.
TEST(ImageEffects, ShotAndReadNoiseFollowThePhotonTransferLine) {
  ImageEffectsOptions o;
  o.noise = true;
  o.full_well_e = 6000.0;
  o.read_noise_e = 8.0;
  const double k_dn_per_e = 255.0 / o.full_well_e;
  for (double level : {20.0, 128.0}) {
    cv::Mat img(384, 512, CV_8UC1, cv::Scalar(level));
    ImageEffects fx(o, 42, 0);
    fx.Apply(&img, 0.0625, K(), cv::Mat(), Eigen::Isometry3d::Identity());
    cv::Scalar mean, sd;
    cv::meanStdDev(img, mean, sd);
    const double expected = k_dn_per_e * k_dn_per_e * o.read_noise_e * o.read_noise_e + k_dn_per_e * level + 1.0 / 12.0;
    EXPECT_NEAR(mean[0], level, 0.05) << level;
    EXPECT_NEAR(sd[0] * sd[0], expected, 0.03 * expected) << level;
  }
  // its own streams: the same seed repeats, the other camera differs
  cv::Mat a(64, 64, CV_8UC1, cv::Scalar(100)), b = a.clone(), c = a.clone();
  ImageEffects(o, 5, 0).Apply(&a, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
  ImageEffects(o, 5, 0).Apply(&b, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
  ImageEffects(o, 5, 1).Apply(&c, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

// The cos^4 law of natural (geometric) vignetting: E(theta) = E0 cos^4(theta)
// for a ray theta off the axis (e.g. W. J. Smith, Modern Optical Engineering, 4th ed., 2008, section 9.5).
TEST(ImageEffects, VignettingIsTheCosFourthLaw) {
  ImageEffectsOptions o;
  o.vignetting = true;
  cv::Mat img(384, 512, CV_8UC1, cv::Scalar(200));
  ImageEffects(o, 1, 0).Apply(&img, 0.0625, K(), cv::Mat(), Eigen::Isometry3d::Identity());
  const double theta = std::atan(std::hypot(255.5, 191.5) / 400.0);
  EXPECT_NEAR(img.at<uint8_t>(0, 0), 200.0 * std::pow(std::cos(theta), 4), 0.5);
  EXPECT_NEAR(img.at<uint8_t>(191, 255), 200.0, 0.5);
  const double theta_edge = std::atan(255.5 / 400.0);
  EXPECT_NEAR(img.at<uint8_t>(191, 0), 200.0 * std::pow(std::cos(theta_edge), 4), 0.7);
}

// A dot 5 m away while the camera moves 5 cm to its right during the
// exposure: the scene slides f b / z = 4 px to the left, and the dot becomes
// a streak 4 px long to the left of it, of the same total brightness.
TEST(ImageEffects, MotionBlurStretchesAlongTheImageMotion) {
  cv::Mat img = cv::Mat::zeros(384, 512, CV_32F);
  img.at<float>(100, 200) = 250.0f;
  const cv::Mat depth(384, 512, CV_32F, cv::Scalar(5.0f));
  Eigen::Isometry3d T_c1_c0 = Eigen::Isometry3d::Identity();
  T_c1_c0.translation() = Eigen::Vector3d(-0.05, 0.0, 0.0);  // c1 is 5 cm along c0's x
  const cv::Mat out = MotionBlur(img, K(), depth, T_c1_c0);
  int first = 512, last = -1;
  double sum = 0.0;
  for (int u = 0; u < 512; ++u)
    for (int v = 0; v < 384; ++v)
      if (out.at<float>(v, u) > 1.0f) {
        EXPECT_EQ(v, 100) << "the streak is horizontal";
        first = std::min(first, u);
        last = std::max(last, u);
        sum += out.at<float>(v, u);
      }
  EXPECT_EQ(first, 196);
  EXPECT_EQ(last, 200);
  EXPECT_NEAR(sum, 250.0, 0.01);
  // no motion, no blur
  const cv::Mat still = MotionBlur(img, K(), depth, Eigen::Isometry3d::Identity());
  EXPECT_EQ(cv::norm(still, img, cv::NORM_INF), 0.0);
}

// The hunting auto-exposure: an Ornstein-Uhlenbeck log2 gain with the stated
// stationary sigma and a lag-one correlation exp(-dt / tau).
TEST(ImageEffects, ExposureGainIsAnOrnsteinUhlenbeckProcess) {
  ImageEffectsOptions o;
  o.exposure = true;
  o.exposure_sigma_log2 = 0.25;
  o.exposure_tau_s = 1.0;
  ImageEffects fx(o, 9, 0);
  std::vector<double> g;
  for (int k = 0; k < 20000; ++k) {
    cv::Mat img(2, 2, CV_8UC1, cv::Scalar(100));
    fx.Apply(&img, 0.25, K(), cv::Mat(), Eigen::Isometry3d::Identity());
    g.push_back(fx.log2_gain());
    if (k == 0) {
      EXPECT_NEAR(img.at<uint8_t>(0, 0), std::min(255.0, 100.0 * std::exp2(g[0])), 0.51);
    }
  }
  double m = 0.0, s2 = 0.0, c1 = 0.0;
  for (double x : g) m += x / g.size();
  for (size_t i = 0; i < g.size(); ++i) {
    s2 += (g[i] - m) * (g[i] - m) / g.size();
    if (i > 0) c1 += (g[i] - m) * (g[i - 1] - m) / (g.size() - 1);
  }
  EXPECT_NEAR(std::sqrt(s2), 0.25, 0.02);
  EXPECT_NEAR(c1 / s2, std::exp(-0.25), 0.03);
}

// A bilinear warp reproduces a linear ramp exactly: shifted down by dy, I = 2 v becomes
// 2 (v - dy); rotated by theta about the centre c (OpenCV: counter-clockwise on screen), the
// output at x samples the input at R(-theta) about c. Only the right camera is warped.
TEST(ImageEffects, RectificationResidualIsAShiftAndARoll) {
  cv::Mat ramp(60, 80, CV_32F);
  for (int v = 0; v < ramp.rows; ++v)
    for (int u = 0; u < ramp.cols; ++u) ramp.at<float>(v, u) = static_cast<float>(2.0 * v + 0.5 * u);
  const cv::Mat shifted = RectificationResidual(ramp, 0.5, 0.0);
  EXPECT_NEAR(shifted.at<float>(30, 40), 2.0 * 29.5 + 0.5 * 40, 1e-3);
  const double theta = 1.0 * 3.14159265358979323846 / 180.0;
  const cv::Mat rolled = RectificationResidual(ramp, 0.0, 1.0);
  const double cu = 39.5, cv_ = 29.5, u = 60.0, v = 20.0;
  // the source point: dst = R(theta) (src - c) + c with OpenCV's y-down rotation
  const double du = u - cu, dv = v - cv_;
  const double su = cu + std::cos(theta) * du - std::sin(theta) * dv;
  const double sv = cv_ + std::sin(theta) * du + std::cos(theta) * dv;
  // warpAffine samples on a 1/32 px grid (OpenCV's INTER_BITS = 5): |error| <= 2.5 / 64
  EXPECT_NEAR(rolled.at<float>(20, 60), 2.0 * sv + 0.5 * su, 0.04);
  // the left camera is never warped
  ImageEffectsOptions o;
  o.rectification_dy_px = 1.0;
  cv::Mat img(40, 40, CV_8UC1);
  cv::randu(img, 0, 256);
  const cv::Mat before = img.clone();
  ImageEffects left(o, 3, 0), right(o, 3, 1);
  left.Apply(&img, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
  EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0);
  right.Apply(&img, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
  EXPECT_EQ(cv::norm(img.row(20), before.row(19), cv::NORM_INF), 0.0);  // a whole-pixel shift
}

// The optics blur is a Gaussian PSF: a step edge between two pixels blurred by it has a
// derivative profile equal to the sampled PSF, whose variance is sigma^2 (its second moment).
TEST(ImageEffects, OpticsBlurSpreadsAnEdgeBySigma) {
  for (double sigma : {0.8, 1.5}) {
    ImageEffectsOptions o;
    o.optics_blur_px = sigma;
    cv::Mat img(20, 200, CV_8UC1, cv::Scalar(20));
    img.colRange(100, 200).setTo(cv::Scalar(240));
    ImageEffects fx(o, 1, 0);
    fx.Apply(&img, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
    double sum = 0.0, m1 = 0.0, m2 = 0.0;
    for (int u = 80; u < 120; ++u) {
      const double d = img.at<uint8_t>(10, u + 1) - img.at<uint8_t>(10, u);
      sum += d;
      m1 += d * (u + 0.5);
    }
    m1 /= sum;
    for (int u = 80; u < 120; ++u) m2 += (img.at<uint8_t>(10, u + 1) - img.at<uint8_t>(10, u)) * (u + 0.5 - m1) * (u + 0.5 - m1);
    const double var = m2 / sum;
    std::printf("optics blur sigma %.2f px: edge variance %.3f px^2 (expected %.3f)\n", sigma, var, sigma * sigma);
    EXPECT_NEAR(var, sigma * sigma, 0.05 * sigma * sigma);
  }
}

// The residual distortion's tables invert the forward model: an ideal pixel at normalised x
// lands at x (1 + k1 |x|^2); the table at that landing pixel points back at the ideal pixel
// (checked at the corner, where the shift is largest, and at the principal point, where it is 0).
TEST(ImageEffects, DistortionMapsInvertTheRadialModel) {
  const double k1 = 0.01;
  cv::Mat mx, my;
  DistortionMaps(K(), cv::Size(512, 384), k1, &mx, &my);
  EXPECT_NEAR(mx.at<float>(191, 255), 255.0, 0.6);  // 0.5 px from the principal point (255.5, 191.5)
  for (const auto& [u, v] : {std::pair<double, double>{20.0, 30.0}, {400.0, 300.0}}) {
    const double x = (u - 255.5) / 400.0, y = (v - 191.5) / 400.0, f = 1.0 + k1 * (x * x + y * y);
    const double ud = 400.0 * x * f + 255.5, vd = 400.0 * y * f + 191.5;
    // the table at the nearest landing pixel, corrected by the local slope (about 1 px per px)
    const int iu = static_cast<int>(std::lround(ud)), iv = static_cast<int>(std::lround(vd));
    EXPECT_NEAR(mx.at<float>(iv, iu) + (ud - iu), u, 0.02) << u << "," << v;
    EXPECT_NEAR(my.at<float>(iv, iu) + (vd - iv), v, 0.02) << u << "," << v;
    std::printf("distortion k1 %.2f: ideal (%.0f, %.0f) lands at (%.2f, %.2f)\n", k1, u, v, ud, vd);
  }
}

// The pair's effects on two threads are those of the left camera and then the right, frame
// after frame (the exposure's state carries over): noise, exposure, optics blur, vignetting,
// distortion and the rectification residual all on, at 10 Hz. An error of either camera (motion
// blur without its depth map) reaches the caller.
TEST(ImageEffects, PairOnTwoThreadsIsTheCamerasOneAfterTheOther) {
  ImageEffectsOptions o;
  o.noise = o.exposure = o.vignetting = true;
  o.optics_blur_px = 0.45;
  o.distortion_k1 = 0.01;
  o.rectification_dy_px = 0.5;
  o.rectification_roll_deg = 0.1;
  ImageEffects seq_l(o, 7, 0), seq_r(o, 7, 1), par_l(o, 7, 0), par_r(o, 7, 1);
  PairInputs in;
  in.K_left = in.K_right = K();
  for (int frame = 0; frame < 4; ++frame) {
    cv::Mat left(384, 512, CV_8UC1), right(384, 512, CV_8UC1);
    cv::randu(left, 0, 256);
    cv::randu(right, 0, 256);
    cv::Mat a = left.clone(), b = right.clone(), c = left.clone(), d = right.clone();
    seq_l.Apply(&a, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
    seq_r.Apply(&b, 0.1, K(), cv::Mat(), Eigen::Isometry3d::Identity());
    ApplyPairEffects(&par_l, &par_r, &c, &d, 0.1, in);
    EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0.0) << frame;
    EXPECT_EQ(cv::norm(b, d, cv::NORM_INF), 0.0) << frame;
    EXPECT_GT(cv::norm(a, left, cv::NORM_INF), 0.0) << frame;  // the effects did something
  }
  o = ImageEffectsOptions{};
  o.motion_blur = true;
  ImageEffects blur_l(o, 7, 0), blur_r(o, 7, 1);
  cv::Mat l(48, 64, CV_8UC1, cv::Scalar(9)), r = l.clone();
  EXPECT_THROW(ApplyPairEffects(&blur_l, &blur_r, &l, &r, 0.1, in), std::invalid_argument);
  in.depth_left_m = cv::Mat(48, 64, CV_32FC1, cv::Scalar(5.0f));
  EXPECT_THROW(ApplyPairEffects(&blur_l, &blur_r, &l, &r, 0.1, in), std::invalid_argument);  // the right's
  in.depth_right_m = in.depth_left_m;
  EXPECT_NO_THROW(ApplyPairEffects(&blur_l, &blur_r, &l, &r, 0.1, in));
}

}  // namespace
}  // namespace gvo::camera
