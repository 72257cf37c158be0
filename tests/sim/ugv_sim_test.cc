#include "sim/ugv_sim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"
#include "sim/mjcf_world.h"
#include "sim/path_follower.h"
#include "sim/path_trajectory.h"
#include "tests/testing/path_distance.h"

namespace gvo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// MuJoCo's warnings (a full contact buffer, NaNs) fail the test that caused them.
void FailOnWarning(const char* msg) { ADD_FAILURE() << "MuJoCo warning: " << msg; }
class MujocoWarnings : public ::testing::Environment {
 public:
  void SetUp() override { mju_user_warning = FailOnWarning; }
};
const auto* const kWarnings = ::testing::AddGlobalTestEnvironment(new MujocoWarnings);

// A drive: the path, the world and vehicle it ran in, the model, what came out.
struct DriveRun {
  PathOptions popt;
  WorldOptions world;
  VehicleOptions vehicle;
  UgvSimOptions opt;
  ModelPtr model;
  UgvRecording rec;
  UgvDiagnostics diag;
};

// Builds the world with the vehicle at the path's start, facing along it, and drives the path.
void Drive(DriveRun* run) {
  const PathTrajectory path(run->popt);
  Eigen::Vector3d p0, t0;
  path.PointAt(0.0, &p0, &t0);
  run->model = CompileMjcf(BuildMjcf(run->world, run->vehicle, p0.head<2>(), std::atan2(t0.y(), t0.x()),
                                     run->opt.physics_dt_s),
                           "test");
  run->rec = SimulateUgv(run->model.get(), path, run->popt, run->world, run->vehicle, run->opt, nullptr, &run->diag);
}

PathOptions Waypoints(std::vector<Eigen::Vector3d> wp, double turn_radius_m = 3.0) {
  PathOptions p;
  p.waypoints = std::move(wp);
  p.turn_radius_m = turn_radius_m;
  p.speed_mps = 1.0;
  p.start_wait_s = 2.0;
  p.end_wait_s = 2.0;
  return p;
}

// The 50 m L path; a "circle": a 10 m square with 5 m fillets, nearly no straight legs left.
PathOptions LPath() { return Waypoints({{0, 0, 0}, {30, 0, 0}, {30, 20, 0}}); }
PathOptions CirclePath() { return Waypoints({{5, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}, {0, 0, 0}, {5, 0, 0}}, 5.0); }

std::string Warnings(const UgvDiagnostics& d) {
  std::string s;
  for (const auto& w : d.warnings) s += "\n  " + w;
  return s.empty() ? " none" : s;
}

void Print(const char* name, const UgvDiagnostics& d) {
  std::printf(
      "%s: sim %.1f s in %.2f s wall (%.0fx real time), %ld steps, driven %.2f m, progress %.2f of %.2f m\n"
      "  cross-track rms %.3f m max %.3f m; lateral speed rms %.4f m/s max %.4f m/s; forward slip rms %.4f\n"
      "  wheel odometry at the end: %.3f m, %.2f deg; warnings:%s\n",
      name, d.sim_time_s, d.wall_s, d.realtime_factor, d.steps, d.distance_m, d.progress_m, d.path_length_m,
      d.cross_track_rms_m, d.cross_track_max_m, d.lateral_rms_mps, d.lateral_max_mps, d.forward_slip_rms,
      d.wheel_odometry_error_m, d.wheel_odometry_heading_deg, Warnings(d).c_str());
}

// The body-frame lateral speed from the recorded poses alone (central
// differences), rms over the steps where the vehicle moves faster than 0.2 m/s.
double LateralRmsFromRecording(const UgvRecording& rec) {
  const auto& s = rec.samples();
  const double dt = rec.dt_s();
  double sum2 = 0.0;
  long n = 0;
  for (size_t k = 1; k + 1 < s.size(); ++k) {
    const Eigen::Vector3d v_g = (s[k + 1].r_vg_ing - s[k - 1].r_vg_ing) / (2.0 * dt);
    if (v_g.head<2>().norm() < 0.2) continue;
    const Eigen::Vector3d v_v = s[k].q_gv.conjugate() * v_g;
    sum2 += v_v.y() * v_v.y();
    ++n;
  }
  return n ? std::sqrt(sum2 / n) : 0.0;
}

using gvo::testing::DistanceToPath;

