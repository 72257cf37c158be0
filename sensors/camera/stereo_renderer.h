// The stereo camera pair, rendered by MuJoCo from one physics state.
//
// The renderer draws two fixed cameras of the model (named in the options)
// offscreen (sensors/camera/gl_context.h), from the same mjData: both images
// show the same instant. Each image is 8-bit grayscale (CV_8UC1, rows
// top-down, OpenCV's convention: pixel (u, v) has its centre at u columns
// right and v rows down from the top-left pixel's centre). A depth map
// (CV_32FC1, metres along the camera's optical axis, 0 where nothing was
// drawn: the sky or beyond the far plane) comes from the depth buffer.
//
// Frames. MuJoCo cameras look down their -z axis with y up. This module
// converts once to the OpenCV camera frame c (x right, y down, z forward):
// C_mc = diag(1, -1, -1) maps c-coordinates into MuJoCo-camera coordinates.
// CameraPoseInWorld and CameraPoseInBody return the c frame's pose.
//
// Depth. The depth buffer d in [0, 1] is non-linear: with near = znear x
// extent and far = zfar x extent (the model's vis.map and stat.extent, the
// glFrustum of MuJoCo 2.2.2, depth range [0, 1]),
//   z = near far / (far - d (far - near)).
// Its resolution is about z^2 / near x 2^-24 per step, so keep near as large
// as the scene allows (sim/mjcf_world.cc sets znear 0.2 m).
//
// The model must allow an offscreen buffer of at least the image size
// (<visual><global offwidth offheight/>) and should disable multisampling
// (<quality offsamples="0"/>): 4x multisampling halves the rate on llvmpipe
// (MEASURED.md) for little gain in features.
#pragma once

#include <array>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "sensors/camera/gl_context.h"
#include "sensors/camera/image_effects.h"

struct mjModel_;
typedef struct mjModel_ mjModel;
struct mjData_;
typedef struct mjData_ mjData;

namespace gvo::camera {

// c (OpenCV camera) coordinates into MuJoCo camera coordinates: diag(1, -1, -1).
Eigen::Matrix3d C_mc();

// Camera id of a named camera; throws std::invalid_argument naming it if absent.
int CameraId(const mjModel* model, const std::string& name);
// T_wc: the c frame of a camera in MuJoCo's world frame, at the state of `data`
// (after mj_forward, or mj_kinematics, mj_comPos and mj_camlight: mj_kinematics
// alone leaves the cameras where they were).
Eigen::Isometry3d CameraPoseInWorld(const mjData* data, int camera_id);
// T_bc: the c frame of a camera in the frame of the body it is attached to (from the model alone).
Eigen::Isometry3d CameraPoseInBody(const mjModel* model, int camera_id);
// Metric depth (m) from a depth-buffer value in [0, 1]; 0 for d >= 1 (nothing drawn).
double DepthFromBuffer(double d, double near_m, double far_m);

struct StereoRendererOptions {
  std::string left_camera = "camera_left";    // the model's camera names
  std::string right_camera = "camera_right";
  int width_px = 512;                         // image size
  int height_px = 384;
  GlContextOptions gl;                        // the offscreen GL context
  // geom groups drawn (mjvOption.geomgroup); MuJoCo's default shows groups 0-2
  std::array<unsigned char, 6> geom_groups = {1, 1, 1, 0, 0, 0};
  bool IsValid(std::string* why) const;
};

// The scenario's camera: section (`gvo simulate`). Off by default, so a
// scenario without it writes no stereo/.
struct StereoCameraOptions {
  bool enabled = false;       // render the stereo pair into DATASET/stereo/
  double rate_hz = 16.0;      // frames per second of simulated time, from t = 0
  int width_px = 512;         // image size
  int height_px = 384;
  double hfov_deg = 66.0;     // horizontal field of view; the vertical one follows from the size
  bool write_images = true;   // false: only frames.csv and calib.yaml (no rendering)
  bool in_memory = false;     // `gvo run`: hand the pairs to VO in memory and write no PNGs
  ImageEffectsOptions effects;       // image realism (sensors/camera/image_effects.h), all off by default
  bool sun = false;                  // light the world from the sun direction below (else the fixed default light)
  double sun_azimuth_deg = 135.0;    // from north towards east
  double sun_elevation_deg = 35.0;   // above the horizon
  // The ranges, each key by its scenario name under camera: (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
  // MuJoCo's vertical field of view for hfov_deg at this size (square pixels).
  double FovyDeg() const;
};

struct StereoImages {
  cv::Mat left, right;                  // CV_8UC1, top row first
  cv::Mat depth_left_m, depth_right_m;  // CV_32FC1, z along the optical axis (m); empty unless asked
};

class StereoRenderer {
 public:
  // Creates the GL context (GlUnavailableError without one) and MuJoCo's
  // render context for `model` (kept by pointer: it must outlive the
  // renderer). Throws std::invalid_argument if a camera is missing or the
  // model's offscreen buffer is smaller than the image.
  StereoRenderer(const mjModel* model, const StereoRendererOptions& options);
  ~StereoRenderer();
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  // Renders both cameras from `data` (its positions and cameras must be
  // current: mj_forward, or mj_kinematics, mj_comPos and mj_camlight). With
  // `depth`, also the depth maps.
  void Render(const mjData* data, bool depth, StereoImages* out);

  int left_camera_id() const { return cam_[0]; }
  int right_camera_id() const { return cam_[1]; }
  double near_m() const { return near_m_; }
  double far_m() const { return far_m_; }
  const GlContext& gl() const { return *gl_; }

 private:
  struct Mj;
  const mjModel* model_;
  StereoRendererOptions opt_;
  std::unique_ptr<GlContext> gl_;
  std::unique_ptr<Mj> mj_;
  int cam_[2] = {-1, -1};
  double near_m_ = 0.0, far_m_ = 0.0;
};

}  // namespace gvo::camera
