#include "sim/path_trajectory.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"

namespace gvo::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// A 40 m x 30 m rectangle, open on the last side: three 90 degree corners.
PathOptions Rectangle(double radius = 3.0) {
  PathOptions o;
  o.waypoints = {{0, 0, 0}, {40, 0, 0}, {40, 30, 0}, {0, 30, 0}, {0, 5, 0}};
  o.speed_mps = 1.0;
  o.accel_mps2 = 0.5;
  o.turn_radius_m = radius;
  o.start_wait_s = 5.0;
  o.end_wait_s = 4.0;
  return o;
}

double Yaw(const Eigen::Matrix3d& C_gv) { return std::atan2(C_gv(1, 0), C_gv(0, 0)); }
double WrapPi(double a) { return std::remainder(a, 2.0 * kPi); }

// Sum of the chords between poses dt apart.
double SampledLength(const PathTrajectory& p, double dt) {
  double len = 0.0;
  Eigen::Vector3d prev = p.PoseAt(0.0).r_vg_ing;
  for (double t = dt; t <= p.duration_s() + dt; t += dt) {
    const Eigen::Vector3d r = p.PoseAt(t).r_vg_ing;
    len += (r - prev).norm();
    prev = r;
  }
  return len;
}

using gvo::testing::ExpectInputError;

// A scratch folder for poses files, removed at the end of each test.
class PosesFileTest : public gvo::testing::ScratchDirTest {
 protected:
  PathOptions Poses(const std::string& path) {
    PathOptions o;
    o.type = PathOptions::Type::kPosesFile;
    o.poses_file = path;
    return o;
  }
};

TEST(PathTrajectory, RectangleLengthIsStraightPartsPlusQuarterArcs) {
  for (double r : {0.0, 1.0, 3.0, 7.5}) {
    const PathTrajectory p(Rectangle(r));
    // polyline 40 + 30 + 40 + 25; each 90 degree fillet cuts r from both legs and adds a quarter circle
    const double expected = 135.0 - 3.0 * 2.0 * r + 3.0 * 0.5 * kPi * r;
    EXPECT_NEAR(p.path_length_m(), expected, 1e-6) << "r = " << r;
    EXPECT_NEAR(SampledLength(p, 0.01), expected, 1e-3) << "r = " << r;
    EXPECT_LT((p.PoseAt(0.0).r_vg_ing - Eigen::Vector3d(0, 0, 0)).norm(), 1e-12);
    EXPECT_LT((p.PoseAt(p.duration_s()).r_vg_ing - Eigen::Vector3d(0, 5, 0)).norm(), 1e-9);
  }
}

TEST(PathTrajectory, StartsAndEndsAtRestAndFollowsTheTrapezoid) {
  const PathOptions o = Rectangle();
  const PathTrajectory p(o);
  const double v = o.speed_mps, a = o.accel_mps2, L = p.path_length_m();
  ASSERT_GT(L, v * v / a);
  EXPECT_NEAR(p.duration_s(), o.start_wait_s + o.end_wait_s + 2.0 * v / a + (L - v * v / a) / v, 1e-9);

  const double t_go = o.start_wait_s, t_ramp = v / a, t_stop = p.duration_s() - o.end_wait_s;
  // (the velocity is a central difference 1 ms wide: exact once 1 ms away from a start or stop)
  for (double t = 0.0; t <= t_go; t += 0.25) {
    EXPECT_EQ(p.PoseAt(t).r_vg_ing, o.waypoints.front()) << t;
    if (t < t_go - 1e-3) {
      EXPECT_EQ(p.VelocityIng(t).norm(), 0.0) << t;
    }
  }
  for (double t = t_stop + 1e-3; t <= p.duration_s() + 10.0; t += 0.25) {
    EXPECT_LT((p.PoseAt(t).r_vg_ing - o.waypoints.back()).norm(), 1e-9) << t;
    EXPECT_LT(p.VelocityIng(t).norm(), 1e-9) << t;
  }
  // clamped outside [0, duration]
  EXPECT_EQ(p.PoseAt(-3.0).r_vg_ing, p.PoseAt(0.0).r_vg_ing);

  double v_max = 0.0;
  for (double t = 0.0; t <= p.duration_s(); t += 0.01) {
    const double speed = p.VelocityIng(t).norm();
    v_max = std::max(v_max, speed);
    double expected;
    const double tau = t - t_go;
    if (tau < 0.0) expected = 0.0;
    else if (tau < t_ramp) expected = a * tau;
    else if (t < t_stop - t_ramp) expected = v;
    else if (t < t_stop) expected = a * (t_stop - t);
    else expected = 0.0;
    // away from the profile's kinks, the central difference is exact
    const bool near_kink = std::fabs(tau) < 2e-3 || std::fabs(tau - t_ramp) < 2e-3 ||
                           std::fabs(t - (t_stop - t_ramp)) < 2e-3 || std::fabs(t - t_stop) < 2e-3;
    if (!near_kink) {
      ASSERT_NEAR(speed, expected, 1e-6) << "t = " << t;
    }
  }
  EXPECT_LE(v_max, v + 1e-9);
  EXPECT_GT(v_max, v - 1e-6);
}

