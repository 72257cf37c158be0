#include "tools/pipeline/estimate_vo.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "sensors/common/statistics.h"
#include "sensors/common/atomic_file.h"
#include "tools/dataset/dataset.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

VoRun RunVo(const StereoFolder& folder, const est::VoOptions& options, bool progress) {
  VoRun run;
  est::StereoVo vo(folder.rig, options);
  const bool tty = progress && isatty(STDERR_FILENO);
  const size_t n = folder.left.size();
  for (size_t i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat left = LoadStereoImage(folder, i, false), right = LoadStereoImage(folder, i, true);
    const auto t1 = std::chrono::steady_clock::now();
    vo.AddFrame(folder.t_s[i], left, right);
    const auto t2 = std::chrono::steady_clock::now();
    run.read_s += std::chrono::duration<double>(t1 - t0).count();
    run.estimate_s += std::chrono::duration<double>(t2 - t1).count();
    if (tty && (i % 10 == 0 || i + 1 == n))
      std::fprintf(stderr, "\rgvo estimate: vo: frame %zu/%zu", i + 1, n);
  }
  if (tty) std::fprintf(stderr, "\n");
  run.frames = vo.frames();
  return run;
}

void ReadVoOptions(StrictMap* s, est::VoOptions* o) {
  {
    StrictMap f = s->Map("frontend");
    est::FrontEndOptions& fo = o->frontend;
    f.Read("max_features", &fo.max_features);
    f.Read("gftt_quality", &fo.gftt_quality);
    f.Read("min_distance_px", &fo.min_distance_px);
    f.Read("klt_window_px", &fo.klt_window_px);
    f.Read("klt_levels", &fo.klt_levels);
    f.Read("fb_max_px", &fo.fb_max_px);
    f.Read("ncc_half_px", &fo.ncc_half_px);
    f.Read("ncc_min", &fo.ncc_min);
    f.Read("ncc_unique", &fo.ncc_unique);
    f.Read("min_depth_m", &fo.min_depth_m);
    f.Read("predicted_band_px", &fo.predicted_band_px);
    f.Read("border_px", &fo.border_px);
    f.Finish();
  }
  s->Read("sigma_px", &o->sigma_px);
  s->Read("dcs_k", &o->dcs_k);
  s->Read("outlier_sigma", &o->outlier_sigma);
  s->Read("ransac_iterations", &o->ransac_iterations);
  s->Read("ransac_threshold_px", &o->ransac_threshold_px);
  s->Read("min_inliers", &o->min_inliers);
  s->Read("min_features", &o->min_features);
  s->Read("min_disparity_px", &o->min_disparity_px);
  s->Read("max_depth_m", &o->max_depth_m);
  s->Read("pose_iterations", &o->pose_iterations);
  s->Read("window_keyframes", &o->window_keyframes);
  s->Read("ba_iterations", &o->ba_iterations);
  s->Read("keyframe_distance_m", &o->keyframe_distance_m);
  s->Read("keyframe_angle_deg", &o->keyframe_angle_deg);
  s->Read("keyframe_tracked_fraction", &o->keyframe_tracked_fraction);
  s->Read("keyframe_max_interval_s", &o->keyframe_max_interval_s);
  std::vector<double> qc;
  s->ReadVector("qc", &qc, 6);
  for (size_t i = 0; i < qc.size(); ++i) o->qc[static_cast<int>(i)] = qc[i];
  s->Read("max_speed_mps", &o->max_speed_mps);
  s->Read("max_rate_radps", &o->max_rate_radps);
  s->Finish();
}

double PerFrameUs(const VoRun& run, double p) {
  std::vector<double> us;
  for (const auto& f : run.frames) us.push_back(f.total_us);
  return us.empty() ? 0.0 : Quantile(us, p);
}

nlohmann::ordered_json VoParamsJson(const est::VoOptions& o) {
  const auto& fo = o.frontend;
  return {{"frontend",
           {{"max_features", fo.max_features}, {"gftt_quality", fo.gftt_quality},
            {"min_distance_px", fo.min_distance_px}, {"klt_window_px", fo.klt_window_px},
            {"klt_levels", fo.klt_levels}, {"fb_max_px", fo.fb_max_px}, {"ncc_half_px", fo.ncc_half_px},
            {"ncc_min", fo.ncc_min}, {"ncc_unique", fo.ncc_unique}, {"min_depth_m", fo.min_depth_m},
            {"predicted_band_px", fo.predicted_band_px}, {"border_px", fo.border_px}}},
          {"sigma_px", o.sigma_px}, {"dcs_k", o.dcs_k}, {"outlier_sigma", o.outlier_sigma},
          {"ransac_iterations", o.ransac_iterations}, {"ransac_threshold_px", o.ransac_threshold_px},
          {"min_inliers", o.min_inliers}, {"min_features", o.min_features}, {"min_disparity_px", o.min_disparity_px},
          {"max_depth_m", o.max_depth_m}, {"pose_iterations", o.pose_iterations},
          {"window_keyframes", o.window_keyframes}, {"ba_iterations", o.ba_iterations},
          {"keyframe_distance_m", o.keyframe_distance_m}, {"keyframe_angle_deg", o.keyframe_angle_deg},
          {"keyframe_tracked_fraction", o.keyframe_tracked_fraction},
          {"keyframe_max_interval_s", o.keyframe_max_interval_s},
          {"qc", {o.qc[0], o.qc[1], o.qc[2], o.qc[3], o.qc[4], o.qc[5]}}, {"max_speed_mps", o.max_speed_mps},
          {"max_rate_radps", o.max_rate_radps}};
}