// The yaw change of a recording from its first to its last pose, unwrapped (whole turns count).
double TurnedDeg(const UgvRecording& rec) {
  double turned = 0.0, prev = 0.0;
  for (size_t k = 0; k < rec.samples().size(); ++k) {
    const Eigen::Matrix3d C = rec.samples()[k].q_gv.toRotationMatrix();
    const double yaw = std::atan2(C(1, 0), C(0, 0));
    if (k > 0) turned += std::remainder(yaw - prev, 2.0 * kPi);
    prev = yaw;
  }
  return turned * 180.0 / kPi;
}

// (1) Driving a circle on pavement, a skid-steer vehicle slides sideways
// (the body's lateral speed is not zero) and its wheel odometry, which
// assumes rolling wheels on the geometric track, drifts: the wheels' speed
// difference over-states a turn (to the left here: a positive heading error,
// counted in whole turns). A half circle shows the same; a straight drive is
// the control, where the same figures are much smaller.
TEST(UgvSim, DrivingACircleShowsLateralSlipAndWheelOdometryError) {
  DriveRun circle;
  circle.popt = CirclePath();
  Drive(&circle);
  Print("circle (radius 5 m fillets), pavement", circle.diag);
  const double lat_rec = LateralRmsFromRecording(circle.rec), turned = TurnedDeg(circle.rec);
  std::printf("  lateral speed rms from the recorded poses: %.4f m/s; turned %.1f deg, the wheels say %.1f deg "
              "(x %.2f)\n",
              lat_rec, turned, turned + circle.diag.wheel_odometry_heading_deg,
              1.0 + circle.diag.wheel_odometry_heading_deg / turned);
  EXPECT_TRUE(circle.diag.warnings.empty()) << Warnings(circle.diag);
  EXPECT_EQ(circle.world.SurfaceAt(5.0, 5.0).name, "pavement");
  EXPECT_GT(circle.diag.lateral_rms_mps, 0.005);
  EXPECT_GT(lat_rec, 0.005);
  // the diagnostic agrees with what the recorded poses say
  EXPECT_NEAR(circle.diag.lateral_rms_mps, lat_rec, 0.3 * lat_rec);
  EXPECT_NEAR(turned, 360.0, 10.0);
  EXPECT_GT(circle.diag.wheel_odometry_error_m, 0.3);
  EXPECT_GT(circle.diag.wheel_odometry_heading_deg, 5.0);
  // a skid-steer vehicle's effective track is well beyond the geometric one
  EXPECT_GT(1.0 + circle.diag.wheel_odometry_heading_deg / turned, 1.5);

  DriveRun half;
  half.popt = Waypoints({{5, 0, 0}, {10, 0, 0}, {10, 10, 0}, {5, 10, 0}}, 5.0);
  Drive(&half);
  Print("half circle (radius 5 m), pavement", half.diag);
  const double half_turned = TurnedDeg(half.rec);
  std::printf("  turned %.1f deg, the wheels say %.1f deg\n", half_turned,
              half_turned + half.diag.wheel_odometry_heading_deg);
  EXPECT_TRUE(half.diag.warnings.empty()) << Warnings(half.diag);
  EXPECT_NEAR(half_turned, 180.0, 10.0);
  EXPECT_GT(half.diag.lateral_rms_mps, 0.005);
  EXPECT_GT(half.diag.wheel_odometry_error_m, 0.3);
  EXPECT_GT(half.diag.wheel_odometry_heading_deg, 5.0);

  DriveRun straight;
  straight.popt = Waypoints({{0, 0, 0}, {20, 0, 0}});
  Drive(&straight);
  Print("straight 20 m, pavement", straight.diag);
  EXPECT_TRUE(straight.diag.warnings.empty()) << Warnings(straight.diag);
  EXPECT_LT(straight.diag.lateral_rms_mps, 0.5 * circle.diag.lateral_rms_mps);
  EXPECT_LT(std::fabs(straight.diag.wheel_odometry_heading_deg), 0.5 * std::fabs(circle.diag.wheel_odometry_heading_deg));
}

