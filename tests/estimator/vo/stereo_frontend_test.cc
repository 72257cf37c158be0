// The stereo front end against exact synthetic geometry (tests/testing/
// synthetic_stereo.h): a textured wall parallel to the image has the disparity
// f B / Z everywhere (Hartley and Zisserman 2004, sec. 11.1), and a sideways
// step of the camera by s moves every point by -f s / Z pixels.
#include "estimator/vo/stereo_frontend.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "tests/testing/synthetic_stereo.h"

namespace gvo::est {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

TEST(StereoFrontEnd, StereoMatchesGiveTheWallsDisparity) {
  const StereoRig rig = testing::SimulationRig();
  const testing::SyntheticWall wall(8.0);
  const Eigen::Vector3d cam(0, 0, 0);
  StereoFrontEnd fe(rig, FrontEndOptions{});
  fe.Track(wall.Render(rig, cam), wall.Render(rig, cam + Eigen::Vector3d(rig.baseline_m, 0, 0)));
  fe.Detect();
  const double expected = rig.fx * rig.baseline_m / 8.0;  // 11.83 px
  std::vector<double> err;
  for (const auto& f : fe.features())
    if (f.has_stereo) err.push_back(std::fabs((f.uv.x() - f.u_right) - expected));
  ASSERT_GT(err.size(), 200u) << "stereo matches of " << fe.features().size() << " corners";
  EXPECT_LT(Median(err), 0.05);
  EXPECT_LT(*std::max_element(err.begin(), err.end()), 0.5);
}

TEST(StereoFrontEnd, TracksASidewaysStep) {
  const StereoRig rig = testing::SimulationRig();
  const testing::SyntheticWall wall(6.0);
  const Eigen::Vector3d b(rig.baseline_m, 0, 0);
  StereoFrontEnd fe(rig, FrontEndOptions{});
  Eigen::Vector3d cam(0, 0, 0);
  fe.Track(wall.Render(rig, cam), wall.Render(rig, cam + b));
  fe.Detect();
  std::vector<std::pair<int64_t, Eigen::Vector2d>> before;
  for (const auto& f : fe.features()) before.emplace_back(f.id, f.uv);
  cam.x() += 0.1;
  fe.Track(wall.Render(rig, cam), wall.Render(rig, cam + b));
  const double expected = -rig.fx * 0.1 / 6.0;  // -6.57 px
  std::vector<double> err;
  for (const auto& f : fe.features())
    for (const auto& [id, uv] : before)
      if (id == f.id) err.push_back((f.uv - uv - Eigen::Vector2d(expected, 0)).norm());
  ASSERT_GT(err.size(), 0.9 * before.size());
  EXPECT_LT(Median(err), 0.05);
  EXPECT_EQ(fe.stats().tracked, static_cast<int>(err.size()));
}

TEST(StereoFrontEnd, AUniformViewHasNoFeatures) {
  const StereoRig rig = testing::SimulationRig();
  const cv::Mat grey(rig.height_px, rig.width_px, CV_8UC1, cv::Scalar(250));  // over-exposed
  StereoFrontEnd fe(rig, FrontEndOptions{});
  fe.Track(grey, grey);
  fe.Detect();
  EXPECT_EQ(fe.features().size(), 0u);
  EXPECT_NEAR(fe.stats().mean_intensity, 250.0, 1e-9);
}

TEST(StereoFrontEnd, RejectsImagesOfTheWrongSizeOrType) {
  const StereoRig rig = testing::SimulationRig();
  StereoFrontEnd fe(rig, FrontEndOptions{});
  const cv::Mat small(100, 100, CV_8UC1, cv::Scalar(0));
  const cv::Mat colour(rig.height_px, rig.width_px, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat ok(rig.height_px, rig.width_px, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(fe.Track(small, small), std::invalid_argument);
  EXPECT_THROW(fe.Track(colour, ok), std::invalid_argument);
  FrontEndOptions bad;
  bad.klt_window_px = 20;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("klt_window_px"), std::string::npos);
  EXPECT_THROW(StereoFrontEnd(rig, bad), std::invalid_argument);
}

}  // namespace
}  // namespace gvo::est
