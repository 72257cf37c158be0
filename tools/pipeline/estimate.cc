#include "tools/pipeline/estimate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "estimator/gnss/baselines.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/statistics.h"
#include "sensors/gnss/rinex/rinex.h"
#include "tools/config/method.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/truth.h"
#include "tools/io/csv.h"
#include "tools/io/yaml_util.h"
#include "tools/pipeline/estimate_vo.h"

namespace gvo::tools {

namespace fs = std::filesystem;

EstimatorParams ParseEstimatorParams(const std::string& text, const std::string& file) {
  EstimatorParams p;
  StrictMap root(ParseYaml(text, file), file, "");
  if (root.Has("lever_arm_m")) {
    std::vector<double> arm;
    root.ReadVector("lever_arm_m", &arm, 3, -10.0, 10.0);
    p.lever_arm_m = Eigen::Vector3d(arm[0], arm[1], arm[2]);
  }
  {
    StrictMap s = root.Map("systems");
    s.Read("gps", &p.systems.gps);
    s.Read("galileo", &p.systems.galileo);
    s.Read("beidou", &p.systems.beidou);
    s.Finish();
  }
  {
    StrictMap s = root.Map("spp");
    est::SppOptions& o = p.tdcp.spp;
    s.Read("elevation_mask_deg", &o.elevation_mask_deg);
    s.Read("ionosphere", &o.ionosphere);
    s.Read("troposphere", &o.troposphere);
    s.Read("sigma_a_m", &o.sigma_a_m);
    s.Read("sigma_b_m", &o.sigma_b_m);
    s.Read("doppler_sigma_mps", &o.doppler_sigma_mps);
    s.Read("outlier_probability", &o.outlier_probability);
    s.Read("max_iterations", &o.max_iterations);
    s.Read("max_pdop", &o.max_pdop);
    s.Read("cn0_ref_dbhz", &o.cn0_ref_dbhz, 0, 60);
    s.Finish();
  }
  {
    StrictMap s = root.Map("tdcp");
    est::TdcpOptions& o = p.tdcp;
    s.Read("window_s", &o.window_s);
    s.Read("tdcp_sigma_m", &o.tdcp_sigma_m);
    s.ReadEnum("robust", &o.robust, est::RobustLossNames());
    s.Read("robust_k", &o.robust_k);
    s.Read("elevation_mask_deg", &o.elevation_mask_deg);
    s.Read("slip_threshold_cyc", &o.slip_threshold_cyc);
    s.Read("troposphere", &o.troposphere);
    s.Read("ionosphere", &o.ionosphere);
    s.Read("satellite_clock_drift", &o.satellite_clock_drift);
    s.Read("light_time", &o.light_time);
    s.Read("nhc_sigma_y_mps", &o.nhc_sigma_y_mps);
    s.Read("nhc_sigma_z_mps", &o.nhc_sigma_z_mps);
    s.Read("nhc_sigma_roll_radps", &o.nhc_sigma_roll_radps);
    s.Read("nhc_sigma_pitch_radps", &o.nhc_sigma_pitch_radps);
    s.Read("level_sigma_rad", &o.level_sigma_rad);
    s.Read("level_deadband", &o.level_deadband);
    std::vector<double> qc;
    s.ReadVector("qc", &qc, 6);
    for (size_t i = 0; i < qc.size(); ++i) o.qc[static_cast<int>(i)] = qc[i];
    s.Read("max_iterations", &o.max_iterations);
    s.ReadEnum("solver", &o.solver, est::WindowSolverNames());
    s.Read("function_tolerance", &o.function_tolerance);
    s.ReadEnum("linear_solver", &o.linear_solver, est::LinearSolverNames());
    s.Read("start_speed_mps", &o.start_speed_mps);
    s.Read("zupt_speed_mps", &o.zupt_speed_mps);
    s.Read("zupt_phase_m", &o.zupt_phase_m);
    s.Read("doppler_sigma_mps", &o.doppler_sigma_mps);
    s.Read("doppler_geometry", &o.doppler_geometry);
    s.Read("zupt_sigma_mps", &o.zupt_sigma_mps);
    s.Read("zupt_sigma_radps", &o.zupt_sigma_radps);
    s.Read("batch_iterations", &o.batch_iterations);
    s.Read("reject_sigma", &o.reject_sigma);
    s.ReadEnum("dd_covariance", &o.dd_covariance, est::DdCovarianceNames());
    s.Read("anchor_time_constant_s", &o.anchor_time_constant_s);
    s.Read("cn0_ref_dbhz", &o.cn0_ref_dbhz, 0, 60);
    s.Read("elevation_weighting", &o.elevation_weighting);
    s.Read("prescreen_sigma", &o.prescreen_sigma);
    s.Read("prescreen_along_m", &o.prescreen_along_m);
    s.Read("prescreen_cross_m", &o.prescreen_cross_m);
    s.Read("gnc_steps", &o.gnc_steps);
    s.Read("reverse_reinit_s", &o.reverse_reinit_s);
    s.Read("reinit_sigma_pos_m", &o.reinit_sigma_pos_m);
    s.Read("vo_sigma_frac", &o.vo_sigma_frac);
    s.Read("vo_sigma_min_m", &o.vo_sigma_min_m);
    s.Read("vo_sigma_rad", &o.vo_sigma_rad);
    s.Read("vo_pixel_sigma", &o.vo_pixel_sigma);
    s.Read("vo_max_landmarks", &o.vo_max_landmarks);
    s.Finish();
  }
  {
    StrictMap s = root.Map("vo");
    ReadVoOptions(&s, &p.vo);
  }
  if (YAML::Node x = root.Node("external")) {
    // the params of the scenario's own estimators, by label (tools/pipeline/external.h): theirs
    // to read, not ours
    bool ok = x.IsMap();
    for (auto it = x.begin(); ok && it != x.end(); ++it) ok = it->second.IsMap() || it->second.IsNull();
    if (!ok)
      throw InputError(root.ErrorAt(x, "external", "expected a mapping from an own estimator's label to its params"));
  }
  root.Finish();
  // the ranges: the options' own (one statement each), reported at the key's line
  Checker check;
  p.systems.Check(check.Scope("systems"));
  p.tdcp.spp.Check(check.Scope("spp"));
  p.tdcp.Check(check.Scope("tdcp"));
  p.vo.Check(check.Scope("vo"));
  if (!check.ok()) root.Throw(check.first());
  return p;
}

EstimatorParams LoadEstimatorParams(const std::string& path) {
  return ParseEstimatorParams(ReadFileOrThrow(path), path);
}

est::Trajectory Estimate(Method method, const std::string& obs_path, const std::string& nav_path,
                         const Eigen::Vector3d& r_rv_inv, const EstimatorParams& params, EstimateTiming* timing,
                         est::TdcpStats* stats, const est::VoFusion* vo) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Vector3d arm = LeverArmOf(params, r_rv_inv);
  const gnss::ObsData obs = gnss::ReadRinexObs(obs_path);
  // several navigation files (one per constellation, as stations publish them) are
  // given as a comma-separated list and merged
  const gnss::NavData nav = gnss::ReadRinexNavFiles(SplitComma(nav_path));
  const auto epochs = est::SelectL1(obs, params.systems);
  // the inputs must be able to serve the method
  size_t with_code = 0, with_phase = 0, with_eph = 0;
  for (const auto& e : epochs)
    for (const auto& s : e.sats) {
      ++with_code;
      if (std::isfinite(s.phase_cyc)) ++with_phase;
      if (nav.Find(s.sat, e.t_rx)) ++with_eph;
    }
  if (with_code == 0)
    throw InputError(obs_path + ": no GPS L1, Galileo E1 or BeiDou B1I pseudoranges; expected C1C (Galileo also "
                     "C1X/C1B, BeiDou C2I) observations");
  if (with_eph == 0)
    throw InputError(nav_path + ": no ephemeris matches the observations of " + obs_path +
                     "; expected GPS or Galileo broadcast ephemerides covering " + epochs.front().t_rx.ToString());
  const bool fused = method == Method::kTdcpVo || method == Method::kTdcpVoTight;
  if ((method == Method::kTdcp || method == Method::kTdcpBatch || fused) && with_phase == 0)
    throw InputError(obs_path + ": no L1 carrier phase; method " + MethodName(method) + " expects L1C observations");
  const auto t1 = std::chrono::steady_clock::now();
  est::Trajectory traj;
  if (method == Method::kSpp) {
    traj = est::RunSppTrajectory(epochs, nav, arm, params.tdcp.spp);
  } else if (method == Method::kDoppler) {
    traj = est::RunDopplerTrajectory(epochs, nav, arm, params.tdcp.spp);
  } else if (method == Method::kTdcp || method == Method::kTdcpBatch) {
    est::TdcpOptions o = params.tdcp;
    o.batch = method == Method::kTdcpBatch;
    traj = est::RunTdcpOdometry(epochs, nav, arm, o, stats);
  } else if (fused) {
    if (!vo || !vo->frames)
      throw InputError("--method " + MethodName(method) + ": expected stereo images (a DATASET with stereo/)");
    est::VoFusion f = *vo;
    f.tight = method == Method::kTdcpVoTight;
    traj = est::RunTdcpOdometry(epochs, nav, arm, params.tdcp, stats, &f);
  } else {
    throw std::logic_error("Estimate: method " + MethodName(method) + " is not a GNSS estimator");
  }
  const auto t2 = std::chrono::steady_clock::now();
  if (timing) {
    timing->read_s = std::chrono::duration<double>(t1 - t0).count();
    timing->estimate_s = std::chrono::duration<double>(t2 - t1).count();
    timing->total_s = std::chrono::duration<double>(t2 - t0).count();
    std::vector<double> us;
    for (const auto& e : traj.epochs) us.push_back(e.update_us);
    std::sort(us.begin(), us.end());
    if (!us.empty()) {
      timing->median_update_us = QuantileSorted(us, 0.5);
      timing->p95_update_us = QuantileSorted(us, 0.95);
    }
  }
  return traj;
}