// (2) The follower drives the 50 m L path (one 90 degree corner) with a
// cross-track error under 0.3 m at worst and 0.1 m rms, as the simulator
// reports it and as measured independently from the recorded poses, and
// arrives at the end. (4) The real-time factor is printed, not asserted.
TEST(UgvSim, FollowerTracksTheLPath) {
  DriveRun run;
  run.popt = LPath();
  Drive(&run);
  Print("L path (0,0)-(30,0)-(30,20), pavement", run.diag);
  const UgvDiagnostics& d = run.diag;
  EXPECT_TRUE(d.warnings.empty()) << Warnings(d);
  EXPECT_LT(d.cross_track_max_m, 0.3);
  EXPECT_LT(d.cross_track_rms_m, 0.1);
  EXPECT_GT(d.cross_track_max_m, 0.0);  // it was measured at all
  EXPECT_NEAR(d.progress_m, d.path_length_m, 0.06);
  // independently: the recorded positions every 0.1 s while moving, after the first 2 m
  const PathTrajectory path(run.popt);
  const auto& s = run.rec.samples();
  const size_t stride = static_cast<size_t>(std::lround(0.1 / run.rec.dt_s()));
  double e_max = 0.0, e2 = 0.0;
  int n = 0;
  for (size_t k = stride; k + stride < s.size(); k += stride) {
    const double speed = (s[k + 1].r_vg_ing - s[k - 1].r_vg_ing).head<2>().norm() / (2.0 * run.rec.dt_s());
    if (speed < 0.2 || (s[k].r_vg_ing - s[0].r_vg_ing).head<2>().norm() < 2.0) continue;
    const double e = DistanceToPath(path, s[k].r_vg_ing.head<2>());
    e_max = std::max(e_max, e);
    e2 += e * e;
    ++n;
  }
  const double e_rms = n ? std::sqrt(e2 / n) : 0.0;
  std::printf("  from the recording: cross-track rms %.3f m max %.3f m over %d points\n", e_rms, e_max, n);
  EXPECT_GT(n, 300);
  EXPECT_LT(e_max, 0.3);
  EXPECT_LT(e_rms, 0.1);
  // it stops at the end of the path and the run ends after the end wait
  const Eigen::Vector3d end = s.back().r_vg_ing;
  EXPECT_LT((end.head<2>() - Eigen::Vector2d(30.0, 20.0)).norm(), 0.2) << end.transpose();
  EXPECT_LT(d.sim_time_s, 2.0 * path.duration_s());
  EXPECT_NEAR(d.distance_m, d.path_length_m, 0.5);
  EXPECT_GT(d.realtime_factor, 0.0);
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// (3) Two runs (each with its own freshly compiled model) give bit-identical recordings.
TEST(UgvSim, DeterministicRecordings) {
  DriveRun a, b;
  a.popt = b.popt = CirclePath();
  Drive(&a);
  Drive(&b);
  ASSERT_EQ(a.rec.samples().size(), b.rec.samples().size());
  ASSERT_GT(a.rec.samples().size(), 1000u);
  long differ = 0;
  for (size_t k = 0; k < a.rec.samples().size(); ++k) {
    const UgvSample &x = a.rec.samples()[k], &y = b.rec.samples()[k];
    bool same = true;
    for (int i = 0; i < 3; ++i) same = same && SameBits(x.r_vg_ing[i], y.r_vg_ing[i]);
    for (int i = 0; i < 4; ++i) same = same && SameBits(x.q_gv.coeffs()[i], y.q_gv.coeffs()[i]);
    differ += !same;
  }
  EXPECT_EQ(differ, 0) << "of " << a.rec.samples().size() << " samples";
  EXPECT_TRUE(SameBits(a.diag.cross_track_rms_m, b.diag.cross_track_rms_m));
  EXPECT_TRUE(SameBits(a.diag.wheel_odometry_error_m, b.diag.wheel_odometry_error_m));
  std::printf("determinism: %zu samples, %ld differ; real-time factors %.0fx and %.0fx\n", a.rec.samples().size(),
              differ, a.diag.realtime_factor, b.diag.realtime_factor);
}

// (5) A vehicle whose motors cannot turn its wheels makes no progress and
// the run stops with a 'stuck' warning (flat ground: nothing else moves it).
TEST(UgvSim, VehicleThatCannotMoveIsStuck) {
  DriveRun run;
  run.popt = LPath();
  run.world.terrain_amplitude_m = 0.0;
  run.vehicle.wheel_torque_max_nm = 1e-3;
  run.opt.stuck_after_s = 5.0;
  Drive(&run);
  Print("wheel torque 0.001 N m", run.diag);
  ASSERT_EQ(run.diag.warnings.size(), 1u) << Warnings(run.diag);
  EXPECT_NE(run.diag.warnings[0].find("stuck"), std::string::npos) << run.diag.warnings[0];
  EXPECT_LT(run.diag.progress_m, 0.1);
  EXPECT_LT(run.diag.distance_m, 0.1);
  // it gave up stuck_after_s after the start wait, not at the timeout
  EXPECT_NEAR(run.diag.sim_time_s, run.popt.start_wait_s + run.opt.stuck_after_s, 0.1);
}

// (5) Terrain far too rough for the vehicle ends the run with a tip-over or
// stuck warning, never silently, and the recording bears the warning out.
// 3 m hills every 8 m (slopes up to 70 degrees): it tips where it is put
// down; 2 m every 8 m: it drives onto a slope and tips; 1 m every 5 m: it
// cannot climb out of its hollow.
TEST(UgvSim, VeryRoughTerrainTipsOverOrGetsStuck) {
  struct Case {
    double amplitude_m, wavelength_m;
  };
  for (const Case c : {Case{3.0, 8.0}, Case{2.0, 8.0}, Case{1.0, 5.0}}) {
    DriveRun run;
    run.popt = Waypoints({{0, 0, 0}, {30, 0, 0}});
    run.world.layout = "open";
    run.world.min_ing = {-20.0, -20.0};
    run.world.max_ing = {50.0, 20.0};
    run.world.terrain_amplitude_m = c.amplitude_m;
    run.world.terrain_wavelength_m = c.wavelength_m;
    run.opt.stuck_after_s = 8.0;
    Drive(&run);
    char name[96];
    std::snprintf(name, sizeof(name), "rough terrain (%.0f m amplitude, %.0f m wavelength)", c.amplitude_m,
                  c.wavelength_m);
    Print(name, run.diag);
    SCOPED_TRACE(name);
    ASSERT_EQ(run.diag.warnings.size(), 1u) << Warnings(run.diag);
    const std::string& w = run.diag.warnings.front();
    const bool tipped = w.find("tipped over") != std::string::npos, stuck = w.find("stuck") != std::string::npos;
    EXPECT_TRUE(tipped || stuck) << w;
    EXPECT_LT(run.diag.progress_m, run.diag.path_length_m - 1.0);
    const auto& s = run.rec.samples();
    if (tipped) {  // the last pose is tilted past tip_angle_deg
      const double tilt = std::acos(std::clamp(s.back().q_gv.toRotationMatrix()(2, 2), -1.0, 1.0)) * 180.0 / kPi;
      EXPECT_GT(tilt, run.opt.tip_angle_deg);
    }
    if (stuck) {  // it moved less than 0.1 m along the path in the last stuck_after_s
      const size_t back = static_cast<size_t>(run.opt.stuck_after_s / run.rec.dt_s());
      ASSERT_GT(s.size(), back);
      EXPECT_LT(std::fabs(s.back().r_vg_ing.x() - s[s.size() - 1 - back].r_vg_ing.x()), 0.1);
    }
  }
}

// (5) A path that runs off the edge of the world ends with a warning there.
TEST(UgvSim, LeavingTheWorldIsReported) {
  DriveRun run;
  run.popt = Waypoints({{0, 0, 0}, {30, 0, 0}});
  run.world.layout = "open";
  run.world.min_ing = {-10.0, -10.0};
  run.world.max_ing = {12.0, 10.0};
  Drive(&run);
  Print("path off the world's edge at x = 12 m", run.diag);
  ASSERT_EQ(run.diag.warnings.size(), 1u) << Warnings(run.diag);
  EXPECT_NE(run.diag.warnings[0].find("left the world"), std::string::npos) << run.diag.warnings[0];
  EXPECT_NEAR(run.rec.samples().back().r_vg_ing.x(), 12.0, 0.1);
}

// (5) A vehicle that keeps creeping forward (wheel speed capped at 0.3
// rad/s, 0.1 m/s) is not stuck, but runs out of time: timeout_factor times the
// planned duration plus 60 s.
TEST(UgvSim, SlowVehicleTimesOut) {
  DriveRun run;
  run.popt = Waypoints({{0, 0, 0}, {30, 0, 0}});
  run.world.terrain_amplitude_m = 0.0;
  run.vehicle.wheel_speed_max_radps = 0.3;
  run.opt.timeout_factor = 1.0;
  Drive(&run);
  Print("wheel speed capped at 0.3 rad/s", run.diag);
  const PathTrajectory path(run.popt);
  ASSERT_EQ(run.diag.warnings.size(), 1u) << Warnings(run.diag);
  EXPECT_NE(run.diag.warnings[0].find("did not finish"), std::string::npos) << run.diag.warnings[0];
  EXPECT_NEAR(run.diag.sim_time_s, path.duration_s() + 60.0, 0.01);
  // it crept along at the capped speed
  const double creep = 0.3 * run.vehicle.wheel_radius_m;
  EXPECT_GT(run.diag.progress_m, 0.8 * creep * (run.diag.sim_time_s - run.popt.start_wait_s));
  EXPECT_LT(run.diag.progress_m, 1.05 * creep * (run.diag.sim_time_s - run.popt.start_wait_s));
}

// A vehicle at rest on flat ground at the origin, heading yaw, with its axles
// at wheel-radius height.
UgvSample RestingAt(double yaw, const VehicleOptions& v) {
  UgvSample s;
  s.r_vg_ing = Eigen::Vector3d(0.0, 0.0, v.wheel_radius_m);
  s.q_gv = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

Eigen::Vector3d EnuDir(double az_from_east_deg, double el_deg) {
  const double a = az_from_east_deg * kPi / 180.0, e = el_deg * kPi / 180.0;
  return Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
}

// (6) The sky as the antenna sees it in the MuJoCo scene: a ray towards a
// building is blocked by the building, straight up is clear, low and
// backwards (towards the mast, behind the antenna) is blocked by the mast,
// down is the vehicle or the terrain. The scene follows the recorded pose:
// turned round, the same world direction is no longer behind the antenna.
// The sky tests' world: open and flat, with only the given buildings; and their site and time.
WorldOptions FlatWorldWith(std::vector<Building> buildings) {
  WorldOptions world;
  world.layout = "open";
  world.terrain_amplitude_m = 0.0;
  world.buildings_given = true;
  world.buildings = std::move(buildings);
  return world;
}
gnss::LocalFrame SkyTestFrame() {
  return gnss::LocalFrame(gnss::Geodetic{gnss::DegToRad(45.5), gnss::DegToRad(-73.6), 50.0});
}
const gnss::GpsTime kSkyTestT0(2200, 345600.0);

TEST(UgvSim, MujocoSkyOcclusionSeesBuildingMastVehicleAndTerrain) {
  // east, 20 m tall
  const WorldOptions world = FlatWorldWith({Building{{25.0, 0.0}, {10.0, 10.0, 20.0}, 0.0}});
  const VehicleOptions v;
  const ModelPtr model = CompileMjcf(BuildMjcf(world, v, {0.0, 0.0}, 0.0, 0.002), "sky");
  // facing east at t = 0, facing west at t = 1 s
  const UgvRecording rec(1.0, {RestingAt(0.0, v), RestingAt(kPi, v)});
  const gnss::LocalFrame frame = SkyTestFrame();
  const gnss::GpsTime t0 = kSkyTestT0;
  const MujocoSkyOcclusion sky(model.get(), &rec, frame, t0);
  long calls = 0;
  auto blocked = [&](double t, const Eigen::Vector3d& u_enu) {
    ++calls;
    const Eigen::Vector3d r_ant = frame.EcefFromEnu(rec.PointIng(t, v.r_rv_inv));
    return sky.IsBlocked(t0 + t, r_ant, frame.C_ge().transpose() * u_enu);
  };
  auto count = [&](const char* what) {
    const auto it = sky.blocked_by().find(what);
    return it == sky.blocked_by().end() ? 0L : it->second;
  };
  // towards the building's centre
  const Eigen::Vector3d r_ant0 = rec.PointIng(0.0, v.r_rv_inv);
  const Eigen::Vector3d to_building = (Eigen::Vector3d(25.0, 0.0, 10.0) - r_ant0).normalized();
  EXPECT_TRUE(blocked(0.0, to_building));
  EXPECT_EQ(count("building"), 1);
  // over the roof: clear
  EXPECT_FALSE(blocked(0.0, EnuDir(0.0, 60.0)));
  // straight up: clear
  EXPECT_FALSE(blocked(0.0, Eigen::Vector3d::UnitZ()));
  // backwards (-x of the vehicle, west) at 20 degrees: the mast
  EXPECT_TRUE(blocked(0.0, EnuDir(180.0, 20.0)));
  EXPECT_EQ(count("mast"), 1);
  // sideways at 20 degrees: nothing
  EXPECT_FALSE(blocked(0.0, EnuDir(90.0, 20.0)));
  // straight down: the chassis under the antenna
  EXPECT_TRUE(blocked(0.0, -Eigen::Vector3d::UnitZ()));
  EXPECT_EQ(count("vehicle"), 1);
  // sideways 10 degrees down: over the wheels onto the ground
  EXPECT_TRUE(blocked(0.0, EnuDir(90.0, -10.0)));
  EXPECT_EQ(count("terrain"), 1);
  // turned round: west is ahead and clear, east at 20 degrees is behind, the mast
  EXPECT_FALSE(blocked(1.0, EnuDir(180.0, 20.0)));
  EXPECT_TRUE(blocked(1.0, EnuDir(0.0, 20.0)));
  EXPECT_EQ(count("mast"), 2);
  EXPECT_EQ(count("building"), 1);
  // and back again
  EXPECT_TRUE(blocked(0.0, EnuDir(0.0, 20.0)));
  EXPECT_EQ(count("building"), 2);
  EXPECT_EQ(sky.rays(), calls);
  EXPECT_EQ(count("other"), 0);
}

// Wall multipath geometry: a building whose west face stands d = 19.4 m east
// of the antenna (the vehicle faces it) reflects a satellite in the west (u . n > 0 with n = west)
// with excess path 2 d (u . n); a satellite in the east (behind the face's
// normal) or one whose mirrored ray passes over the roof has no reflection.
TEST(UgvSim, MujocoSkyOcclusionFindsTheReflectingWall) {
  // west face at x = 20
  const WorldOptions world = FlatWorldWith({Building{{25.0, 0.0}, {10.0, 40.0, 20.0}, 0.0}});
  const VehicleOptions v;
  const ModelPtr model = CompileMjcf(BuildMjcf(world, v, {0.0, 0.0}, 0.0, 0.002), "wall");
  // facing the wall: the mast stands west of the antenna, out of the reflected ray's way
  const UgvRecording rec(1.0, {RestingAt(0.0, v), RestingAt(0.0, v)});
  const gnss::LocalFrame frame = SkyTestFrame();
  const gnss::GpsTime t0 = kSkyTestT0;
  const MujocoSkyOcclusion sky(model.get(), &rec, frame, t0);
  const Eigen::Vector3d p = rec.PointIng(0.0, v.r_rv_inv);
  const Eigen::Vector3d r_ant = frame.EcefFromEnu(p);
  auto reflect = [&](const Eigen::Vector3d& u_enu, double* delta) {
    return sky.Reflection(t0, r_ant, frame.C_ge().transpose() * u_enu, delta);
  };
  const double d = 20.0 - p.x();
  double delta = 0.0;
  // west, 30 degrees up: mirrored towards the wall at 30 degrees, it meets the face 20 m tall
  const Eigen::Vector3d u_west = EnuDir(180.0, 30.0);
  ASSERT_TRUE(reflect(u_west, &delta));
  EXPECT_NEAR(delta, 2.0 * d * u_west.dot(-Eigen::Vector3d::UnitX()), 1e-9);
  // south-west at 20 degrees: still in front of the face, the mirrored ray hits it off-axis
  const Eigen::Vector3d u_sw = EnuDir(200.0, 20.0);
  ASSERT_TRUE(reflect(u_sw, &delta));
  EXPECT_NEAR(delta, 2.0 * d * u_sw.dot(-Eigen::Vector3d::UnitX()), 1e-9);
  // east: behind the face normal, no specular reflection off it
  EXPECT_FALSE(reflect(EnuDir(0.0, 30.0), &delta));
  // west but high: the mirrored ray at 60 degrees passes over the 20 m roof
  EXPECT_FALSE(reflect(EnuDir(180.0, 60.0), &delta));
  EXPECT_EQ(sky.reflections(), 2);
  // turned round, the mast stands between the antenna and the wall and takes the reflected ray
  const UgvRecording turned(1.0, {RestingAt(kPi, v), RestingAt(kPi, v)});
  const MujocoSkyOcclusion sky_turned(model.get(), &turned, frame, t0);
  EXPECT_FALSE(sky_turned.Reflection(t0, frame.EcefFromEnu(turned.PointIng(0.0, v.r_rv_inv)),
                                     frame.C_ge().transpose() * u_west, &delta));
}

// NLOS geometry in a street canyon: a building south of the antenna (north
// face at y = -8 m, 15 m tall) blocks a satellite in the south at 35 degrees;
// the building north of it (south face at y = +d) reflects it with excess
// path 2 d (u . n), n = south, the image-antenna construction. A third
// building south of the first, tall enough to cut the leg from the specular
// point towards the satellite, takes that path away; so does a satellite
// high enough that the mirrored ray passes over the north roof.
TEST(UgvSim, MujocoSkyOcclusionFindsTheNlosPathOfABlockedSatellite) {
  WorldOptions world =
      FlatWorldWith({Building{{0.0, -18.0}, {80.0, 20.0, 15.0}, 0.0},  // south: north face at y = -8
                     Building{{0.0, 20.0}, {80.0, 20.0, 40.0}, 0.0}}); // north: south face at y = 10
  VehicleOptions v;
  v.r_rv_inv = Eigen::Vector3d(0.15, 0.0, 1.7);  // a car-roof antenna over the mast
  const ModelPtr model = CompileMjcf(BuildMjcf(world, v, {0.0, 0.0}, 0.0, 0.002), "canyon");
  const UgvRecording rec(1.0, {RestingAt(0.0, v), RestingAt(0.0, v)});
  const gnss::LocalFrame frame = SkyTestFrame();
  const gnss::GpsTime t0 = kSkyTestT0;
  const MujocoSkyOcclusion sky(model.get(), &rec, frame, t0);
  const Eigen::Vector3d p = rec.PointIng(0.0, v.r_rv_inv);
  const Eigen::Vector3d r_ant = frame.EcefFromEnu(p);
  auto ecef = [&](const Eigen::Vector3d& u_enu) { return Eigen::Vector3d(frame.C_ge().transpose() * u_enu); };
  const Eigen::Vector3d u_south = EnuDir(-90.0, 35.0);
  ASSERT_TRUE(sky.IsBlocked(t0, r_ant, ecef(u_south)));
  double delta = 0.0;
  ASSERT_TRUE(sky.NlosReflection(t0, r_ant, ecef(u_south), &delta));
  const double d = 10.0 - p.y();
  EXPECT_NEAR(delta, 2.0 * d * u_south.dot(-Eigen::Vector3d::UnitY()), 1e-9);
  // the image antenna: mirrored in the face y = 10 it stands at y' = 20 - y; its range towards
  // the satellite is shorter by (y' - y) u_y along u, so the excess is (y' - y)(-u_y)
  EXPECT_NEAR(delta, (20.0 - 2.0 * p.y()) * -u_south.y(), 1e-9);
  EXPECT_EQ(sky.nlos_reflections(), 1);
  // at 80 degrees the mirrored ray meets the plane of the north face 57 m up, over its 40 m roof
  EXPECT_FALSE(sky.NlosReflection(t0, r_ant, ecef(EnuDir(-90.0, 80.0)), &delta));
  // a tall block further south cuts the second leg
  world.buildings.push_back(Building{{0.0, -60.0}, {80.0, 20.0, 200.0}, 0.0});
  const ModelPtr model3 = CompileMjcf(BuildMjcf(world, v, {0.0, 0.0}, 0.0, 0.002), "canyon3");
  const MujocoSkyOcclusion sky3(model3.get(), &rec, frame, t0);
  EXPECT_FALSE(sky3.NlosReflection(t0, r_ant, ecef(u_south), &delta));
  // and the wall multipath query (no second-leg test) still sees the face
  EXPECT_TRUE(sky3.Reflection(t0, r_ant, ecef(u_south), &delta));
}

// (7) AntennaOnRecording: at the recorded steps the antenna is the recorded
// pose applied to r_rv_inv, between them it is interpolated; its velocity is
// the central difference of those positions over 20 ms (a tracking loop's
// time constant, not one physics step), and integrates back to its
// displacement. In the skid turn the vehicle chatters (wheel hop of about a
// millimetre at some 30 Hz), which a per-step difference would show: printed.
TEST(UgvSim, AntennaOnRecordingFollowsThePose) {
  DriveRun run;
  run.popt = Waypoints({{0, 0, 0}, {6, 0, 0}, {6, 6, 0}});  // a turn, on the campus's gentle hills
  Drive(&run);
  ASSERT_TRUE(run.diag.warnings.empty()) << Warnings(run.diag);
  const gnss::LocalFrame frame = SkyTestFrame();
  const gnss::GpsTime t0 = kSkyTestT0;
  const Eigen::Vector3d r_rv_inv = run.vehicle.r_rv_inv;
  const AntennaOnRecording ant(&run.rec, frame, t0, r_rv_inv);
  const auto& s = run.rec.samples();
  const double dt = run.rec.dt_s();
  // the antenna in g at step k, from the recorded pose
  auto antenna = [&](size_t k) { return Eigen::Vector3d(s[k].r_vg_ing + s[k].q_gv.toRotationMatrix() * r_rv_inv); };
  double pos_err = 0.0, mid_err = 0.0, vel_err = 0.0, tilt_max = 0.0;
  for (size_t k = 10; k + 10 < s.size(); k += 37) {
    const double t = k * dt;
    pos_err = std::max(pos_err, (frame.EnuFromEcef(ant.PositionEcef(t0 + t)) - antenna(k)).norm());
    mid_err = std::max(mid_err,
                       (frame.EnuFromEcef(ant.PositionEcef(t0 + (t + 0.5 * dt))) - 0.5 * (antenna(k) + antenna(k + 1))).norm());
    // the velocity in ECEF: the central difference of the recorded antenna positions over +-10 ms (5 steps)
    const Eigen::Vector3d fd_ing = (antenna(k + 5) - antenna(k - 5)) / (10.0 * dt);
    vel_err = std::max(vel_err, (frame.C_ge() * ant.VelocityEcef(t0 + t) - fd_ing).norm());
    tilt_max = std::max(tilt_max, std::acos(std::clamp(s[k].q_gv.toRotationMatrix()(2, 2), -1.0, 1.0)));
  }
  // integrated over the whole drive the velocity gives the displacement
  const size_t k0 = 5, k1 = s.size() - 5;
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  for (size_t k = k0; k < k1; ++k) integral += dt * 0.5 * (ant.VelocityEcef(t0 + k * dt) + ant.VelocityEcef(t0 + (k + 1) * dt));
  const Eigen::Vector3d displacement = ant.PositionEcef(t0 + k1 * dt) - ant.PositionEcef(t0 + k0 * dt);
  const double int_err = (integral - displacement).norm();
  // the velocity against a one-step central difference (what the chatter does per step): on the straight leg
  // (x from 1 to 2.8 m, before the corner's 3 m fillet) and in the turn
  auto jitter = [&](bool turn) {
    double sum2 = 0.0;
    int n = 0;
    for (size_t k = 10; k + 10 < s.size(); ++k) {
      const double x = s[k].r_vg_ing.x(), y = s[k].r_vg_ing.y();
      if (turn ? !(y > 0.5 && y < 2.5) : !(x > 1.0 && x < 2.8 && std::fabs(y) < 0.2)) continue;
      const double h = dt;
      const Eigen::Vector3d fd = (ant.PositionEcef(t0 + (k * dt + h)) - ant.PositionEcef(t0 + (k * dt - h))) / (2.0 * h);
      sum2 += (ant.VelocityEcef(t0 + k * dt) - fd).squaredNorm();
      ++n;
    }
    EXPECT_GT(n, 100) << (turn ? "turn" : "straight");
    return n ? std::sqrt(sum2 / n) : 0.0;
  };
  const double jit_straight = jitter(false), jit_turn = jitter(true);
  std::printf("antenna: |position - pose * r_rv_inv| max %.2g m, mid-step %.2g m; |velocity - central "
              "difference over 20 ms| max %.2g m/s; integrated velocity vs displacement over %.1f m: %.2g m; tilt up to %.2f deg\n"
              "  velocity vs 1-step central difference, rms: straight %.4f m/s, turn %.4f m/s\n",
              pos_err, mid_err, vel_err, displacement.norm(), int_err, tilt_max * 180.0 / kPi, jit_straight, jit_turn);
  EXPECT_LT(pos_err, 1e-6);
  EXPECT_LT(mid_err, 1e-5);
  EXPECT_LT(vel_err, 1e-5);
  EXPECT_GT(displacement.norm(), 8.0);
  EXPECT_LT(int_err, 0.01);
  EXPECT_LT(jit_straight, 0.02);
  EXPECT_GT(tilt_max, 1e-3);  // the terrain tilts the vehicle, so the lever arm is rotated in 3D
}

}  // namespace
}  // namespace gvo::sim
