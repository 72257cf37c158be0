#include "sensors/camera/stereo_renderer.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "tests/testing/stereo_scene.h"

namespace gvo::camera {
namespace {

using testing::DataPtr;
using testing::ModelPtr;

constexpr double kPi = 3.14159265358979323846;
// the cameras of the test scene (and of sim/mjcf_world.cc), in the vehicle frame
const Eigen::Vector3d kLeftInV(0.35, 0.12, 1.45);
constexpr double kBaseline_m = 0.24;
constexpr double kFovyDeg = 51.94;
constexpr int kW = 512, kH = 384;

// Pinhole focal length from MuJoCo's vertical field of view (mjModel.cam_fovy
// is "y-field of view (deg)", mjmodel.h), square pixels.
double FocalPx() { return 0.5 * kH / std::tan(0.5 * kFovyDeg * kPi / 180.0); }

// A world point seen by the left camera of a vehicle at the origin with no
// rotation, in OpenCV camera coordinates, written out from DESIGN.md's frames:
// x_c right = -y_v, y_c down = -z_v, z_c forward = x_v.
Eigen::Vector3d InLeftCamera(const Eigen::Vector3d& p_w, double baseline_shift_m = 0.0) {
  const Eigen::Vector3d d = p_w - kLeftInV;
  return Eigen::Vector3d(-d.y() - baseline_shift_m, -d.z(), d.x());
}
Eigen::Vector2d Project(const Eigen::Vector3d& p_c) {
  const double f = FocalPx();
  return Eigen::Vector2d(0.5 * (kW - 1) + f * p_c.x() / p_c.z(), 0.5 * (kH - 1) + f * p_c.y() / p_c.z());
}

TEST(CameraFrames, MujocoCameraToOpenCv) {
  // C_mc flips y (up -> down) and z (backward -> forward)
  EXPECT_TRUE(C_mc().isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
  for (double yaw : {0.0, 0.5 * kPi}) {
    ModelPtr m = testing::LoadXml(testing::StereoSceneXml(Eigen::Vector3d(1.0, 2.0, 0.5), yaw));
    ASSERT_TRUE(m);
    DataPtr d(mj_makeData(m.get()));
    mj_kinematics(m.get(), d.get());
    mj_comPos(m.get(), d.get());
    mj_camlight(m.get(), d.get());
    const int left = CameraId(m.get(), "camera_left");
    const Eigen::Isometry3d T_wc = CameraPoseInWorld(d.get(), left);
    // the vehicle's axes in the world, then c's axes from the frame table
    const Eigen::Vector3d x_v(std::cos(yaw), std::sin(yaw), 0), y_v(-std::sin(yaw), std::cos(yaw), 0), z_v(0, 0, 1);
    EXPECT_LT((T_wc.linear().col(0) - (-y_v)).norm(), 1e-9) << "x_c is the vehicle's right";
    EXPECT_LT((T_wc.linear().col(1) - (-z_v)).norm(), 1e-9) << "y_c is down";
    EXPECT_LT((T_wc.linear().col(2) - x_v).norm(), 1e-9) << "z_c looks forward";
    const Eigen::Vector3d r_cw_inw = Eigen::Vector3d(1.0, 2.0, 0.5) + 0.35 * x_v + 0.12 * y_v + 1.45 * z_v;
    EXPECT_LT((T_wc.translation() - r_cw_inw).norm(), 1e-9);
    // the same from the model alone, in the body
    const Eigen::Isometry3d T_vc = CameraPoseInBody(m.get(), left);
    EXPECT_LT((T_vc.translation() - kLeftInV).norm(), 1e-12);
    Eigen::Matrix3d C_vc;
    C_vc << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    EXPECT_LT((T_vc.linear() - C_vc).norm(), 1e-12);
  }
  ModelPtr m = testing::LoadXml(testing::StereoSceneXml(Eigen::Vector3d::Zero(), 0.0));
  EXPECT_THROW(CameraId(m.get(), "camera_middle"), std::invalid_argument);
}

TEST(DepthFromBuffer, InvertsTheGlFrustumDepth) {
  // glFrustum (OpenGL 2.1 reference pages): z_ndc = (f + n) / (f - n) - 2 f n / ((f - n) z)
  // for a point at distance z in front of the camera; window depth (glDepthRange 0, 1) d = (z_ndc + 1) / 2.
  const double n = 0.2, f = 100.0;
  for (double z : {0.2, 0.5, 1.0, 7.65, 33.0, 99.0}) {
    const double z_ndc = (f + n) / (f - n) - 2.0 * f * n / ((f - n) * z);
    const double d = 0.5 * (z_ndc + 1.0);
    EXPECT_NEAR(DepthFromBuffer(d, n, f), z, 1e-9 * z) << z;
  }
  EXPECT_EQ(DepthFromBuffer(1.0, n, f), 0.0);  // cleared: nothing drawn
}

class Rendered : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = testing::LoadXml(testing::StereoSceneXml(Eigen::Vector3d::Zero(), 0.0));
    ASSERT_TRUE(model_);
    data_.reset(mj_makeData(model_.get()));
    mj_forward(model_.get(), data_.get());
    try {
      renderer_ = std::make_unique<StereoRenderer>(model_.get(), StereoRendererOptions{});
    } catch (const GlUnavailableError& e) {
      GTEST_SKIP() << "no offscreen GL context (install libosmesa6, or libegl1 and libegl-mesa0 with GVO_GL=egl): "
                   << e.what();
    }
    renderer_->Render(data_.get(), true, &img_);
  }
  ModelPtr model_;
  DataPtr data_;
  std::unique_ptr<StereoRenderer> renderer_;
  StereoImages img_;
};

TEST_F(Rendered, GrayscaleImagesOfTheRequestedSize) {
  for (const cv::Mat* im : {&img_.left, &img_.right}) {
    ASSERT_EQ(im->type(), CV_8UC1);
    EXPECT_EQ(im->cols, kW);
    EXPECT_EQ(im->rows, kH);
    // the wall (grey 0.3) fills the bottom row, the (black) sky the top row: rows top-down
    EXPECT_NEAR(im->at<uint8_t>(kH - 1, kW / 2), 0.3 * 255, 1.5);
    EXPECT_EQ(im->at<uint8_t>(0, kW / 2), 0);
  }
  EXPECT_EQ(img_.depth_left_m.type(), CV_32FC1);
  EXPECT_NEAR(renderer_->near_m(), 0.2, 1e-6);   // znear 0.02 x extent 10
  EXPECT_NEAR(renderer_->far_m(), 100.0, 1e-4);  // zfar 10 x extent 10
  // the same state renders the same bytes
  StereoImages again;
  renderer_->Render(data_.get(), false, &again);
  EXPECT_EQ(cv::norm(again.left, img_.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(again.right, img_.right, cv::NORM_INF), 0.0);
  EXPECT_TRUE(again.depth_left_m.empty());
}

TEST_F(Rendered, StereoPairTriangulatesTheDiscs) {
  const auto left = testing::FindDiscs(img_.left), right = testing::FindDiscs(img_.right);
  const double f = FocalPx();
  Eigen::Vector2d mean_l = Eigen::Vector2d::Zero();  // a principal point off by half a pixel would show here
  double max_px = 0.0, max_rel_depth = 0.0, max_row = 0.0, max_m = 0.0;
  for (const Eigen::Vector3d& p_w : testing::StereoSceneDiscs()) {
    const Eigen::Vector3d p_c = InLeftCamera(p_w);
    const Eigen::Vector2d uv_l = Project(p_c), uv_r = Project(InLeftCamera(p_w, kBaseline_m));
    const Eigen::Vector2d fl = testing::Nearest(left, uv_l, 3.0), fr = testing::Nearest(right, uv_r, 3.0);
    ASSERT_TRUE(fl.allFinite()) << "no disc near " << uv_l.transpose() << " in the left image";
    ASSERT_TRUE(fr.allFinite()) << "no disc near " << uv_r.transpose() << " in the right image";
    mean_l += (fl - uv_l) / testing::StereoSceneDiscs().size();
    max_px = std::max({max_px, (fl - uv_l).norm(), (fr - uv_r).norm()});
    max_row = std::max(max_row, std::fabs(fl.y() - fr.y()));
    // triangulate: z = f b / disparity
    const double z = f * kBaseline_m / (fl.x() - fr.x());
    const Eigen::Vector3d q_c((fl.x() - 0.5 * (kW - 1)) * z / f, (fl.y() - 0.5 * (kH - 1)) * z / f, z);
    max_rel_depth = std::max(max_rel_depth, std::fabs(z - p_c.z()) / p_c.z());
    max_m = std::max(max_m, (q_c - p_c).norm());
  }
  std::printf("discs: max image error %.3f px, max row difference %.3f px, max depth error %.2f %%, max 3-D error %.3f m\n",
              max_px, max_row, 100.0 * max_rel_depth, max_m);
  std::printf("mean left image error (%.3f, %.3f) px\n", mean_l.x(), mean_l.y());
  EXPECT_LT(mean_l.norm(), 0.1);
  EXPECT_LT(max_px, 0.15);
  EXPECT_LT(max_row, 0.15);
  EXPECT_LT(max_rel_depth, 0.01);
}

TEST_F(Rendered, DepthMapsMatchTheWallAndTheDiscs) {
  const double wall_z = testing::kStereoSceneWallX_m - kLeftInV.x();  // both cameras: 7.65 m
  for (const cv::Mat* dm : {&img_.depth_left_m, &img_.depth_right_m}) {
    const cv::Mat& gray = dm == &img_.depth_left_m ? img_.left : img_.right;
    double max_err = 0.0;
    int wall = 0, sky = 0;
    for (int r = 0; r < kH; ++r)
      for (int c = 0; c < kW; ++c) {
        const int g = gray.at<uint8_t>(r, c);
        const float z = dm->at<float>(r, c);
        if (g == 0) {
          ++sky;
          EXPECT_EQ(z, 0.0f) << r << " " << c;
        } else if (std::abs(g - 77) <= 2) {
          ++wall;
          max_err = std::max(max_err, std::fabs(z - wall_z));
        }
      }
    std::printf("wall at %.2f m: %d px, max depth error %.2e m; %d sky px\n", wall_z, wall, max_err, sky);
    EXPECT_GT(wall, kW * kH / 2);
    EXPECT_GT(sky, kW * 20);
    EXPECT_LT(max_err, 2e-3);
  }
  // each disc's centre pixel sees its face
  const auto left = testing::FindDiscs(img_.left);
  for (const Eigen::Vector3d& p_w : testing::StereoSceneDiscs()) {
    const Eigen::Vector2d uv = testing::Nearest(left, Project(InLeftCamera(p_w)), 3.0);
    ASSERT_TRUE(uv.allFinite());
    const double z = img_.depth_left_m.at<float>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x())));
    EXPECT_NEAR(z, p_w.x() - testing::kStereoSceneDiscFace_m - kLeftInV.x(), 2e-3) << p_w.transpose();
  }
}

