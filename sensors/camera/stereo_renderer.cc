#include "sensors/camera/stereo_renderer.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <mujoco/mujoco.h>
#include <opencv2/imgproc.hpp>

namespace gvo::camera {

namespace {
void ThrowGlError(const char* msg) { throw GlUnavailableError(std::string("MuJoCo could not make its render context: ") + msg); }
}  // namespace

Eigen::Matrix3d C_mc() { return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal(); }

int CameraId(const mjModel* m, const std::string& name) {
  const int id = mj_name2id(m, mjOBJ_CAMERA, name.c_str());
  if (id < 0) throw std::invalid_argument("the model has no camera named '" + name + "'");
  return id;
}

Eigen::Isometry3d CameraPoseInWorld(const mjData* d, int id) {
  // cam_xmat is row-major; its columns are the MuJoCo camera's axes in the world
  Eigen::Matrix3d C_wm;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C_wm(r, c) = d->cam_xmat[9 * id + 3 * r + c];
  Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();
  T_wc.linear() = C_wm * C_mc();
  T_wc.translation() = Eigen::Vector3d(d->cam_xpos[3 * id], d->cam_xpos[3 * id + 1], d->cam_xpos[3 * id + 2]);
  return T_wc;
}

Eigen::Isometry3d CameraPoseInBody(const mjModel* m, int id) {
  const mjtNum* q = m->cam_quat + 4 * id;  // w, x, y, z
  Eigen::Isometry3d T_bc = Eigen::Isometry3d::Identity();
  T_bc.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix() * C_mc();
  T_bc.translation() = Eigen::Vector3d(m->cam_pos[3 * id], m->cam_pos[3 * id + 1], m->cam_pos[3 * id + 2]);
  return T_bc;
}

double DepthFromBuffer(double d, double near_m, double far_m) {
  if (!(d < 1.0)) return 0.0;
  return near_m * far_m / (far_m - d * (far_m - near_m));
}

bool StereoRendererOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (left_camera.empty() || right_camera.empty() || left_camera == right_camera)
    return fail("the left and right camera names must be given and differ");
  if (!(width_px >= 16 && width_px <= 4096 && height_px >= 16 && height_px <= 4096))
    return fail("camera width and height must be in [16, 4096] px");
  return gl.IsValid(why);
}

void StereoCameraOptions::Check(Checker c) const {
  c.Range("rate_hz", rate_hz, "[0.1, 100]");
  c.Range("width_px", width_px, "[16, 4096]");
  c.Range("height_px", height_px, "[16, 4096]");
  c.Range("hfov_deg", hfov_deg, "[10, 150]");
  c.Range("sun_azimuth_deg", sun_azimuth_deg, "[-360, 360]");
  c.Range("sun_elevation_deg", sun_elevation_deg, "[1, 90]");
  effects.Check(c.Scope("effects"));
}

bool StereoCameraOptions::IsValid(std::string* why) const { return IsValidBy(*this, "camera", why); }

double StereoCameraOptions::FovyDeg() const {
  constexpr double kPi = 3.14159265358979323846;
  return 2.0 * std::atan(std::tan(0.5 * hfov_deg * kPi / 180.0) * height_px / width_px) * 180.0 / kPi;
}

struct StereoRenderer::Mj {
  mjvScene scene;
  mjvOption option;
  mjrContext context;
  mjvCamera camera[2];
  std::vector<unsigned char> rgb;
  std::vector<float> depth;
};

