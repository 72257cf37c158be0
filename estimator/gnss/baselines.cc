#include "estimator/gnss/baselines.h"

#include <chrono>
#include <cmath>

#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "sensors/gnss/constants.h"

namespace gvo::est {

namespace {

// A vehicle pose from an antenna position in g and a heading (x forward along yaw).
Eigen::Matrix4d PoseFromAntenna(const Eigen::Vector3d& antenna_g, double yaw, const Eigen::Vector3d& r_rv_inv) {
  const Eigen::Matrix3d C_gv = So3Exp(Eigen::Vector3d(0, 0, yaw));
  return Se3Inverse(MakeTransform(C_gv, antenna_g - C_gv * r_rv_inv));
}

}  // namespace

Trajectory RunSppTrajectory(const std::vector<EpochMeasurements>& epochs, const gnss::NavData& nav,
                            const Eigen::Vector3d& r_rv_inv, const SppOptions& opt) {
  Trajectory traj;
  traj.method = "spp";
  traj.r_rv_inv = r_rv_inv;
  Eigen::Vector3d guess;
  bool have = false;
  double yaw = 0.0;
  for (const auto& m : epochs) {
    const auto t0 = std::chrono::steady_clock::now();
    SppSolution s = SolveSpp(m, nav, opt, have ? &guess : nullptr);
    if (!s.valid) continue;
    SolveVelocity(m, opt, &s);
    if (!have) traj.frame = gnss::LocalFrame(gnss::EcefToGeodetic(s.r_ecef_m));
    guess = s.r_ecef_m;
    have = true;
    const Eigen::Vector3d v = traj.frame.C_ge() * s.v_ecef_mps;
    if (s.valid_velocity && v.head<2>().norm() > 0.3) yaw = std::atan2(v.y(), v.x());
    EstimatedEpoch e;
    e.t = s.ReceptionTime();
    e.r_antenna_ecef = s.r_ecef_m;
    e.T_vg = PoseFromAntenna(traj.frame.EnuFromEcef(s.r_ecef_m), yaw, r_rv_inv);
    e.satellites = s.used;
    e.update_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    traj.epochs.push_back(e);
  }
  if (!have) throw InputError("spp: no epoch has a valid single-point solution; expected at least 4 satellites");
  return traj;
}

Trajectory RunDopplerTrajectory(const std::vector<EpochMeasurements>& epochs, const gnss::NavData& nav,
                                const Eigen::Vector3d& r_rv_inv, const SppOptions& opt) {
  Trajectory traj;
  traj.method = "doppler";
  traj.r_rv_inv = r_rv_inv;
  Eigen::Vector3d guess, pos_g = Eigen::Vector3d::Zero(), v_prev = Eigen::Vector3d::Zero();
  bool have = false, have_v = false;
  gnss::GpsTime t_prev;
  double yaw = 0.0;
  // the last fix's clock (reception time minus tag) and drift, to put epochs
  // without a fix on the same time scale as the others
  gnss::GpsTime tag_fix;
  double offset_fix_s = 0.0, drift_sps = 0.0;
  for (const auto& m : epochs) {
    const auto t0 = std::chrono::steady_clock::now();
    SppSolution s = SolveSpp(m, nav, opt, have ? &guess : nullptr);
    if (s.valid) {
      SolveVelocity(m, opt, &s);
      guess = s.r_ecef_m;
    } else if (have) {
      // no fix: the velocity from the integrated position
      SolveVelocityAt(m, nav, opt, traj.frame.EcefFromEnu(pos_g), &s);
    }
    if (!have) {
      if (!s.valid) continue;
      traj.frame = gnss::LocalFrame(gnss::EcefToGeodetic(s.r_ecef_m));
      pos_g = Eigen::Vector3d::Zero();
      have = true;
      t_prev = s.ReceptionTime();
    }
    if (s.valid) {
      tag_fix = m.t_rx;
      offset_fix_s = s.ReceptionTime() - m.t_rx;
      if (s.valid_velocity) drift_sps = s.clock_drift_mps / gnss::kSpeedOfLight_mps;
    }
    const gnss::GpsTime t = s.valid ? s.ReceptionTime() : m.t_rx + (offset_fix_s - drift_sps * (m.t_rx - tag_fix));
    Eigen::Vector3d v = v_prev;
    if (s.valid_velocity) v = traj.frame.C_ge() * s.v_ecef_mps;
    const double dt = t - t_prev;
    if (!traj.epochs.empty()) pos_g += 0.5 * (v_prev + v) * dt;  // trapezoidal rule
    if (s.valid_velocity) have_v = true;
    v_prev = v;
    t_prev = t;
    if (v.head<2>().norm() > 0.3) yaw = std::atan2(v.y(), v.x());
    EstimatedEpoch e;
    e.t = t;
    e.r_antenna_ecef = traj.frame.EcefFromEnu(pos_g);
    e.T_vg = PoseFromAntenna(pos_g, yaw, r_rv_inv);
    e.satellites = s.valid_velocity ? s.velocity_used : 0;
    e.update_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    traj.epochs.push_back(e);
  }
  if (!have) throw InputError("doppler: no epoch has a valid single-point solution to start from");
  if (!have_v) throw InputError("doppler: no epoch has a Doppler velocity; expected D1C observations");
  return traj;
}

}  // namespace gvo::est