void WriteVoEstimate(const std::string& dir, const StereoFolder& folder, const VoRun& run,
                     const est::VoOptions& o, const Eigen::Vector3d& r_rv_inv) {
  DatasetStaging stage(dir, {"solution.json"});
  std::string tum = "# gvo estimate: vo: vehicle frame v in g, the vehicle frame of the first image (not ENU)\n"
                    "# t tx ty tz qx qy qz qw\n";
  std::string csv =
      "t_s,status,keyframe,features,tracked,stereo,inliers,landmarks,sigma_translation_m,frontend_us,total_us\n";
  char buf[320];
  std::map<std::string, int> by_status;
  int keyframes = 0;
  for (const auto& f : run.frames) {
    const Eigen::Matrix4d T_gv = Se3Inverse(f.T_vg);
    Eigen::Quaterniond q(Eigen::Matrix3d(T_gv.topLeftCorner<3, 3>()));
    q.normalize();
    if (q.w() < 0) q.coeffs() *= -1.0;
    std::snprintf(buf, sizeof(buf), "%.6f %.5f %.5f %.5f %.9f %.9f %.9f %.9f\n", f.t_s, T_gv(0, 3), T_gv(1, 3),
                  T_gv(2, 3), q.x(), q.y(), q.z(), q.w());
    tum += buf;
    const double sigma_t = std::sqrt(std::max(0.0, f.covariance.topLeftCorner<3, 3>().trace()));
    std::snprintf(buf, sizeof(buf), "%.6f,%s,%d,%d,%d,%d,%d,%d,%.6f,%.0f,%.0f\n", f.t_s, est::VoStatusName(f.status),
                  f.keyframe ? 1 : 0, f.features, f.tracked, f.stereo, f.inliers, f.landmarks, sigma_t, f.frontend_us,
                  f.total_us);
    csv += buf;
    ++by_status[est::VoStatusName(f.status)];
    keyframes += f.keyframe ? 1 : 0;
  }
  WriteFileAtomically(stage.PathOf("trajectory.tum"), tum);
  WriteFileAtomically(stage.PathOf("vo_frames.csv"), csv);
  // the left camera in the first frame's camera frame, T_c0_ck (KITTI odometry poses), for
  // KITTI's tools and `gvo evaluate --truth KITTI_FOLDER`
  std::string kitti;
  if (!run.frames.empty()) {
    const Eigen::Matrix4d& T_cv = folder.rig.T_cv;
    const Eigen::Matrix4d T_c0_g = T_cv * run.frames.front().T_vg;
    for (const auto& f : run.frames) {
      const Eigen::Matrix4d T = T_c0_g * Se3Inverse(f.T_vg) * Se3Inverse(T_cv);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) {
          std::snprintf(buf, sizeof(buf), "%s%.9e", r + c == 0 ? "" : " ", T(r, c));
          kitti += buf;
        }
      kitti += "\n";
    }
  }
  WriteFileAtomically(stage.PathOf("poses_kitti.txt"), kitti);
  nlohmann::ordered_json j;
  j["method"] = "vo";
  j["inputs"] = {{"stereo", folder.dir}, {"layout", folder.layout}};
  j["frames"] = run.frames.size();
  j["keyframes"] = keyframes;
  j["frames_by_status"] = by_status;
  j["lever_arm_r_rv_inv_m"] = {r_rv_inv.x(), r_rv_inv.y(), r_rv_inv.z()};
  j["rig"] = {{"fx_px", folder.rig.fx}, {"fy_px", folder.rig.fy}, {"cx_px", folder.rig.cx}, {"cy_px", folder.rig.cy},
              {"baseline_m", folder.rig.baseline_m}, {"width_px", folder.rig.width_px},
              {"height_px", folder.rig.height_px}};
  j["parameters"] = {{"vo", VoParamsJson(o)}};
  j["timing"] = {{"read_s", run.read_s},
                 {"estimate_s", run.estimate_s},
                 {"per_frame_median_us", std::round(PerFrameUs(run, 0.5) * 1e3) / 1e3},  // to the ns
                 {"per_frame_p95_us", std::round(PerFrameUs(run, 0.95) * 1e3) / 1e3},
                 {"frames_per_s", run.estimate_s > 0 ? run.frames.size() / run.estimate_s : 0.0}};
  WriteFileAtomically(stage.PathOf("solution.json"), j.dump(2) + "\n");
  stage.Commit();
}

}  // namespace gvo::tools