TEST(PathTrajectory, ShortPathRampsUpAndDownWithoutReachingCruiseSpeed) {
  PathOptions o;
  o.waypoints = {{0, 0, 0}, {2, 0, 0}};
  o.speed_mps = 3.0;
  o.accel_mps2 = 0.5;
  o.start_wait_s = 1.0;
  o.end_wait_s = 2.0;
  const PathTrajectory p(o);
  // v^2 / a = 18 m > 2 m: a triangle with v_peak = sqrt(L a) = 1 m/s
  EXPECT_NEAR(p.duration_s(), 3.0 + 2.0 * std::sqrt(2.0 / 0.5), 1e-9);
  double v_max = 0.0;
  for (double t = 0.0; t <= p.duration_s(); t += 0.001) v_max = std::max(v_max, p.VelocityIng(t).norm());
  EXPECT_NEAR(v_max, 1.0, 1e-3);
  EXPECT_NEAR(p.PoseAt(1.0 + 2.0).r_vg_ing.x(), 1.0, 1e-9);  // halfway at the peak
}

TEST(PathTrajectory, HeadingIsTangentAndThereIsNoLateralVelocity) {
  for (double mirror : {1.0, -1.0}) {  // left turns, then right turns
    PathOptions o = Rectangle();
    for (auto& w : o.waypoints) w.y() *= mirror;
    const PathTrajectory p(o);
    const double dt = 0.01;
    double prev_yaw = Yaw(p.PoseAt(0.0).C_gv), max_rate = 0.0;
    Eigen::Vector3d prev_r = p.PoseAt(0.0).r_vg_ing;
    int moving = 0;
    for (double t = dt; t <= p.duration_s(); t += dt) {
      const VehiclePose pose = p.PoseAt(t);
      ASSERT_LT((pose.C_gv.transpose() * pose.C_gv - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      ASSERT_NEAR(pose.C_gv.determinant(), 1.0, 1e-12);
      const Eigen::Vector3d v_ing = p.VelocityIng(t);
      if (v_ing.norm() > 1e-2) {
        ++moving;
        const Eigen::Vector3d v_inv = pose.C_gv.transpose() * v_ing;
        ASSERT_GT(v_inv.x(), 0.0) << "t = " << t;
        // a central difference across a line-to-arc joint sees a little of the curvature
        ASSERT_NEAR(v_inv.y(), 0.0, 1e-4) << "t = " << t;
        ASSERT_NEAR(v_inv.z(), 0.0, 1e-9) << "t = " << t;
      }
      // continuous motion, heading rate bounded by v / r on the fillets
      const double yaw = Yaw(pose.C_gv);
      const double rate = std::fabs(WrapPi(yaw - prev_yaw)) / dt;
      max_rate = std::max(max_rate, rate);
      ASSERT_LE(rate, o.speed_mps / o.turn_radius_m * (1.0 + 1e-6)) << "t = " << t;
      ASSERT_LE((pose.r_vg_ing - prev_r).norm(), o.speed_mps * dt + 1e-9) << "t = " << t;
      prev_yaw = yaw;
      prev_r = pose.r_vg_ing;
    }
    EXPECT_GT(moving, 10000);
    EXPECT_NEAR(max_rate, o.speed_mps / o.turn_radius_m, 1e-3);
    // the last leg heads south (north when mirrored)
    EXPECT_NEAR(WrapPi(Yaw(p.PoseAt(p.duration_s()).C_gv) + mirror * kPi / 2.0), 0.0, 1e-9);
  }
}

TEST(PathTrajectory, ShortLegsShrinkTheFilletRadius) {
  PathOptions o;
  o.waypoints = {{0, 0, 0}, {20, 0, 0}, {20, 2, 0}, {0, 2, 0}};  // a 2 m leg between two corners
  o.turn_radius_m = 3.0;
  o.start_wait_s = o.end_wait_s = 0.0;
  const PathTrajectory p(o);
  const double dt = 0.005;
  double max_rate = 0.0, prev_yaw = Yaw(p.PoseAt(0.0).C_gv);
  for (double t = dt; t <= p.duration_s(); t += dt) {
    const VehiclePose pose = p.PoseAt(t);
    // a 3 m fillet would leave the strip 0 <= y <= 2; a shrunk one stays inside
    ASSERT_GE(pose.r_vg_ing.y(), -1e-9) << t;
    ASSERT_LE(pose.r_vg_ing.y(), 2.0 + 1e-9) << t;
    ASSERT_LE(pose.r_vg_ing.x(), 20.0 + 1e-9) << t;
    const double yaw = Yaw(pose.C_gv);
    max_rate = std::max(max_rate, std::fabs(WrapPi(yaw - prev_yaw)) / dt);
    prev_yaw = yaw;
  }
  // the fillet radius is below 1 m (half the short leg), so the heading turns faster than v / 1 m
  EXPECT_GT(max_rate, o.speed_mps / 1.0);
  EXPECT_LT(max_rate, o.speed_mps / 0.25);
  // each corner shortens the path by (2 - pi/2) r with 0 < r < 1
  EXPECT_LT(p.path_length_m(), 42.0);
  EXPECT_GT(p.path_length_m(), 42.0 - 2.0 * (2.0 - kPi / 2.0));
  EXPECT_NEAR(SampledLength(p, 0.005), p.path_length_m(), 1e-3);
  EXPECT_NEAR(WrapPi(Yaw(p.PoseAt(p.duration_s()).C_gv) - kPi), 0.0, 1e-9);
}

TEST(PathTrajectory, PitchFollowsTheSlope) {
  {
    PathOptions o;
    o.waypoints = {{0, 0, 0}, {100, 0, 10}};
    const PathTrajectory p(o);
    EXPECT_NEAR(p.path_length_m(), std::sqrt(100.0 * 100.0 + 10.0 * 10.0), 1e-9);
    const VehiclePose mid = p.PoseAt(p.duration_s() / 2.0);
    EXPECT_NEAR(mid.r_vg_ing.z() / mid.r_vg_ing.x(), 0.1, 1e-9);
    EXPECT_NEAR(std::asin(mid.C_gv(2, 0)), std::atan(0.1), 1e-9);  // nose up
    EXPECT_NEAR(mid.C_gv(2, 1), 0.0, 1e-12);                          // no roll
  }
  {
    // a climb with a corner: both legs keep their own grade up to the fillet
    PathOptions o;
    o.waypoints = {{0, 0, 0}, {50, 0, 5}, {50, 50, 15}, {100, 50, 15}};
    o.turn_radius_m = 4.0;
    const PathTrajectory p(o);
    double z_prev = 0.0;
    for (double t = 0.0; t <= p.duration_s(); t += 0.02) {
      const VehiclePose pose = p.PoseAt(t);
      const Eigen::Vector3d& r = pose.r_vg_ing;
      const double pitch = std::asin(pose.C_gv(2, 0));
      ASSERT_NEAR(pose.C_gv(2, 1), 0.0, 1e-12) << t;
      ASSERT_GE(r.z(), z_prev - 1e-12) << "the climb never goes down, t = " << t;
      ASSERT_LE(r.z() - z_prev, 0.2 * 0.02 * o.speed_mps + 1e-9) << "no height jump, t = " << t;
      z_prev = r.z();
      if (r.y() < 1e-9 && r.x() < 45.0) {  // straight part of leg 1: grade 0.1
        ASSERT_NEAR(r.z(), 0.1 * r.x(), 1e-9) << t;
        if (r.x() > 1.0) {
          ASSERT_NEAR(pitch, std::atan(0.1), 1e-9) << t;
        }
      }
      if (std::fabs(r.x() - 50.0) < 1e-9 && r.y() > 5.0 && r.y() < 45.0) {  // leg 2: grade 0.2
        ASSERT_NEAR(r.z(), 5.0 + 0.2 * r.y(), 1e-9) << t;
        ASSERT_NEAR(pitch, std::atan(0.2), 1e-9) << t;
      }
      if (r.x() > 55.0) {  // leg 3: flat
        ASSERT_NEAR(r.z(), 15.0, 1e-9) << t;
        ASSERT_NEAR(pitch, 0.0, 1e-9) << t;
      }
      const Eigen::Vector3d v = p.VelocityIng(t);
      if (v.norm() > 1e-2) {
        ASSERT_NEAR((pose.C_gv.transpose() * v).z(), 0.0, 1e-6) << t;
      }
    }
    EXPECT_NEAR(z_prev, 15.0, 1e-9);
    EXPECT_NEAR(SampledLength(p, 0.01), p.path_length_m(), 1e-3);
  }
}

// The weave offsets a straight 3 km road by its RMS, keeps the vehicle's velocity along its
// heading, and turns it at the rate its spectrum predicts: for w(s) = sum a sin(k s + phi),
// the yaw rate is v w''(s) for small slopes, of RMS v sqrt(sum a^2 k^4 / 2).
TEST(PathTrajectory, WeaveOffsetsThePathAndTheHeadingFollowsIt) {
  PathOptions o;
  o.waypoints = {{0, 0, 0}, {3000, 0, 0}};
  o.speed_mps = 10.0;
  o.accel_mps2 = 2.0;
  o.start_wait_s = o.end_wait_s = 1.0;
  o.weave.rms_m = 0.3;
  o.weave.wavelength_min_m = 30.0;
  o.weave.wavelength_max_m = 300.0;
  o.weave.components = 6;
  o.weave.seed = 5;
  const PathTrajectory p(o);
  double ss_y = 0.0, ss_rate = 0.0, max_lateral = 0.0;
  int n = 0, n_rate = 0;
  const double dt = 0.05;
  double prev_yaw = Yaw(p.PoseAt(0.0).C_gv);
  for (double t = dt; t <= p.duration_s(); t += dt) {
    const VehiclePose pose = p.PoseAt(t);
    const double yaw = Yaw(pose.C_gv);
    const Eigen::Vector3d v = p.VelocityIng(t);
    if (v.norm() > 9.99) {  // cruising
      ss_y += pose.r_vg_ing.y() * pose.r_vg_ing.y();
      ++n;
      ss_rate += std::pow(WrapPi(yaw - prev_yaw) / dt, 2);
      ++n_rate;
      max_lateral = std::max(max_lateral, std::fabs((pose.C_gv.transpose() * v).y()) / v.norm());
    }
    prev_yaw = yaw;
  }
  ASSERT_GT(n, 4000);
  EXPECT_NEAR(std::sqrt(ss_y / n), 0.3, 0.05);
  EXPECT_LT(max_lateral, 1e-3);  // the heading is the woven path's tangent
  double sum = 0.0;
  const double l0 = std::log(30.0), l1 = std::log(300.0), a = 0.3 * std::sqrt(2.0 / 6.0);
  for (int i = 0; i < 6; ++i) {
    const double k = 2.0 * kPi / std::exp(l0 + (l1 - l0) * i / 5.0);
    sum += a * a * std::pow(k, 4) / 2.0;
  }
  EXPECT_NEAR(std::sqrt(ss_rate / n_rate), 10.0 * std::sqrt(sum), 0.15 * 10.0 * std::sqrt(sum));
  // the seed moves the phases: the same seed gives the same poses, another seed others
  const PathTrajectory same(o);
  EXPECT_EQ(same.PoseAt(100.0).r_vg_ing, p.PoseAt(100.0).r_vg_ing);
  o.weave.seed = 6;
  const PathTrajectory other(o);
  EXPECT_GT((other.PoseAt(100.0).r_vg_ing - p.PoseAt(100.0).r_vg_ing).norm(), 1e-3);
  // off by default: the path itself
  o.weave.rms_m = 0.0;
  const PathTrajectory plain(o);
  EXPECT_NEAR(plain.PoseAt(100.0).r_vg_ing.y(), 0.0, 1e-12);
  // a corner without a fillet (or one tighter than the largest offset) would make the weave
  // jump: refused, naming the waypoint
  PathOptions corner = o;
  corner.weave.rms_m = 0.3;
  corner.waypoints = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}};
  corner.turn_radius_m = 0.0;
  gvo::testing::ExpectInputError([&] { PathTrajectory bad(corner); }, {"path.weave", "waypoint 1", "no fillet"});
  corner.turn_radius_m = 0.5;  // under the largest offset, 0.3 sqrt(12) = 1.04 m
  gvo::testing::ExpectInputError([&] { PathTrajectory bad(corner); }, {"path.weave", "waypoint 1", "fillet of"});
  corner.turn_radius_m = 10.0;
  const PathTrajectory rounded(corner);
  // continuous around the corner: no step over 10 ms larger than the speed allows
  Eigen::Vector3d prev = rounded.PoseAt(0.0).r_vg_ing;
  for (double t = 0.01; t < rounded.duration_s(); t += 0.01) {
    const Eigen::Vector3d r = rounded.PoseAt(t).r_vg_ing;
    ASSERT_LT((r - prev).norm(), 10.0 * 0.01 * 1.2) << t;
    prev = r;
  }
  // bad weaves are refused by name
  std::string why;
  o.weave.rms_m = 6.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("path.weave.rms_m"), std::string::npos);
  o.weave.rms_m = 0.3;
  o.weave.wavelength_max_m = 10.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "path.weave.wavelength_max_m: expected at least wavelength_min_m");
}