StereoRenderer::StereoRenderer(const mjModel* model, const StereoRendererOptions& options)
    : model_(model), opt_(options) {
  std::string why;
  if (!opt_.IsValid(&why)) throw std::invalid_argument("stereo renderer: " + why);
  cam_[0] = CameraId(model_, opt_.left_camera);
  cam_[1] = CameraId(model_, opt_.right_camera);
  if (model_->vis.global.offwidth < opt_.width_px || model_->vis.global.offheight < opt_.height_px)
    throw std::invalid_argument("stereo renderer: the model's offscreen buffer (<visual><global offwidth=" +
                                std::to_string(model_->vis.global.offwidth) + " offheight=" +
                                std::to_string(model_->vis.global.offheight) + ">) is smaller than the image " +
                                std::to_string(opt_.width_px) + "x" + std::to_string(opt_.height_px));
  near_m_ = model_->vis.map.znear * model_->stat.extent;
  far_m_ = model_->vis.map.zfar * model_->stat.extent;
  GlContextOptions gl = opt_.gl;
  gl.width_px = opt_.width_px;
  gl.height_px = opt_.height_px;
  gl_ = CreateGlContext(gl);
  mj_ = std::make_unique<Mj>();
  mjv_defaultScene(&mj_->scene);
  mjv_defaultOption(&mj_->option);
  for (int g = 0; g < 6 && g < mjNGROUP; ++g) mj_->option.geomgroup[g] = opt_.geom_groups[g];
  mjr_defaultContext(&mj_->context);
  mjv_makeScene(model_, &mj_->scene, 10000);
  // MuJoCo's errors here (no GL functions, no framebuffer objects) would exit
  // the process: turn them into an exception for this call
  void (*saved)(const char*) = mju_user_error;
  mju_user_error = ThrowGlError;
  try {
    mjr_makeContext(model_, &mj_->context, mjFONTSCALE_50);
  } catch (...) {
    mju_user_error = saved;
    mjv_freeScene(&mj_->scene);
    throw;
  }
  mju_user_error = saved;
  mjr_setBuffer(mjFB_OFFSCREEN, &mj_->context);
  if (mj_->context.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&mj_->context);
    mjv_freeScene(&mj_->scene);
    throw GlUnavailableError("stereo renderer: MuJoCo could not set up its offscreen framebuffer on " +
                             gl_->description());
  }
  for (int i = 0; i < 2; ++i) {
    mjv_defaultCamera(&mj_->camera[i]);
    mj_->camera[i].type = mjCAMERA_FIXED;
    mj_->camera[i].fixedcamid = cam_[i];
  }
  mj_->rgb.resize(static_cast<size_t>(opt_.width_px) * opt_.height_px * 3);
  mj_->depth.resize(static_cast<size_t>(opt_.width_px) * opt_.height_px);
}

StereoRenderer::~StereoRenderer() {
  if (mj_) {
    gl_->MakeCurrent();
    mjr_freeContext(&mj_->context);
    mjv_freeScene(&mj_->scene);
  }
}

void StereoRenderer::Render(const mjData* data, bool depth, StereoImages* out) {
  gl_->MakeCurrent();
  const int w = opt_.width_px, h = opt_.height_px;
  const mjrRect viewport = {0, 0, w, h};
  // mjv_updateScene only reads the state; its 2.2.2 signature is not const
  mjData* d = const_cast<mjData*>(data);
  // one scene (geoms and lights) for both cameras: the same instant
  mjv_updateScene(model_, d, &mj_->option, nullptr, &mj_->camera[0], mjCAT_ALL, &mj_->scene);
  for (int i = 0; i < 2; ++i) {
    if (i == 1) mjv_updateCamera(model_, d, &mj_->camera[1], &mj_->scene);
    mjr_render(viewport, &mj_->scene, &mj_->context);
    mjr_readPixels(mj_->rgb.data(), depth ? mj_->depth.data() : nullptr, viewport, &mj_->context);
    // the rows come bottom-up
    const cv::Mat rgb(h, w, CV_8UC3, mj_->rgb.data());
    cv::Mat gray, flipped;
    cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
    cv::flip(gray, flipped, 0);
    (i == 0 ? out->left : out->right) = flipped;
    cv::Mat& dm = i == 0 ? out->depth_left_m : out->depth_right_m;
    if (!depth) {
      dm.release();
      continue;
    }
    dm.create(h, w, CV_32FC1);
    for (int r = 0; r < h; ++r) {
      const float* src = mj_->depth.data() + static_cast<size_t>(h - 1 - r) * w;
      float* dst = dm.ptr<float>(r);
      for (int c = 0; c < w; ++c) dst[c] = static_cast<float>(DepthFromBuffer(src[c], near_m_, far_m_));
    }
  }
}

}  // namespace gvo::camera
