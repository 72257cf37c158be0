#include "sim/path_follower.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "sim/path_trajectory.h"
#include "tests/testing/path_distance.h"

namespace gvo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTrack = 1.10, kRadius = 0.33;  // the Grizzly-like vehicle's

// A 50 m path with two corners (right, then left).
PathOptions CornerPath() {
  PathOptions o;
  o.waypoints = {{0, 0, 0}, {20, 0, 0}, {20, 15, 0}, {35, 15, 0}};
  o.speed_mps = 1.0;
  o.accel_mps2 = 0.5;
  o.turn_radius_m = 3.0;
  o.start_wait_s = 3.0;
  o.end_wait_s = 2.0;
  return o;
}

using gvo::testing::DistanceToPath;

// A skid-steer vehicle as a kinematic unicycle: it moves at the mean wheel
// speed and turns at the wheel-speed difference over an effective track of
// true_skid times the geometric one; the wheels follow their commands with a
// first-order lag. No MuJoCo.
struct Unicycle {
  double true_skid = 2.2;
  double wheel_lag_s = 0.05;
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  double yaw = 0.0, wl = 0.0, wr = 0.0;
  double v() const { return 0.5 * kRadius * (wl + wr); }
  double omega() const { return kRadius * (wr - wl) / (true_skid * kTrack); }
  void Step(const WheelCommand& c, double dt) {
    const double a = std::min(1.0, dt / wheel_lag_s);
    wl += a * (c.left_radps - wl);
    wr += a * (c.right_radps - wr);
    const double mid = yaw + 0.5 * dt * omega();
    r += dt * v() * Eigen::Vector2d(std::cos(mid), std::sin(mid));
    yaw += dt * omega();
  }
};

struct Drive {
  double ct_rms = 0.0, ct_max = 0.0, ct_max_own = 0.0;  // independent; the follower's own
  double v_max = 0.0, t_arrive = -1.0, t_end = 0.0;
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  double end_yaw = 0.0;
  bool arrived = false;
};

// Drives the unicycle along the path with the follower; the cross-track error
// is measured independently (brute-force distance) every 0.5 s while moving,
// after the first 2 m.
Drive DriveUnicycle(const PathOptions& popt, Unicycle u, double t_max_s) {
  const PathTrajectory path(popt);
  PathFollower f(&path, popt, FollowerOptions(), kTrack, kRadius);
  Eigen::Vector3d p0, t0;
  path.PointAt(0.0, &p0, &t0);
  u.r = p0.head<2>();
  u.yaw = std::atan2(t0.y(), t0.x());
  const double dt = 0.01;
  Drive out;
  double ct2 = 0.0;
  int n = 0;
  for (int k = 0; k * dt < t_max_s; ++k) {
    const double t = k * dt;
    const WheelCommand c = f.Update(t, u.r, u.yaw, u.v(), u.omega(), dt);
    out.v_max = std::max(out.v_max, c.v_mps);
    if (f.progress_m() > 2.0 && !f.arrived()) {
      out.ct_max_own = std::max(out.ct_max_own, std::fabs(f.cross_track_m()));
      if (k % 50 == 0) {
        const double e = DistanceToPath(path, u.r);
        ct2 += e * e;
        ++n;
        out.ct_max = std::max(out.ct_max, e);
      }
    }
    if (f.arrived() && out.t_arrive < 0.0) out.t_arrive = f.arrival_time_s();
    if (f.arrived() && t > f.arrival_time_s() + popt.end_wait_s) break;
    u.Step(c, dt);
    out.t_end = t;
  }
  out.ct_rms = n ? std::sqrt(ct2 / n) : 0.0;
  out.end = u.r;
  out.end_yaw = u.yaw;
  out.arrived = f.arrived();
  return out;
}