nlohmann::ordered_json ParamsJson(const EstimatorParams& params) {
  const auto& t = params.tdcp;
  nlohmann::ordered_json j = {
      {"systems", {{"gps", params.systems.gps}, {"galileo", params.systems.galileo}, {"beidou", params.systems.beidou}}},
      {"spp",
       {{"elevation_mask_deg", t.spp.elevation_mask_deg}, {"ionosphere", t.spp.ionosphere},
        {"troposphere", t.spp.troposphere}, {"sigma_a_m", t.spp.sigma_a_m}, {"sigma_b_m", t.spp.sigma_b_m},
        {"doppler_sigma_mps", t.spp.doppler_sigma_mps}, {"outlier_probability", t.spp.outlier_probability},
        {"max_iterations", t.spp.max_iterations}, {"max_pdop", t.spp.max_pdop},
        {"cn0_ref_dbhz", t.spp.cn0_ref_dbhz}}},
      {"tdcp",
       {{"window_s", t.window_s}, {"tdcp_sigma_m", t.tdcp_sigma_m}, {"robust", EnumName(t.robust, est::RobustLossNames())}, {"robust_k", t.robust_k},
        {"elevation_mask_deg", t.elevation_mask_deg}, {"slip_threshold_cyc", t.slip_threshold_cyc},
        {"troposphere", t.troposphere}, {"ionosphere", t.ionosphere},
        {"satellite_clock_drift", t.satellite_clock_drift}, {"light_time", t.light_time}, {"nhc_sigma_y_mps", t.nhc_sigma_y_mps},
        {"nhc_sigma_z_mps", t.nhc_sigma_z_mps}, {"nhc_sigma_roll_radps", t.nhc_sigma_roll_radps},
        {"nhc_sigma_pitch_radps", t.nhc_sigma_pitch_radps}, {"level_sigma_rad", t.level_sigma_rad},
        {"level_deadband", t.level_deadband},
        {"qc", {t.qc[0], t.qc[1], t.qc[2], t.qc[3], t.qc[4], t.qc[5]}}, {"max_iterations", t.max_iterations},
        {"solver", EnumName(t.solver, est::WindowSolverNames())}, {"function_tolerance", t.function_tolerance}, {"linear_solver", EnumName(t.linear_solver, est::LinearSolverNames())}, {"start_speed_mps", t.start_speed_mps},
        {"zupt_speed_mps", t.zupt_speed_mps}, {"zupt_phase_m", t.zupt_phase_m}, {"doppler_sigma_mps", t.doppler_sigma_mps},
        {"doppler_geometry", t.doppler_geometry}, {"zupt_sigma_mps", t.zupt_sigma_mps},
        {"zupt_sigma_radps", t.zupt_sigma_radps}, {"reject_sigma", t.reject_sigma}, {"dd_covariance", EnumName(t.dd_covariance, est::DdCovarianceNames())},
        {"anchor_time_constant_s", t.anchor_time_constant_s}, {"cn0_ref_dbhz", t.cn0_ref_dbhz},
        {"elevation_weighting", t.elevation_weighting}, {"prescreen_sigma", t.prescreen_sigma}, {"prescreen_along_m", t.prescreen_along_m},
        {"prescreen_cross_m", t.prescreen_cross_m}, {"gnc_steps", t.gnc_steps},
        {"reverse_reinit_s", t.reverse_reinit_s}, {"reinit_sigma_pos_m", t.reinit_sigma_pos_m},
        {"vo_sigma_frac", t.vo_sigma_frac}, {"vo_sigma_min_m", t.vo_sigma_min_m}, {"vo_sigma_rad", t.vo_sigma_rad},
        {"vo_pixel_sigma", t.vo_pixel_sigma}, {"vo_max_landmarks", t.vo_max_landmarks},
        {"batch_iterations", t.batch_iterations}}}};
  if (params.lever_arm_m) j["lever_arm_m"] = {params.lever_arm_m->x(), params.lever_arm_m->y(), params.lever_arm_m->z()};
  return j;
}