// The scenario's camera: options name each key as the scenario does, with its range.
TEST(StereoCameraOptions, CheckNamesTheScenarioKeys) {
  std::string why;
  EXPECT_TRUE(StereoCameraOptions().IsValid(&why)) << why;
  StereoCameraOptions o;
  o.hfov_deg = 5.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "camera.hfov_deg: value 5 is out of range [10, 150]");
  o = StereoCameraOptions();
  o.effects.vignetting_strength = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "camera.effects.vignetting_strength: value 1.5 is out of range [0, 1]");
  EXPECT_FALSE(o.effects.IsValid(&why));
  EXPECT_EQ(why, "camera.effects.vignetting_strength: value 1.5 is out of range [0, 1]");
}

TEST(StereoRenderer, RejectsAModelWithoutTheCamerasOrATooSmallBuffer) {
  ModelPtr m = testing::LoadXml(testing::StereoSceneXml(Eigen::Vector3d::Zero(), 0.0));
  StereoRendererOptions o;
  o.right_camera = "camera_middle";
  EXPECT_THROW(StereoRenderer(m.get(), o), std::invalid_argument);
  o = StereoRendererOptions{};
  o.width_px = 1024;  // the model's offscreen buffer is 512 x 384
  EXPECT_THROW(StereoRenderer(m.get(), o), std::invalid_argument);
}

}  // namespace
}  // namespace gvo::camera