// The follower drives a kinematic skid-steer vehicle along a 50 m path with
// two corners within a few centimetres, arrives at the end, and does not
// exceed the path's speed.
TEST(PathFollower, TracksCornerPathWithUnicycle) {
  const PathOptions popt = CornerPath();
  const PathTrajectory path(popt);
  ASSERT_NEAR(path.path_length_m(), 50.0 - 4.0 * (3.0 - 3.0 * kPi / 4.0), 0.1);  // 50 m less the fillets' cut
  const Drive d = DriveUnicycle(popt, Unicycle(), 3.0 * path.duration_s());
  std::printf("unicycle, corner path %.1f m: cross-track rms %.3f m max %.3f m (follower's own max %.3f m), "
              "arrived at %.1f s (planned %.1f s), end (%.2f, %.2f)\n",
              path.path_length_m(), d.ct_rms, d.ct_max, d.ct_max_own, d.t_arrive, path.duration_s() - popt.end_wait_s,
              d.end.x(), d.end.y());
  ASSERT_TRUE(d.arrived);
  EXPECT_LT(d.ct_max, 0.15);
  EXPECT_LT(d.ct_rms, 0.05);
  EXPECT_NEAR(d.ct_max_own, d.ct_max, 0.03);  // the follower measures its error about right
  EXPECT_LE(d.v_max, popt.speed_mps + 1e-12);
  EXPECT_NEAR(d.v_max, popt.speed_mps, 1e-9);  // and reaches the cruise speed
  // at the end, facing along the last leg (+x)
  EXPECT_LT((d.end - Eigen::Vector2d(35.0, 15.0)).norm(), 0.15);
  EXPECT_LT(std::fabs(std::remainder(d.end_yaw, 2.0 * kPi)), 0.1);
  // on time: speeds follow the distance, so a vehicle that tracks well is not late
  EXPECT_NEAR(d.t_arrive, path.duration_s() - popt.end_wait_s, 3.0);
}

// A vehicle that turns much less than its wheel difference says (skid 3.5,
// or 5 as the MuJoCo vehicle on pavement, where the follower assumes 2.2),
// or more (1.5), still tracks: the yaw-rate PI loop makes up for the wrong
// skid factor.
TEST(PathFollower, YawRateLoopAbsorbsWrongSkidFactor) {
  const PathOptions popt = CornerPath();
  const PathTrajectory path(popt);
  for (const double skid : {1.5, 3.5, 5.0}) {
    Unicycle u;
    u.true_skid = skid;
    const Drive d = DriveUnicycle(popt, u, 3.0 * path.duration_s());
    std::printf("unicycle with skid %.1f (follower assumes 2.2): cross-track rms %.3f m max %.3f m, arrived %d\n",
                skid, d.ct_rms, d.ct_max, d.arrived);
    EXPECT_TRUE(d.arrived) << skid;
    EXPECT_LT(d.ct_max, 0.3) << skid;
    EXPECT_LT(d.ct_rms, 0.1) << skid;
  }
}

// Before start_wait_s the commands are zero; right after it the vehicle is
// told to move forward, at no more than the ramp allows.
TEST(PathFollower, WaitsDuringStartWait) {
  PathOptions popt = CornerPath();
  popt.start_wait_s = 4.0;
  const PathTrajectory path(popt);
  PathFollower f(&path, popt, FollowerOptions(), kTrack, kRadius);
  const Eigen::Vector2d r0(0.0, 0.0);
  for (double t = 0.0; t < popt.start_wait_s - 1e-9; t += 0.01) {
    const WheelCommand c = f.Update(t, r0, 0.0, 0.0, 0.0, 0.01);
    ASSERT_EQ(c.left_radps, 0.0) << t;
    ASSERT_EQ(c.right_radps, 0.0) << t;
    ASSERT_EQ(c.v_mps, 0.0) << t;
    ASSERT_EQ(c.omega_radps, 0.0) << t;
  }
  EXPECT_FALSE(f.arrived());
  const WheelCommand c = f.Update(popt.start_wait_s, r0, 0.0, 0.0, 0.0, 0.01);
  EXPECT_GT(c.v_mps, 0.0);
  EXPECT_LT(c.v_mps, 0.2);  // the ramp starts near creep speed, not at cruise
  EXPECT_GT(c.left_radps, 0.0);
  EXPECT_GT(c.right_radps, 0.0);
  EXPECT_NEAR(c.omega_radps, 0.0, 1e-9);  // on the path, facing along it
}

