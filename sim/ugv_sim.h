// The skid-steer vehicle driven through the MuJoCo world, and what the GNSS
// emulator asks of it.
//
// SimulateUgv() steps MuJoCo (Euler integrator, physics_dt_s) with the
// path follower's wheel commands and records the vehicle pose at every step:
// that is the ground truth at the physics rate. It stops when the vehicle
// has arrived and stood for the path's end wait (or, for a static path, after
// its duration), and earlier with a warning when the vehicle tips over, is
// stuck, leaves the world or runs out of time. The warnings go to meta.yaml
// and the report; they are never silent.
//
// UgvRecording answers poses at any time by interpolating the recorded steps
// (linear in position, slerp in rotation). AntennaOnRecording is the antenna
// as the emulator sees it; its velocity (for Doppler) is the central
// difference of its positions over 20 ms. MujocoSkyOcclusion casts a ray (mj_ray) from the
// antenna towards each satellite through the scene posed at that time:
// buildings, terrain and the vehicle's own mast block the sky.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sensors/gnss/emulator/occlusion.h"
#include "sensors/gnss/wgs84.h"
#include "sim/mjcf_world.h"
#include "sim/path_follower.h"
#include "sim/path_trajectory.h"

struct mjData_;
typedef struct mjData_ mjData;

namespace gvo::sim {

struct UgvSimOptions {
  double physics_dt_s = 0.002;
  FollowerOptions follower;
  double tip_angle_deg = 45.0;    // a body tilted further than this has tipped over
  double stuck_after_s = 20.0;    // no progress for this long while driving: stuck
  double timeout_factor = 3.0;    // give up after factor x the planned duration + 60 s
  // The ranges, each key by its scenario name under vehicle: (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

struct UgvDiagnostics {
  double sim_time_s = 0.0;
  double wall_s = 0.0;
  double realtime_factor = 0.0;       // simulated seconds per wall second
  long steps = 0;
  double distance_m = 0.0;            // driven, from the truth
  double progress_m = 0.0, path_length_m = 0.0;
  double cross_track_rms_m = 0.0, cross_track_max_m = 0.0;  // while moving, after the first 2 m
  double lateral_rms_mps = 0.0, lateral_max_mps = 0.0;      // body-frame lateral speed while moving
  double forward_slip_rms = 0.0;      // 1 - forward speed / wheel speed, while moving
  double wheel_odometry_error_m = 0.0;      // wheel-odometry dead reckoning at the end vs truth
  double wheel_odometry_heading_deg = 0.0;  // its heading error at the end, not wrapped (whole turns count)
  std::vector<std::string> warnings;
};

struct UgvSample {
  Eigen::Vector3d r_vg_ing = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_gv = Eigen::Quaterniond::Identity();
};

class UgvRecording {
 public:
  UgvRecording() = default;
  UgvRecording(double dt_s, std::vector<UgvSample> samples) : dt_s_(dt_s), samples_(std::move(samples)) {}
  // t_s from the start of the run, clamped to the recording.
  UgvSample PoseAt(double t_s) const;
  Eigen::Vector3d PointIng(double t_s, const Eigen::Vector3d& r_inv) const;
  double duration_s() const { return samples_.empty() ? 0.0 : dt_s_ * (samples_.size() - 1); }
  double dt_s() const { return dt_s_; }
  const std::vector<UgvSample>& samples() const { return samples_; }

 private:
  double dt_s_ = 0.002;
  std::vector<UgvSample> samples_;
};

// Drives `path` (waypoints or static) in `model`. progress(fraction) is
// called about every 1 % of the planned duration.
UgvRecording SimulateUgv(const mjModel* model, const PathTrajectory& path, const PathOptions& path_opt,
                         const WorldOptions& world, const VehicleOptions& vehicle, const UgvSimOptions& opt,
                         const std::function<void(double)>& progress, UgvDiagnostics* diag);

class AntennaOnRecording : public gnss::AntennaTrajectory {
 public:
  AntennaOnRecording(const UgvRecording* rec, const gnss::LocalFrame& frame, const gnss::GpsTime& t0,
                     const Eigen::Vector3d& r_rv_inv)
      : rec_(rec), frame_(frame), t0_(t0), r_rv_inv_(r_rv_inv) {}
  Eigen::Vector3d PositionEcef(const gnss::GpsTime& t) const override;
  Eigen::Vector3d VelocityEcef(const gnss::GpsTime& t) const override;
  // the vehicle body frame (x forward, y left, z up) as the antenna frame
  bool AttitudeEcef(const gnss::GpsTime& t, Eigen::Matrix3d* C_ea) const override;

 private:
  const UgvRecording* rec_;
  gnss::LocalFrame frame_;
  gnss::GpsTime t0_;
  Eigen::Vector3d r_rv_inv_;
};

class MujocoSkyOcclusion : public gnss::SkyOcclusion {
 public:
  MujocoSkyOcclusion(const mjModel* model, const UgvRecording* rec, const gnss::LocalFrame& frame,
                     const gnss::GpsTime& t0);
  ~MujocoSkyOcclusion() override;
  MujocoSkyOcclusion(const MujocoSkyOcclusion&) = delete;
  MujocoSkyOcclusion& operator=(const MujocoSkyOcclusion&) = delete;
  bool IsBlocked(const gnss::GpsTime& t, const Eigen::Vector3d& r_antenna_ecef,
                 const Eigen::Vector3d& u_los_ecef) const override;
  // The nearest building wall that reflects the satellite's signal into the
  // antenna: a vertical box face within 60 m that the antenna faces, on the
  // satellite's side, whose mirrored ray from the antenna hits that face
  // unobstructed. Excess path 2 d (u . n) for a face at distance d with
  // normal n.
  bool Reflection(const gnss::GpsTime& t, const Eigen::Vector3d& r_antenna_ecef, const Eigen::Vector3d& u_los_ecef,
                  double* excess_path_m) const override;
  // Non-line-of-sight reception of a blocked line of sight: the same wall
  // search, and the leg from the wall's specular point towards the
  // satellite must be clear too.
  bool NlosReflection(const gnss::GpsTime& t, const Eigen::Vector3d& r_antenna_ecef, const Eigen::Vector3d& u_los_ecef,
                      double* excess_path_m) const override;
  long reflections() const { return reflections_; }
  long nlos_reflections() const { return nlos_reflections_; }
  // Rays cast and blocked, and by what ("building", "mast", "vehicle", "terrain", "other").
  long rays() const { return rays_; }
  const std::map<std::string, long>& blocked_by() const { return blocked_by_; }

 private:
  void PoseScene(double t_s) const;
  bool FindReflection(const gnss::GpsTime& t, const Eigen::Vector3d& r_antenna_ecef, const Eigen::Vector3d& u_los_ecef,
                      bool nlos, double* excess_path_m) const;
  const mjModel* model_;
  const UgvRecording* rec_;
  gnss::LocalFrame frame_;
  gnss::GpsTime t0_;
  mjData* data_;
  int qpos_adr_ = 0;
  mutable double posed_t_ = -1e300;
  mutable long rays_ = 0, reflections_ = 0, nlos_reflections_ = 0;
  std::vector<int> building_geoms_;
  unsigned char groups_[6] = {};  // mj_ray's geom groups (mjNGROUP): all but kVisualOnlyGroup
  mutable std::map<std::string, long> blocked_by_;
};

}  // namespace gvo::sim
