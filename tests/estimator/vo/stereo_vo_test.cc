// Stereo VO on exact synthetic sequences (tests/testing/synthetic_stereo.h):
// a camera drives toward a textured wall at 16 Hz; the truth is the camera
// position that drew each pair. The real-image check (KITTI) is in
// tests/tools/real_data_test.cc.
#include "estimator/vo/stereo_vo.h"

#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "tests/testing/synthetic_stereo.h"

namespace gvo::est {
namespace {

// The vehicle position in g (the first vehicle frame) of a camera at r_w, c = identity rotation.
Eigen::Vector3d VehicleInG(const StereoRig& rig, const Eigen::Vector3d& r_w) {
  // g's axes are v's at the start: forward = c's z, left = -c's x, up = -c's y
  return rig.T_cv.topLeftCorner<3, 3>().transpose() * r_w;
}

struct Drive {
  std::vector<Eigen::Vector3d> truth_g;
  std::vector<VoFrame> frames;
};

// 16 Hz, 1 m/s toward a wall 12 m ahead, with a gentle sideways weave; frames
// in [blank_from, blank_to) show a uniform grey view (a covered lens).
Drive RunDrive(double seconds, int blank_from = -1, int blank_to = -1) {
  const StereoRig rig = testing::SimulationRig();
  const testing::SyntheticWall wall(12.0);
  StereoVo vo(rig, VoOptions{});
  Drive d;
  const cv::Mat grey(rig.height_px, rig.width_px, CV_8UC1, cv::Scalar(90));
  const int n = static_cast<int>(seconds * 16.0) + 1;
  for (int i = 0; i < n; ++i) {
    const double t = i / 16.0;
    const Eigen::Vector3d r_w(0.2 * std::sin(0.8 * t), 0.0, 1.0 * t);
    d.truth_g.push_back(VehicleInG(rig, r_w));
    const bool blank = i >= blank_from && i < blank_to;
    const cv::Mat l = blank ? grey : wall.Render(rig, r_w);
    const cv::Mat r = blank ? grey : wall.Render(rig, r_w + Eigen::Vector3d(rig.baseline_m, 0, 0));
    vo.AddFrame(t, l, r);
  }
  d.frames = vo.frames();
  return d;
}

Eigen::Vector3d PositionInG(const VoFrame& f) { return Se3Inverse(f.T_vg).topRightCorner<3, 1>(); }

TEST(StereoVo, StraightDriveTowardAWallHasSmallDrift) {
  const Drive d = RunDrive(4.0);
  ASSERT_EQ(d.frames.size(), d.truth_g.size());
  int ok = 0;
  for (const auto& f : d.frames) ok += f.status == VoStatus::kOk;
  EXPECT_EQ(ok, static_cast<int>(d.frames.size()) - 1);  // all but the first
  // 4 m travelled; the end-point error measured when this was written was ~1 mm
  const double err = (PositionInG(d.frames.back()) - d.truth_g.back()).norm();
  std::cout << "straight drive: end-point error " << err << " m over 4 m, rotation "
            << Se3Log(d.frames.back().T_vg).tail<3>().norm() << " rad\n";
  EXPECT_LT(err, 0.02) << "end-point error " << err << " m over 4 m";
  // the orientation stays the identity (the camera never turns)
  EXPECT_LT(Se3Log(d.frames.back().T_vg).tail<3>().norm(), 2e-3);
}

TEST(StereoVo, ACoveredLensIsReportedAndBridgedWithoutAWildPose) {
  // frames 20..27 (0.5 s) see nothing
  const Drive d = RunDrive(4.0, 20, 28);
  for (int i = 20; i < 28; ++i) EXPECT_EQ(d.frames[i].status, VoStatus::kFewFeatures) << "frame " << i;
  // VO recovers after the outage
  int ok_after = 0;
  for (size_t i = 29; i < d.frames.size(); ++i) ok_after += d.frames[i].status == VoStatus::kOk;
  EXPECT_EQ(ok_after, static_cast<int>(d.frames.size()) - 29);
  // no frame jumps: each motion within what the vehicle can do in 1/16 s
  for (size_t i = 1; i < d.frames.size(); ++i) {
    const double step = (PositionInG(d.frames[i]) - PositionInG(d.frames[i - 1])).norm();
    EXPECT_LT(step, 0.2) << "frame " << i;
  }
  // the outage is bridged by the constant-velocity prediction: the error stays small
  const double err = (PositionInG(d.frames.back()) - d.truth_g.back()).norm();
  std::cout << "covered lens: end-point error " << err << " m\n";
  EXPECT_LT(err, 0.15) << "end-point error " << err << " m";
}

TEST(StereoVo, RejectsBadOptionsAndTimes) {
  VoOptions o;
  o.window_keyframes = 1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("window_keyframes"), std::string::npos);
  EXPECT_THROW(StereoVo(testing::SimulationRig(), o), std::invalid_argument);
  StereoVo vo(testing::SimulationRig(), VoOptions{});
  const cv::Mat grey(384, 512, CV_8UC1, cv::Scalar(90));
  vo.AddFrame(1.0, grey, grey);
  EXPECT_THROW(vo.AddFrame(1.0, grey, grey), std::invalid_argument);
}

}  // namespace
}  // namespace gvo::est