// A static path gives zero commands all along.
TEST(PathFollower, StaticPathGivesZeroCommands) {
  PathOptions popt;
  popt.type = PathOptions::Type::kStatic;
  popt.static_duration_s = 30.0;
  popt.static_heading_deg = 40.0;
  const PathTrajectory path(popt);
  PathFollower f(&path, popt, FollowerOptions(), kTrack, kRadius);
  for (double t = 0.0; t <= 30.0; t += 0.05) {
    // even when pushed off its pose and moving
    const WheelCommand c = f.Update(t, Eigen::Vector2d(1.0, -2.0), 1.0, 0.3, -0.2, 0.05);
    ASSERT_EQ(c.left_radps, 0.0) << t;
    ASSERT_EQ(c.right_radps, 0.0) << t;
    ASSERT_EQ(c.v_mps, 0.0) << t;
    ASSERT_EQ(c.omega_radps, 0.0) << t;
  }
}

// Off the path to the right, the follower turns left (and vice versa); the
// cross-track error is signed left positive.
TEST(PathFollower, SteersBackTowardsThePath) {
  const PathOptions popt = CornerPath();
  const PathTrajectory path(popt);
  for (const double off : {-0.5, 0.5}) {
    PathFollower f(&path, popt, FollowerOptions(), kTrack, kRadius);
    const WheelCommand c = f.Update(popt.start_wait_s + 1.0, Eigen::Vector2d(5.0, off), 0.0, 0.5, 0.0, 0.01);
    EXPECT_NEAR(f.cross_track_m(), off, 1e-9);
    EXPECT_LT(c.omega_radps * off, 0.0) << off;
    EXPECT_LT((c.right_radps - c.left_radps) * off, 0.0) << off;
  }
}

// Once arrived, the commands stay zero.
TEST(PathFollower, StopsAtTheEnd) {
  const PathOptions popt = CornerPath();
  const PathTrajectory path(popt);
  PathFollower f(&path, popt, FollowerOptions(), kTrack, kRadius);
  // walk the follower along the path (the search window moves with it) to the end
  for (double s = 0.0; s <= path.path_length_m(); s += 1.0) {
    Eigen::Vector3d p, t;
    path.PointAt(s, &p, &t);
    f.Update(popt.start_wait_s + s, p.head<2>(), std::atan2(t.y(), t.x()), 1.0, 0.0, 0.01);
  }
  Eigen::Vector3d p, t;
  path.PointAt(path.path_length_m(), &p, &t);
  const double t_end = popt.start_wait_s + path.path_length_m() + 1.0;
  WheelCommand c = f.Update(t_end, p.head<2>(), 0.0, 0.0, 0.0, 0.01);
  EXPECT_TRUE(f.arrived());
  EXPECT_DOUBLE_EQ(f.arrival_time_s(), t_end);
  for (int i = 1; i < 100; ++i) {
    c = f.Update(t_end + 0.01 * i, p.head<2>() + Eigen::Vector2d(0.02, 0.3), 0.2, 0.0, 0.0, 0.01);
    ASSERT_EQ(c.left_radps, 0.0);
    ASSERT_EQ(c.right_radps, 0.0);
  }
}

TEST(PathFollower, OptionsIsValid) {
  std::string why;
  EXPECT_TRUE(FollowerOptions().IsValid(&why)) << why;
  FollowerOptions o;
  o.skid_factor = 0.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("skid_factor"), std::string::npos) << why;
  o = FollowerOptions();
  o.lookahead_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lookahead_m"), std::string::npos) << why;
  o = FollowerOptions();
  o.arrive_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("arrive_m"), std::string::npos) << why;
  // each key as the scenario names it, with its range
  o = FollowerOptions();
  o.yaw_rate_ki = 60.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "vehicle.follower.yaw_rate_ki: value 60 is out of range [0, 50]");
}

}  // namespace
}  // namespace gvo::sim
