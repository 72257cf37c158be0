#include "sim/path_follower.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gvo::sim {

namespace {
constexpr double kStep = 0.05;  // polyline spacing (m)
constexpr double kPi = 3.14159265358979323846;
}

void FollowerOptions::Check(Checker c) const {
  c.Range("lookahead_m", lookahead_m, "[0.2, 50]");
  c.Range("lookahead_time_s", lookahead_time_s, "[0, 20]");
  c.Range("yaw_rate_kp", yaw_rate_kp, "[0, 20]");
  c.Range("yaw_rate_ki", yaw_rate_ki, "[0, 50]");
  c.Range("speed_ki", speed_ki, "[0, 50]");
  c.Range("skid_factor", skid_factor, "[1, 5]");
  // not scenario keys
  c.Range("max_yaw_rate_radps", max_yaw_rate_radps, "(0, 5]");
  c.Range("creep_mps", creep_mps, "(0, 1]");
  c.Range("arrive_m", arrive_m, "(0, 2]");
}

bool FollowerOptions::IsValid(std::string* why) const { return IsValidBy(*this, "vehicle.follower", why); }

PathFollower::PathFollower(const PathTrajectory* path, const PathOptions& popt, const FollowerOptions& opt,
                           double track_m, double wheel_radius_m)
    : path_(path), popt_(popt), opt_(opt), track_m_(track_m), wheel_radius_m_(wheel_radius_m) {
  if (popt.type != PathOptions::Type::kStatic) {
    if (popt.type != PathOptions::Type::kWaypoints) throw std::invalid_argument("PathFollower: a waypoint path");
    length_m_ = path->path_length_m();
    const int n = static_cast<int>(std::ceil(length_m_ / kStep)) + 1;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p, t;
      path->PointAt(std::min(length_m_, i * kStep), &p, &t);
      pts_.push_back(p.head<2>());
      tan_.push_back(t.head<2>().normalized());
    }
    // signed curvature from the tangent's turn over +-2 steps
    kappa_.assign(pts_.size(), 0.0);
    for (size_t i = 0; i < pts_.size(); ++i) {
      const size_t a = i >= 2 ? i - 2 : 0, b = std::min(pts_.size() - 1, i + 2);
      if (b == a) continue;
      const double cross = tan_[a].x() * tan_[b].y() - tan_[a].y() * tan_[b].x();
      const double dot = tan_[a].dot(tan_[b]);
      kappa_[i] = std::atan2(cross, dot) / ((b - a) * kStep);
    }
  }
}

double PathFollower::SpeedAt(double s) const {
  const double a = popt_.accel_mps2;
  const double up = std::sqrt(opt_.creep_mps * opt_.creep_mps + 2.0 * a * std::max(0.0, s));
  const double down = std::sqrt(std::max(0.0, 2.0 * a * (length_m_ - s)));
  return std::max(std::min({popt_.speed_mps, up, down}), opt_.creep_mps);
}

WheelCommand PathFollower::Update(double t, const Eigen::Vector2d& r, double yaw, double v_meas, double w_meas,
                                  double dt) {
  WheelCommand cmd;
  if (pts_.empty() || t < popt_.start_wait_s) return cmd;  // static path or the initial standstill
  // nearest point: search a window ahead of (and a little behind) the last one
  const size_t lo = near_ > 40 ? near_ - 40 : 0;
  const size_t hi = std::min(pts_.size(), near_ + 400);
  double best = 1e300;
  for (size_t i = lo; i < hi; ++i) {
    const double d = (pts_[i] - r).squaredNorm();
    if (d < best) {
      best = d;
      near_ = i;
    }
  }
  s_near_ = std::min(length_m_, near_ * kStep);
  const Eigen::Vector2d off = r - pts_[near_];
  cross_track_m_ = tan_[near_].x() * off.y() - tan_[near_].y() * off.x();
  if (arrived_ || length_m_ - s_near_ < opt_.arrive_m) {
    if (!arrived_) arrival_t_ = t;
    arrived_ = true;
    return cmd;
  }
  const double v = SpeedAt(s_near_);
  const double look = std::max(opt_.lookahead_m, opt_.lookahead_time_s * v);
  // the path's curvature a little ahead (the yaw-rate loop lags), and the heading error
  const size_t k_ff = std::min(kappa_.size() - 1, near_ + static_cast<size_t>(std::lround(0.3 * v / kStep)));
  const double path_yaw = std::atan2(tan_[near_].y(), tan_[near_].x());
  const double e_yaw = std::remainder(yaw - path_yaw, 2.0 * kPi);
  // e'' + (2/L) e' + (1/L^2) e = 0 along the path: critically damped, settling in about 2 L
  double omega = v * (kappa_[k_ff] - cross_track_m_ / (look * look) - 2.0 * std::sin(e_yaw) / look);
  omega = std::clamp(omega, -opt_.max_yaw_rate_radps, opt_.max_yaw_rate_radps);
  // PI on the yaw rate and I on the speed: skid and slip make the vehicle do less than its wheels say
  const double ew = omega - w_meas, ev = v - v_meas;
  yaw_int_ = std::clamp(yaw_int_ + ew * dt, -0.5, 0.5);
  speed_int_ = std::clamp(speed_int_ + ev * dt, -0.5, 0.5);
  const double omega_cmd = omega + opt_.yaw_rate_kp * ew + opt_.yaw_rate_ki * yaw_int_;
  const double v_cmd = v + opt_.speed_ki * speed_int_;
  const double b = opt_.skid_factor * track_m_;
  cmd.v_mps = v;
  cmd.omega_radps = omega;
  cmd.left_radps = (v_cmd - 0.5 * omega_cmd * b) / wheel_radius_m_;
  cmd.right_radps = (v_cmd + 0.5 * omega_cmd * b) / wheel_radius_m_;
  return cmd;
}

}  // namespace gvo::sim
