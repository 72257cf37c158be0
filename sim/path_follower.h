// A path follower for a skid-steer vehicle: curvature feed-forward with
// cross-track and heading feedback (a linearised pure pursuit).
//
// It drives the waypoint path of a PathTrajectory (its horizontal geometry:
// legs and corner fillets) at the path's speed profile: a standstill, a
// ramp up at accel_mps2 to speed_mps, a ramp down to rest at the end of the
// path, a final standstill. Speeds are scheduled by the distance along the
// path, not by time, so a vehicle that slips simply arrives later.
//
// Each Update() takes the measured planar pose and velocities (what wheel
// encoders and an IMU give a real robot) and returns wheel speed commands:
//   yaw rate omega = v (kappa - e_y / L^2 - 2 sin(e_yaw) / L): kappa is the
//            path's curvature just ahead, e_y the cross-track error (left
//            positive), e_yaw the heading error and L the look-ahead
//            distance; along the path the error obeys e'' + 2/L e' + e/L^2 = 0,
//            critically damped. Then a PI loop on the measured yaw rate,
//            because a skid-steer vehicle turns less than its wheel-speed
//            difference says
//   wheels   left = (v - omega * B / 2) / r, right = (v + omega * B / 2) / r
//            with B the track times the skid factor.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sensors/common/validation.h"
#include "sim/path_trajectory.h"

namespace gvo::sim {

struct FollowerOptions {
  double lookahead_m = 1.5;       // minimum look-ahead distance
  double lookahead_time_s = 1.5;  // look-ahead grows with speed
  double yaw_rate_kp = 2.0;       // PI on the yaw-rate error
  double yaw_rate_ki = 4.0;
  double speed_ki = 1.0;          // I on the forward-speed error
  double skid_factor = 4.0;       // effective track / track (about 4.8 measured on pavement)
  double max_yaw_rate_radps = 1.0;
  double creep_mps = 0.05;        // least speed while the path is not done
  double arrive_m = 0.05;         // done within this of the path's end
  // The ranges, each key by its scenario name under vehicle.follower: (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

struct WheelCommand {
  double left_radps = 0.0, right_radps = 0.0;
  double v_mps = 0.0, omega_radps = 0.0;  // the demanded body motion
};

class PathFollower {
 public:
  // `path` must be a waypoint path and outlive the follower.
  PathFollower(const PathTrajectory* path, const PathOptions& path_opt, const FollowerOptions& opt, double track_m,
               double wheel_radius_m);

  // t_s from the start of the run; position and heading in g; measured
  // forward speed and yaw rate; dt_s since the last call.
  WheelCommand Update(double t_s, const Eigen::Vector2d& r_ing, double yaw_rad, double v_mps, double omega_radps,
                      double dt_s);

  double progress_m() const { return s_near_; }
  double path_length_m() const { return length_m_; }
  // Signed distance from the nearest path point, left positive.
  double cross_track_m() const { return cross_track_m_; }
  bool arrived() const { return arrived_; }
  // Time at which the vehicle arrived (or -1).
  double arrival_time_s() const { return arrival_t_; }

 private:
  double SpeedAt(double s) const;
  const PathTrajectory* path_;
  PathOptions popt_;
  FollowerOptions opt_;
  double track_m_, wheel_radius_m_;
  std::vector<Eigen::Vector2d> pts_;  // the path every kStep metres
  std::vector<Eigen::Vector2d> tan_;
  std::vector<double> kappa_;  // signed curvature (1/m), left positive
  double length_m_ = 0.0;
  size_t near_ = 0;
  double s_near_ = 0.0, cross_track_m_ = 0.0;
  double yaw_int_ = 0.0, speed_int_ = 0.0;
  bool arrived_ = false;
  double arrival_t_ = -1.0;
};

}  // namespace gvo::sim