TEST(PathTrajectory, StaticPose) {
  PathOptions o;
  o.type = PathOptions::Type::kStatic;
  o.static_duration_s = 120.0;
  o.static_heading_deg = 90.0;
  const PathTrajectory p(o);
  EXPECT_EQ(p.duration_s(), 120.0);
  EXPECT_EQ(p.path_length_m(), 0.0);
  for (double t : {0.0, 60.0, 120.0, 500.0}) {
    const VehiclePose pose = p.PoseAt(t);
    EXPECT_EQ(pose.r_vg_ing, Eigen::Vector3d::Zero());
    EXPECT_LT((pose.C_gv.col(0) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);  // facing north
    EXPECT_LT((pose.C_gv.col(2) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
    EXPECT_EQ(p.VelocityIng(t), Eigen::Vector3d::Zero());
  }
}

TEST_F(PosesFileTest, InterpolatesPositionAndYawAcrossTheWrap) {
  for (const std::string eol : {"\n", "\r\n"}) {
    const std::string path = Write("poses.csv", "t_s,x_m,y_m,z_m,yaw_deg" + eol + "# a comment" + eol +
                                                    "100,0,0,0,170" + eol + eol + "110, 10, 0, 1, -170" + eol +
                                                    "  120,10,10,1,-90" + eol);
    const PathTrajectory p(Poses(path));
    EXPECT_EQ(p.duration_s(), 20.0);  // from the first pose
    auto yaw_deg = [&](double t) { return Yaw(p.PoseAt(t).C_gv) * 180.0 / kPi; };
    EXPECT_NEAR(std::fabs(yaw_deg(5.0)), 180.0, 1e-9);  // through 180, not through 0
    EXPECT_NEAR(yaw_deg(2.5), 175.0, 1e-9);
    EXPECT_NEAR(yaw_deg(7.5), -175.0, 1e-9);
    EXPECT_NEAR(yaw_deg(15.0), -130.0, 1e-9);
    EXPECT_LT((p.PoseAt(5.0).r_vg_ing - Eigen::Vector3d(5, 0, 0.5)).norm(), 1e-12);
    EXPECT_LT((p.PoseAt(15.0).r_vg_ing - Eigen::Vector3d(10, 5, 1)).norm(), 1e-12);
    EXPECT_LT((p.VelocityIng(5.0) - Eigen::Vector3d(1, 0, 0.1)).norm(), 1e-9);
    // clamped at both ends
    EXPECT_EQ(p.PoseAt(-1.0).r_vg_ing, Eigen::Vector3d::Zero());
    EXPECT_EQ(p.PoseAt(99.0).r_vg_ing, Eigen::Vector3d(10, 10, 1));
    EXPECT_NEAR(yaw_deg(99.0), -90.0, 1e-9);
    EXPECT_NEAR(yaw_deg(0.0), 170.0, 1e-9);
  }
  // the other way round: -170 to 170 also goes through 180
  const PathTrajectory q(Poses(Write("back.csv", "0,0,0,0,-170\n1,0,0,0,170\n")));
  EXPECT_NEAR(std::fabs(Yaw(q.PoseAt(0.5).C_gv)), kPi, 1e-9);
  // and a wrap of many turns: 10 deg to 370 deg + 20 deg is a 20 deg turn
  const PathTrajectory w(Poses(Write("turns.csv", "0,0,0,0,10\n1,0,0,0,390\n")));
  EXPECT_NEAR(Yaw(w.PoseAt(0.5).C_gv), 20.0 * kPi / 180.0, 1e-9);
}

TEST(PathTrajectory, BadWaypointsThrowInputError) {
  PathOptions o;
  o.waypoints = {{0, 0, 0}, {10, 0, 0}, {10, 0, 5}};
  ExpectInputError([&] { PathTrajectory p(o); }, {"path.waypoints", "points 1 and 2", "coincide"});
  o.waypoints = {{0, 0, 0}};
  ExpectInputError([&] { PathTrajectory p(o); }, {"path.waypoints", "at least 2"});
  o = PathOptions();
  o.speed_mps = 0.0;
  ExpectInputError([&] { PathTrajectory p(o); }, {"path.speed_mps", "[0.001, 30]"});
  o = PathOptions();
  o.accel_mps2 = -1.0;
  ExpectInputError([&] { PathTrajectory p(o); }, {"path.accel_mps2"});
  o = PathOptions();
  o.type = PathOptions::Type::kPosesFile;
  ExpectInputError([&] { PathTrajectory p(o); }, {"path.poses_file"});
  // the options' Check, each key as the scenario names it
  o = PathOptions();
  o.stops = {{3, 1.0}, {4, 1.0}};
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "path.stops[1].waypoint: value 4 is not an interior waypoint (1 to 3, the number of waypoints - 2)");
  o = PathOptions();
  o.static_duration_s = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "path.duration_s: value 0 is out of range (0, 86400]");
}

TEST_F(PosesFileTest, BadPosesFilesThrowInputErrorWithTheLine) {
  const std::string missing = (dir_ / "missing.csv").string();
  ExpectInputError([&] { PathTrajectory p(Poses(missing)); }, {missing, "cannot open"});

  std::string f = Write("letters.csv", "t_s,x_m,y_m,z_m,yaw_deg\n0,0,0,0,0\n1,0,0,abc,0\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":3:", "t_s,x_m,y_m,z_m,yaw_deg"});
  f = Write("short.csv", "0,0,0,0,0\n1,2,3\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":2:", "expected"});
  f = Write("long.csv", "0,0,0,0,0\n1,2,3,4,5,6\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":2:", "expected"});
  f = Write("trailing.csv", "0,0,0,0,0\n1,2,3,4,5x\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":2:", "expected"});
  f = Write("equal.csv", "# t x y z yaw\n0,0,0,0,0\n1,1,0,0,0\n1,2,0,0,0\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":4:", "times must increase"});
  f = Write("decreasing.csv", "5,0,0,0,0\n4,1,0,0,0\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":2:", "times must increase"});
  f = Write("one.csv", "t_s,x_m,y_m,z_m,yaw_deg\n0,0,0,0,0\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f, "at least 2"});
  f = Write("empty.csv", "");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f, "at least 2"});
  // values that would make the trajectory non-finite
  f = Write("huge.csv", "0,0,0,0,0\n1,1e300,0,0,0\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":2:", "100 km"});
  f = Write("span.csv", "-1e300,0,0,0,0\n1e300,1,0,0,0\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":1:"});
  f = Write("day.csv", "0,0,0,0,0\n86401,1,0,0,0\n");
  ExpectInputError([&] { PathTrajectory p(Poses(f)); }, {f + ":2:", "86400 s"});
}

TEST(AntennaOnPath, PositionIsVehiclePosePlusRotatedLeverArmAndVelocityIsItsRate) {
  const PathOptions o = Rectangle();
  const PathTrajectory path(o);
  const gnss::LocalFrame frame(gnss::Geodetic{gnss::DegToRad(43.782), gnss::DegToRad(-79.466), 150.0});
  const gnss::GpsTime t0(2134, 172800.0);
  const Eigen::Vector3d r_rv_inv(0.60, 0.0, 0.52);
  const AntennaOnPath antenna(&path, frame, t0, r_rv_inv);
  const Eigen::Matrix3d C_eg = frame.C_ge().transpose();
  for (double t = 0.0; t <= path.duration_s(); t += 0.37) {
    const VehiclePose pose = path.PoseAt(t);
    const Eigen::Vector3d expected = frame.EcefFromEnu(pose.r_vg_ing + pose.C_gv * r_rv_inv);
    ASSERT_LT((antenna.PositionEcef(t0 + t) - expected).norm(), 1e-6) << t;
    // (ECEF coordinates of 6e6 m round to 1e-9 m, hence the 1e-5 m/s)
    constexpr double h = 1e-3;
    const Eigen::Vector3d fd = (antenna.PositionEcef(t0 + t + h) - antenna.PositionEcef(t0 + t - h)) / (2.0 * h);
    if (t > h && t < path.duration_s() - h) {
      ASSERT_LT((antenna.VelocityEcef(t0 + t) - fd).norm(), 1e-5) << t;
    }
  }
  // antenna height above the ENU origin: the lever arm's up component
  EXPECT_NEAR(frame.EnuFromEcef(antenna.PositionEcef(t0)).z(), 0.52, 1e-6);
  // cruising on the first straight: the antenna moves with the vehicle, east at v
  const double t_straight = o.start_wait_s + 10.0;
  EXPECT_LT((antenna.VelocityEcef(t0 + t_straight) - C_eg * Eigen::Vector3d(1, 0, 0)).norm(), 1e-6);
  // mid first corner (s = 37 + 3 pi / 4 after a 1 m ramp taking 2 s): the vehicle yaws at
  // omega = v / r, so the antenna 0.6 m ahead also moves sideways at 0.6 omega
  const double t_arc = o.start_wait_s + 2.0 + (37.0 + 3.0 * kPi / 4.0 - 1.0) / o.speed_mps;
  const VehiclePose pose = path.PoseAt(t_arc);
  const Eigen::Vector3d v_inv = pose.C_gv.transpose() * frame.C_ge() * antenna.VelocityEcef(t0 + t_arc);
  EXPECT_NEAR(v_inv.x(), 1.0, 1e-6);
  EXPECT_NEAR(v_inv.y(), 0.6 / 3.0, 1e-6);
  EXPECT_NEAR(v_inv.z(), 0.0, 1e-6);
}

}  // namespace
}  // namespace gvo::sim

namespace gvo::sim {
namespace {

// The car-like speed profile, measured on the trajectory itself by finite
// differences of its poses (not from the profile's knots): the vehicle stands
// still at each stop for its wait, never exceeds the cruise speed, its
// along-track acceleration stays within accel_mps2 and its lateral
// acceleration v * yaw rate within max_lateral_accel_mps2; without stops and
// limit the trapezoidal profile is untouched.
TEST(PathTrajectory, StopsAndCurveSpeedLimitsShapeTheSpeedProfile) {
  PathOptions o;
  o.waypoints = {{0, 0, 0}, {100, 0, 0}, {100, 80, 0}, {150, 80, 0}, {150, 200, 0}};
  o.speed_mps = 12.0;
  o.accel_mps2 = 2.0;
  o.turn_radius_m = 8.0;
  o.start_wait_s = 2.0;
  o.end_wait_s = 2.0;
  const PathTrajectory plain(o);
  o.max_lateral_accel_mps2 = 2.5;
  o.stops = {{1, 6.0}};
  const PathTrajectory car(o);
  EXPECT_NEAR(car.path_length_m(), plain.path_length_m(), 1e-9);
  const double h = 0.01;
  double vmax = 0, amax = 0, latmax = 0, still = 0;
  auto speed = [&](double t) { return car.VelocityIng(t).head<2>().norm(); };
  for (double t = 2.0 + h; t < car.duration_s() - 2.0 - h; t += 0.05) {
    const double v = speed(t);
    vmax = std::max(vmax, v);
    amax = std::max(amax, std::fabs(speed(t + h) - speed(t - h)) / (2 * h));
    const Eigen::Vector3d x1 = car.PoseAt(t + h).C_gv.col(0), x0 = car.PoseAt(t - h).C_gv.col(0);
    const double yaw_rate = std::remainder(std::atan2(x1.y(), x1.x()) - std::atan2(x0.y(), x0.x()), 2 * M_PI) / (2 * h);
    latmax = std::max(latmax, v * std::fabs(yaw_rate));
    if (v < 1e-6) still += 0.05;
  }
  EXPECT_LE(vmax, 12.0 + 1e-6);
  EXPECT_GT(vmax, 11.5);
  EXPECT_LE(amax, 2.0 + 0.05);
  EXPECT_LE(latmax, 2.5 + 0.05);
  EXPECT_GT(latmax, 2.0);  // the limit binds in the corners
  EXPECT_NEAR(still, 6.0, 0.15);
  // where it stands: at waypoint 1, a corner, in the middle of its fillet (45 deg round it)
  double t_stop = 0;
  for (double t = 3.0; t < car.duration_s(); t += 0.05)
    if (speed(t) < 1e-6) {
      t_stop = t;
      break;
    }
  const Eigen::Vector3d p = car.PoseAt(t_stop + 3.0).r_vg_ing;
  const double r = 8.0, c = 100.0 - r;  // the arc's centre (92, 8)
  EXPECT_NEAR(p.x(), c + r * std::sin(M_PI / 4), 0.05);
  EXPECT_NEAR(p.y(), r - r * std::cos(M_PI / 4), 0.05);
  // the plain profile: cruise at 12 m/s through the corners
  double vplain = 0;
  for (double t = 2.0; t < plain.duration_s() - 2.0; t += 0.05) vplain = std::max(vplain, plain.VelocityIng(t).norm());
  EXPECT_NEAR(vplain, 12.0, 1e-3);
  EXPECT_LT(plain.duration_s(), car.duration_s() - 6.0);
}

}  // namespace
}  // namespace gvo::sim