void WriteEstimate(const std::string& dir, const est::Trajectory& traj, const EstimatorParams& params,
                   const EstimateTiming& timing, const est::TdcpStats& stats, const std::string& obs_path,
                   const std::string& nav_path) {
  DatasetStaging stage(dir, {"solution.json"});
  std::string tum = "# gvo estimate: " + traj.method + ": vehicle frame v in the local ENU frame g\n";
  char buf[256];
  std::snprintf(buf, sizeof(buf), "# g origin: lat_deg %.9f lon_deg %.9f h_m %.4f\n# t tx ty tz qx qy qz qw\n",
                gnss::RadToDeg(traj.frame.origin().lat_rad), gnss::RadToDeg(traj.frame.origin().lon_rad),
                traj.frame.origin().h_m);
  tum += buf;
  std::string ant = "gps_week,tow_s,x_m,y_m,z_m\n";
  std::string sats = "gps_week,tow_s,satellites\n";
  std::string states = "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z\n";
  for (const auto& e : traj.epochs) {
    const Eigen::Matrix4d T_gv = Se3Inverse(e.T_vg);
    Eigen::Quaterniond q(Eigen::Matrix3d(T_gv.topLeftCorner<3, 3>()));
    q.normalize();
    if (q.w() < 0) q.coeffs() *= -1.0;
    std::snprintf(buf, sizeof(buf), "%.6f %.5f %.5f %.5f %.9f %.9f %.9f %.9f\n", e.t.SecondsSinceEpoch(), T_gv(0, 3),
                  T_gv(1, 3), T_gv(2, 3), q.x(), q.y(), q.z(), q.w());
    tum += buf;
    std::snprintf(buf, sizeof(buf), "%d,%.6f,%.5f,%.5f,%.5f\n", e.t.week(), e.t.tow_s(), e.r_antenna_ecef.x(),
                  e.r_antenna_ecef.y(), e.r_antenna_ecef.z());
    ant += buf;
    std::snprintf(buf, sizeof(buf), "%d,%.6f,%d\n", e.t.week(), e.t.tow_s(), e.satellites);
    sats += buf;
    const auto& w = e.velocity;
    std::snprintf(buf, sizeof(buf), "%d,%.6f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f\n", e.t.week(), e.t.tow_s(), w[0], w[1],
                  w[2], w[3], w[4], w[5]);
    states += buf;
  }
  WriteFileAtomically(stage.PathOf("trajectory.tum"), tum);
  WriteFileAtomically(stage.PathOf("antenna_ecef.csv"), ant);
  WriteFileAtomically(stage.PathOf("satellites.csv"), sats);
  if (traj.has_velocity) WriteFileAtomically(stage.PathOf("states.csv"), states);
  nlohmann::ordered_json j;
  j["method"] = traj.method;
  j["inputs"] = {{"obs", obs_path}, {"nav", nav_path}};
  j["epochs"] = traj.epochs.size();
  j["enu_origin"] = {{"lat_deg", gnss::RadToDeg(traj.frame.origin().lat_rad)},
                     {"lon_deg", gnss::RadToDeg(traj.frame.origin().lon_rad)},
                     {"h_m", traj.frame.origin().h_m}};
  j["lever_arm_r_rv_inv_m"] = {traj.r_rv_inv.x(), traj.r_rv_inv.y(), traj.r_rv_inv.z()};
  j["parameters"] = ParamsJson(params);
  j["timing"] = {{"total_s", timing.total_s},
                 {"read_s", timing.read_s},
                 {"estimate_s", timing.estimate_s},
                 {"per_epoch_median_us", std::round(timing.median_update_us * 1e3) / 1e3},  // to the ns
                 {"per_epoch_p95_us", std::round(timing.p95_update_us * 1e3) / 1e3}};
  if (traj.method.rfind("tdcp", 0) == 0)
    j["tdcp_stats"] = {{"tdcp_factors", stats.tdcp_factors},
                       {"slips_flagged_lli", stats.slips_flagged},
                       {"slips_detected_doppler", stats.slips_detected},
                       {"rejected_by_residual", stats.rejected},
                       {"rejected_by_prescreen", stats.prescreen_rejected},
                       {"half_cycle_skipped", stats.half_cycle_skipped},
                       {"heading_reinit", stats.heading_reinit},
                       {"window_solves", stats.window_solves},
                       {"solver_iterations", stats.solver_iterations},
                       {"zupt_epochs", stats.zupt_epochs},
                       {"vo_factors", stats.vo_factors},
                       {"vo_landmark_factors", stats.vo_landmark_factors},
                       {"vo_gaps", stats.vo_gaps}};
  WriteFileAtomically(stage.PathOf("solution.json"), j.dump(2) + "\n");
  stage.Commit();
}

}  // namespace gvo::tools
