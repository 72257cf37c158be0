// `gvo estimate`: runs one estimator on observation and navigation RINEX (a
// DATASET or field files) and writes the output contract of DESIGN.md:
//   trajectory.tum     vehicle frame v in g, "t tx ty tz qx qy qz qw", t in GPS seconds
//   antenna_ecef.csv   gps_week,tow_s,x_m,y_m,z_m
//   satellites.csv     gps_week,tow_s,satellites (satellites used per epoch)
//   states.csv         gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z: the body
//                      velocity of each epoch in v (m/s, rad/s), one row per trajectory.tum
//                      pose; only for estimators with a continuous-time trajectory
//                      (Trajectory::has_velocity: tdcp, tdcp_batch), which `gvo evaluate`
//                      then interpolates with (wnoa_interpolation.h)
//   solution.json      method, every parameter, epoch count, timing, ENU origin
// The parameters file (--params) is YAML with the sections systems, spp,
// tdcp and vo; a file states only what differs from the in-code defaults.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimator/gnss/observables.h"
#include "estimator/gnss/spp.h"
#include "estimator/tdcp/tdcp_odometry.h"
#include "estimator/trajectory.h"
#include "estimator/vo/stereo_vo.h"
#include "tools/config/method.h"

namespace gvo::tools {

struct EstimatorParams {
  est::SystemsOptions systems;
  // `lever_arm_m: [x, y, z]`: the antenna in the vehicle frame (m) that the estimators assume,
  // in place of the DATASET's meta.yaml or --lever-arm (so that a parameter set can state it,
  // or get it wrong on purpose for the regression gate)
  std::optional<Eigen::Vector3d> lever_arm_m;
  est::TdcpOptions tdcp;  // tdcp.spp holds the SPP options of every method
  est::VoOptions vo;      // stereo visual odometry (vo, tdcp+vo)
};

// The lever arm the estimators use: the parameters' lever_arm_m when given, else the dataset's.
inline Eigen::Vector3d LeverArmOf(const EstimatorParams& p, const Eigen::Vector3d& dataset_r_rv_inv) {
  return p.lever_arm_m ? *p.lever_arm_m : dataset_r_rv_inv;
}

// Reads a parameters file over the defaults. Throws InputError. A top-level `external:` mapping
// (own estimator label -> its params) is for the scenario's own estimators (a job lays it over
// theirs, tools/batch/jobs.h); ours only check its shape.
EstimatorParams LoadEstimatorParams(const std::string& path);
EstimatorParams ParseEstimatorParams(const std::string& text, const std::string& file);

struct EstimateTiming {
  double total_s = 0.0, read_s = 0.0, estimate_s = 0.0;
  double median_update_us = 0.0, p95_update_us = 0.0;
};

// Runs `method` (spp, doppler, tdcp, tdcp_batch; tdcp+vo and tdcp+vo_tight with `vo`).
est::Trajectory Estimate(Method method, const std::string& obs_path, const std::string& nav_path,
                         const Eigen::Vector3d& r_rv_inv, const EstimatorParams& params, EstimateTiming* timing,
                         est::TdcpStats* stats, const est::VoFusion* vo = nullptr);

// The systems, spp and tdcp parameters as solution.json lists them (the keys of the params file).
nlohmann::ordered_json ParamsJson(const EstimatorParams& params);

// Writes the output folder (staged, renamed into place).
void WriteEstimate(const std::string& dir, const est::Trajectory& traj, const EstimatorParams& params,
                   const EstimateTiming& timing, const est::TdcpStats& stats, const std::string& obs_path,
                   const std::string& nav_path);

}  // namespace gvo::tools
