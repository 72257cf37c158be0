#include "tools/eval/evaluate.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"
#include "tools/dataset/dataset.h"
#include "tools/cli/commands.h"
#include "tests/testing/scratch.h"
#include "tests/tools/eval/eval_fixture.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

using namespace eval_testing;  // NOLINT: the synthetic world (eval_fixture.h)

// The 300 m L-shaped antenna path at 1 m/s: 150 m east, then 150 m north.
Vector3d LPath(double s) { return s <= 150.0 ? Vector3d(s, 0, 0) : Vector3d(150, s - 150.0, 0); }
double LYaw(double s) { return s < 150.0 ? 0.0 : M_PI / 2; }

using gvo::testing::RealDataDir;

class EvaluateTest : public EvalTest {
 protected:
  // An estimate folder with antenna positions est(s) (ENU of kFrame unless
  // `frame` is given) at the seconds in `times`.
  std::string WriteEstimate(const std::string& name, const std::string& method, const std::vector<double>& times,
                            const std::function<Vector3d(double)>& est, bool satellites = false,
                            const gnss::LocalFrame& frame = kFrame) {
    std::string csv = "gps_week,tow_s,x_m,y_m,z_m\n", tum = "# t tx ty tz qx qy qz qw\n",
                sats = "gps_week,tow_s,satellites\n";
    char buf[256];
    for (double s : times) {
      const Vector3d r = frame.EcefFromEnu(est(s));
      std::snprintf(buf, sizeof(buf), "%d,%.4f,%.4f,%.4f,%.4f\n", kWeek, kTow0 + s, r.x(), r.y(), r.z());
      csv += buf;
      const Vector3d p = est(s);
      std::snprintf(buf, sizeof(buf), "%.4f %.4f %.4f %.4f 0 0 0 1\n", kT0 + s, p.x(), p.y(), p.z());
      tum += buf;
      std::snprintf(buf, sizeof(buf), "%d,%.4f,%d\n", kWeek, kTow0 + s, 6 + static_cast<int>(s) % 4);
      sats += buf;
    }
    Write(name + "/antenna_ecef.csv", csv);
    Write(name + "/trajectory.tum", tum);
    Write(name + "/solution.json", "{\"method\": \"" + method + "\", \"epochs\": " + std::to_string(times.size()) + "}\n");
    if (satellites) Write(name + "/satellites.csv", sats);
    return Path(name);
  }

  // An estimate folder of a vehicle with pose T_gv(s) (in ENU of kFrame) and
  // body velocity w(s), antenna at kLever, as gvo estimate writes it for
  // TDCP: trajectory.tum, antenna_ecef.csv, states.csv and a solution.json
  // with enu_origin and the lever arm.
  std::string WriteStatesEstimate(const std::string& name, const std::vector<double>& times,
                                  const std::function<Eigen::Matrix4d(double)>& T_gv,
                                  const std::function<Eigen::Matrix<double, 6, 1>(double)>& w,
                                  const Vector3d& lever = kLever) {
    std::string csv = "gps_week,tow_s,x_m,y_m,z_m\n", tum = "# t tx ty tz qx qy qz qw\n",
                states = "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z\n";
    char buf[256];
    for (double s : times) {
      const Eigen::Matrix4d T = T_gv(s);
      const Vector3d antenna = kFrame.EcefFromEnu(T.topLeftCorner<3, 3>() * lever + T.topRightCorner<3, 1>());
      std::snprintf(buf, sizeof(buf), "%d,%.6f,%.5f,%.5f,%.5f\n", kWeek, kTow0 + s, antenna.x(), antenna.y(),
                    antenna.z());
      csv += buf;
      const Eigen::Quaterniond q(Eigen::Matrix3d(T.topLeftCorner<3, 3>()));
      std::snprintf(buf, sizeof(buf), "%.6f %.5f %.5f %.5f %.9f %.9f %.9f %.9f\n", kT0 + s, T(0, 3), T(1, 3), T(2, 3),
                    q.x(), q.y(), q.z(), q.w());
      tum += buf;
      const auto v = w(s);
      std::snprintf(buf, sizeof(buf), "%d,%.6f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f\n", kWeek, kTow0 + s, v[0], v[1], v[2],
                    v[3], v[4], v[5]);
      states += buf;
    }
    Write(name + "/antenna_ecef.csv", csv);
    Write(name + "/trajectory.tum", tum);
    Write(name + "/states.csv", states);
    char arm[128];
    std::snprintf(arm, sizeof(arm), "[%.6f, %.6f, %.6f]", lever.x(), lever.y(), lever.z());
    Write(name + "/solution.json",
          "{\"method\": \"tdcp\", \"enu_origin\": {\"lat_deg\": 43.782, \"lon_deg\": -79.466, \"h_m\": 150.0},\n"
          " \"lever_arm_r_rv_inv_m\": " + std::string(arm) + "}\n");
    return Path(name);
  }

  // Expects `fn` to throw an InputError starting with `where` and holding every part.
  static void ExpectInputError(const std::function<void()>& fn, const std::string& where,
                               std::initializer_list<std::string> parts) {
    try {
      fn();
      ADD_FAILURE() << "no InputError thrown (expected '" << where << "')";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(where, 0), 0u) << "expected '" << where << "' at the start of: " << what;
      for (const auto& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
  }
};

std::vector<double> Seconds(double from, double to, double step = 1.0) {
  std::vector<double> t;
  for (int k = 0; from + k * step <= to + 1e-9; ++k) t.push_back(from + k * step);
  return t;
}

const MethodResult& Only(const Evaluation& ev) {
  EXPECT_EQ(ev.methods.size(), 1u);
  return ev.methods.at(0);
}

// ---------------------------------------------------------------- whole evaluations on files

// The L path with estimates of known error: exact, a constant velocity bias,
// a 1 m offset, and a rotation.
TEST_F(EvaluateTest, LPathDriftApeRpeHandComputed) {
  const std::string ds = WriteDataset("ds", LPath, LYaw, 300.0);
  const Truth truth = LoadTruth(ds);
  EXPECT_EQ(truth.format, TruthFormat::kDataset);
  ASSERT_EQ(truth.antenna.size(), 1201u);
  EXPECT_LT((truth.r_rv_inv - kLever).norm(), 1e-12);
  // the truth antenna is the path (the lever arm was removed when writing)
  EXPECT_LT((truth.antenna[0].r - kFrame.EcefFromEnu(Vector3d::Zero())).norm(), 2e-4);
  EXPECT_LT((truth.antenna[1000].r - kFrame.EcefFromEnu(LPath(250))).norm(), 2e-4);

  const Vector3d b(0.012, 0.016, 0.015);  // |b| = 0.025 m/s, horizontal 0.02 m/s
  const auto t1hz = Seconds(0, 300);
  const std::string exact = WriteEstimate("exact", "tdcp", t1hz, LPath);
  const std::string bias = WriteEstimate("bias", "doppler", t1hz, [&](double s) { return Vector3d(LPath(s) + b * s); });
  const std::string offset = WriteEstimate("offset", "spp", t1hz, [](double s) { return Vector3d(LPath(s) + Vector3d(1, 0, 0)); });
  const Evaluation ev = Evaluate(truth, {ReadEstimateFolder(exact), ReadEstimateFolder(bias), ReadEstimateFolder(offset)},
                                 EvaluateOptions());
  ASSERT_EQ(ev.methods.size(), 3u);
  // ENU origin at the first truth sample
  EXPECT_LT((ev.frame.r_origin_ecef() - truth.antenna[0].r).norm(), 1e-6);
  EXPECT_NEAR(ev.truth_distance_m.back(), 300.0, 1e-3);

  const double tol = 2e-3;  // 0.1 mm rounding in the files, over 300 m
  {
    const MethodResult& m = ev.methods[0];
    EXPECT_EQ(m.method, "tdcp");
    EXPECT_EQ(m.epochs, 301u);
    EXPECT_EQ(m.trajectory_tum_poses, 301u);
    EXPECT_EQ(m.match.samples.size(), 1201u);
    EXPECT_EQ(m.match.outside_span, 0u);
    EXPECT_EQ(m.match.in_gap, 0u);
    EXPECT_LT(m.ape.max, tol);
    EXPECT_LT(m.rpe_time.max, tol);
    EXPECT_LT(m.drift_from_start_max_m, tol);
    // 300 m, spacing 25: 12 segments of 25 m and 11 of 50 m (the one from 275 m is incomplete)
    ASSERT_EQ(m.drift.size(), 2u);
    EXPECT_EQ(m.drift[0].m.count, 12u);
    EXPECT_EQ(m.drift[1].m.count, 11u);
    EXPECT_LT(m.drift[1].m.max, tol);
  }
  {
    const MethodResult& m = ev.methods[1];
    ASSERT_EQ(m.segments.size(), 23u);
    for (const auto& s : m.segments) {
      SCOPED_TRACE("segment from " + std::to_string(s.start_distance_m) + " m, L " + std::to_string(s.length_m));
      EXPECT_NEAR(s.travelled_m, s.length_m, 1e-3);
      EXPECT_NEAR(s.end_t_s - s.start_t_s, s.length_m, 1e-6);  // 1 m/s
      EXPECT_NEAR(s.error_m, 0.025 * s.length_m, tol);
      EXPECT_NEAR(s.error_pct, 2.5, 100 * tol / s.length_m);
      EXPECT_NEAR(s.error_h_m, 0.02 * s.length_m, tol);
      EXPECT_NEAR(s.error_h_pct, 2.0, 100 * tol / s.length_m);
      EXPECT_NEAR(std::remainder(s.start_distance_m, 25.0), 0.0, 1e-3);
    }
    EXPECT_NEAR(m.drift[0].m.mean, 0.625, tol);
    EXPECT_NEAR(m.drift[0].m.median, 0.625, tol);
    EXPECT_NEAR(m.drift[0].m.max, 0.625, tol);
    EXPECT_NEAR(m.drift[0].pct.mean, 2.5, 0.01);
    EXPECT_NEAR(m.drift[1].m.mean, 1.25, tol);
    EXPECT_NEAR(m.drift[1].h_m.mean, 1.0, tol);
    EXPECT_NEAR(m.drift[1].h_pct.max, 2.0, 0.01);
    // APE = 0.025 s at s = 0, 0.25, ..., 300
    EXPECT_NEAR(m.ape.mean, 3.75, tol);
    EXPECT_NEAR(m.ape.median, 3.75, tol);
    EXPECT_NEAR(m.ape.max, 7.5, tol);
    EXPECT_NEAR(m.ape.min, 0.0, tol);
    EXPECT_NEAR(m.ape.rmse, 0.025 * std::sqrt(30012.5), tol);
    EXPECT_NEAR(m.ape.std, 0.025 * std::sqrt(7512.5), tol);
    EXPECT_NEAR(m.ape_h.max, 6.0, tol);
    // RPE: 300 pairs 1 s apart, 30 pairs 10 m apart
    EXPECT_EQ(m.rpe_time.count, 300u);
    EXPECT_NEAR(m.rpe_time.rmse, 0.025, tol);
    EXPECT_NEAR(m.rpe_time.max, 0.025, tol);
    EXPECT_EQ(m.rpe_distance.count, 30u);
    EXPECT_NEAR(m.rpe_distance.mean, 0.25, tol);
    EXPECT_NEAR(m.drift_from_start_final_m, 7.5, tol);
    EXPECT_NEAR(m.truth_distance_m, 300.0, 1e-3);
  }
  {
    const MethodResult& m = ev.methods[2];  // a constant 1 m offset: APE 1 m, no drift
    EXPECT_NEAR(m.ape.rmse, 1.0, tol);
    EXPECT_NEAR(m.ape.mean, 1.0, tol);
    EXPECT_NEAR(m.ape.median, 1.0, tol);
    EXPECT_NEAR(m.ape.min, 1.0, tol);
    EXPECT_NEAR(m.ape.max, 1.0, tol);
    EXPECT_NEAR(m.ape.std, 0.0, tol);
    EXPECT_LT(m.drift[0].m.max, tol);
    EXPECT_LT(m.rpe_distance.max, tol);
    EXPECT_LT(m.drift_from_start_max_m, tol);
  }

  // other segment settings: spacing 20, L 50 and 250 ("250 m runs")
  EvaluateOptions o;
  o.segment_lengths_m = {50, 250};
  o.segment_spacing_m = 20;
  const Evaluation ev2 = Evaluate(truth, {ReadEstimateFolder(bias)}, o);
  const MethodResult& m = Only(ev2);
  EXPECT_EQ(m.drift[0].m.count, 13u);  // starts 0, 20, ..., 240; 260 + 50 > 300
  EXPECT_EQ(m.drift[1].m.count, 3u);   // starts 0, 20, 40
  EXPECT_NEAR(m.drift[1].m.mean, 0.025 * 250, tol);
  EXPECT_NEAR(m.drift[1].pct.median, 2.5, 0.01);
}

TEST_F(EvaluateTest, RotationIsRecoveredByAlign) {
  const std::string ds = WriteDataset("ds", LPath, LYaw, 300.0);
  const double th = gnss::DegToRad(10.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(th, Vector3d::UnitZ()).toRotationMatrix();
  const Vector3d r(3.0, -2.0, 0.5);
  const std::string rot = WriteEstimate("rot", "vo", Seconds(0, 300), [&](double s) { return Vector3d(R * LPath(s) + r); });
  const Truth truth = LoadTruth(ds);

  // unaligned: the rotation about the start grows with the distance from it
  const MethodResult plain = Only(Evaluate(truth, {ReadEstimateFolder(rot)}, EvaluateOptions()));
  const double far = 2 * LPath(300).norm() * std::sin(th / 2);
  const Vector3d err_end = R * LPath(300) + r - LPath(300);
  EXPECT_NEAR(plain.ape.max, err_end.norm(), 2e-3);
  EXPECT_NEAR((plain.match.samples[0].est - plain.match.samples[0].truth).norm(), r.norm(), 2e-3);
  EXPECT_NEAR((R * LPath(300) - LPath(300)).norm(), far, 1e-9);
  // a 25 m segment east has drift 2 sin(th/2) 25
  EXPECT_NEAR(plain.segments[0].error_m, 2 * std::sin(th / 2) * 25, 2e-3);

  EvaluateOptions o;
  o.align = true;
  const MethodResult al = Only(Evaluate(truth, {ReadEstimateFolder(rot)}, o));
  ASSERT_TRUE(al.aligned);
  EXPECT_LT(al.ape.max, 2e-3);
  EXPECT_LT(al.drift[1].m.max, 2e-3);
  EXPECT_LT((al.alignment.C - R.transpose()).norm(), 1e-5);
  EXPECT_LT((al.alignment.r + R.transpose() * r).norm(), 1e-3);
}

TEST_F(EvaluateTest, GapsAndTimeOffsetsAreInterpolated) {
  // a straight path east at 1 m/s; the estimate's epochs are 0.3 s late and
  // miss 100..104 s (a 6 s gap)
  auto east = [](double s) { return Vector3d(s, 0, 0); };
  const std::string ds = WriteDataset("ds", east, [](double) { return 0.0; }, 200.0);
  std::vector<double> t;
  for (double s : Seconds(0.3, 199.3))
    if (!(s > 99.5 && s < 105)) t.push_back(s);
  const std::string est = WriteEstimate("est", "tdcp", t, east);
  const MethodResult m = Only(Evaluate(LoadTruth(ds), {ReadEstimateFolder(est)}, EvaluateOptions()));
  // truth at 4 Hz: 0, 0.25 before the first epoch, 199.5 .. 200 after the last;
  // 99.5 .. 105.25 (exclusive of the epochs 99.3 and 105.3) in the gap
  EXPECT_EQ(m.match.outside_span, 2u + 3u);
  EXPECT_EQ(m.match.in_gap, 24u);
  EXPECT_LT(m.ape.max, 2e-3);  // linear motion interpolates exactly
  bool flagged = false;
  for (const auto& s : m.segments) flagged = flagged || s.spans_gap;
  EXPECT_TRUE(flagged);
}

// A vehicle on a circle of radius 20 m at 5 m/s, heading along it, from the
// origin heading east: a constant body velocity [5, 0, 0, 0, 0, 0.25].
constexpr double kCircleR = 20.0, kCircleV = 5.0;
Eigen::Matrix4d CircleTgv(double s) {
  const double yaw = kCircleV / kCircleR * s;
  return MakeTransform(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix(),
                       Vector3d(kCircleR * std::sin(yaw), kCircleR * (1.0 - std::cos(yaw)), 0.0));
}
Vector3d CircleAntenna(double s) {
  const Eigen::Matrix4d T = CircleTgv(s);
  return T.topLeftCorner<3, 3>() * kLever + T.topRightCorner<3, 1>();
}
Eigen::Matrix<double, 6, 1> CircleVelocity(double) {
  return (Eigen::Matrix<double, 6, 1>() << kCircleV, 0, 0, 0, 0, kCircleV / kCircleR).finished();
}

TEST_F(EvaluateTest, StatesCsvInterpolatesAlongTheContinuousTimeTrajectory) {
  const std::string ds = WriteDataset("ds", CircleAntenna, [](double s) { return kCircleV / kCircleR * s; }, 60.0);
  const std::string wnoa = WriteStatesEstimate("wnoa", Seconds(0, 60), CircleTgv, CircleVelocity);
  // the same folder without states.csv: linear
  const std::string linear = WriteStatesEstimate("linear", Seconds(0, 60), CircleTgv, CircleVelocity);
  fs::remove(linear + "/states.csv");
  const EstimateFolder f = ReadEstimateFolder(wnoa);
  ASSERT_TRUE(f.has_states);
  ASSERT_EQ(f.states.size(), 61u);
  EXPECT_FALSE(ReadEstimateFolder(linear).has_states);
  const Evaluation ev = Evaluate(LoadTruth(ds), {f, ReadEstimateFolder(linear)}, EvaluateOptions());
  const MethodResult &w = ev.methods.at(0), &l = ev.methods.at(1);
  EXPECT_EQ(w.interpolation, "wnoa");
  EXPECT_EQ(l.interpolation, "linear");
  EXPECT_EQ(w.match.samples.size(), 241u);
  // a constant body velocity is the WNOA mean: exact up to the files' rounding; the
  // chords of linear interpolation cut the circle by up to R (1 - cos(0.125 rad)) = 0.16 m
  EXPECT_LT(w.ape.max, 1e-3);
  EXPECT_GT(l.ape.max, 0.1);
  EXPECT_GT(l.ape.rmse, 50 * w.ape.rmse);
  // metrics.json says which
  const std::string json = MetricsJson(ev, {}, {});
  const nlohmann::json j = nlohmann::json::parse(json);
  EXPECT_EQ(j["methods"][0]["interpolation"], "wnoa");
  EXPECT_EQ(j["methods"][1]["interpolation"], "linear");
  EXPECT_NE(j["parameters"]["interpolation"].get<std::string>().find("wnoa"), std::string::npos);
}

TEST_F(EvaluateTest, VehicleDriftSeesALeverArmErrorThatTheAntennaDoesNot) {
  // An estimator that believes the antenna at (-0.6, 0, 0.52) instead of (0.6, 0, 0.52) and puts
  // the antenna exactly on the truth: its vehicle origin sits C_gv (1.2, 0, 0) off. On the
  // circle (vehicle radius R, antenna radius r_a = sqrt(R^2 + 0.6^2)) a segment of antenna
  // length L turns the heading by L / r_a, so by hand its vehicle drift is
  // |C(end) d - C(start) d| = 2 |d| sin(L / (2 r_a)), while the antenna drift is zero.
  const std::string ds = WriteDataset("ds", CircleAntenna, [](double s) { return kCircleV / kCircleR * s; }, 60.0);
  const Vector3d wrong(-0.6, 0.0, 0.52), d = kLever - wrong;
  const auto shifted = [&](double s) {
    Eigen::Matrix4d T = CircleTgv(s);
    T.topRightCorner<3, 1>() += T.topLeftCorner<3, 3>() * d;
    return T;
  };
  // the shifted origin's body velocity: nu + omega x d
  const auto shifted_w = [&](double s) {
    Eigen::Matrix<double, 6, 1> w = CircleVelocity(s);
    w.head<3>() += w.tail<3>().cross(d);
    return w;
  };
  const std::string exact = WriteStatesEstimate("exact", Seconds(0, 60), CircleTgv, CircleVelocity);
  const std::string bug = WriteStatesEstimate("bug", Seconds(0, 60), shifted, shifted_w, wrong);
  const Evaluation ev = Evaluate(LoadTruth(ds), {ReadEstimateFolder(exact), ReadEstimateFolder(bug)}, EvaluateOptions());
  const MethodResult &e = ev.methods.at(0), &b = ev.methods.at(1);
  const double r_a = std::hypot(kCircleR, kLever.x());
  ASSERT_FALSE(b.drift.empty());
  ASSERT_EQ(b.vehicle_drift.size(), b.drift.size());
  for (size_t i = 0; i < b.drift.size(); ++i) {
    const double L = b.drift[i].length_m;
    EXPECT_LT(e.drift[i].m.max, 2e-3) << L;          // the exact estimate, at the antenna
    EXPECT_LT(e.vehicle_drift[i].m.max, 2e-3) << L;  // and at the vehicle
    EXPECT_LT(b.drift[i].m.max, 2e-3) << L;          // the lever-arm bug is invisible at the antenna
    EXPECT_NEAR(b.vehicle_drift[i].m.mean, 2.0 * d.norm() * std::sin(L / (2.0 * r_a)), 0.02) << L;
  }
  const nlohmann::json j = nlohmann::json::parse(MetricsJson(ev, {}, {}));
  EXPECT_TRUE(j["methods"][1].contains("vehicle_drift"));
}

TEST_F(EvaluateTest, StatesCsvMustMatchTheOtherFiles) {
  const std::string dir = WriteStatesEstimate("e", Seconds(0, 5), CircleTgv, CircleVelocity);
  const std::string states = dir + "/states.csv", tum = dir + "/trajectory.tum", sol = dir + "/solution.json";
  const std::string good_states = ReadFileOrThrow(states), good_tum = ReadFileOrThrow(tum),
                    good_sol = ReadFileOrThrow(sol);
  EXPECT_EQ(ReadEstimateFolder(dir).states.size(), 6u);
  // a row fewer
  Write("e/states.csv", good_states.substr(0, good_states.rfind('\n', good_states.size() - 2) + 1));
  ExpectInputError([&] { ReadEstimateFolder(dir); }, states + ":", {"5 rows", "6 poses", "6 epochs"});
  // a time off by a second
  std::string shifted = good_states;
  shifted.replace(shifted.find(",223202.000000,"), 15, ",223202.500000,");
  Write("e/states.csv", shifted);
  ExpectInputError([&] { ReadEstimateFolder(dir); }, states + ":4:", {"antenna_ecef.csv epoch 3"});
  Write("e/states.csv", good_states);
  // a pose that does not carry the antenna of antenna_ecef.csv
  std::string moved = good_tum;
  const size_t line3 = moved.find('\n', moved.find('\n', moved.find('\n') + 1) + 1) + 1;  // the third pose
  const size_t tx = moved.find(' ', line3) + 1;
  moved[tx] = moved[tx] == '1' ? '2' : '1';  // a metre or more along x
  Write("e/trajectory.tum", moved);
  ExpectInputError([&] { ReadEstimateFolder(dir); }, tum + ":4:", {"from antenna_ecef.csv epoch 3"});
  Write("e/trajectory.tum", good_tum);
  // solution.json without the frame
  Write("e/solution.json", "{\"method\": \"tdcp\"}\n");
  ExpectInputError([&] { ReadEstimateFolder(dir); }, sol + ":", {"enu_origin", "lever_arm_r_rv_inv_m"});
  Write("e/solution.json", good_sol);
  // states.csv without trajectory.tum
  fs::remove(tum);
  ExpectInputError([&] { ReadEstimateFolder(dir); }, states + ":", {"trajectory.tum"});
}

TEST_F(EvaluateTest, StaticTruthScoresTheDisplacement) {
  const std::string point = Write("rover_position.txt", "35.13469901 136.97757549 104.8626\n");
  const Truth truth = LoadTruth(point);
  ASSERT_EQ(truth.format, TruthFormat::kStaticPoint);
  ASSERT_TRUE(truth.is_static());
  const gnss::LocalFrame at(gnss::Geodetic{gnss::DegToRad(35.13469901), gnss::DegToRad(136.97757549), 104.8626});
  EXPECT_LT((truth.antenna[0].r - at.r_origin_ecef()).norm(), 1e-6);
  // the estimate starts 0.5 m east of the point and creeps east 1 mm per epoch
  const std::string est =
      WriteEstimate("est", "tdcp", Seconds(0, 10), [](double s) { return Vector3d(0.5 + 0.001 * s, 0, 0); }, true, at);
  const Evaluation ev = Evaluate(truth, {ReadEstimateFolder(est)}, EvaluateOptions());
  const MethodResult& m = Only(ev);
  EXPECT_EQ(m.match.samples.size(), 11u);
  EXPECT_NEAR(m.static_final_m, 0.010, 2e-4);
  EXPECT_NEAR(m.static_max_m, 0.010, 2e-4);
  EXPECT_NEAR(m.static_rms_m, 0.001 * std::sqrt(35.0), 2e-4);
  EXPECT_NEAR(m.static_final_h_m, 0.010, 2e-4);
  EXPECT_NEAR(m.ape.mean, 0.505, 2e-4);
  EXPECT_NEAR(m.ape.max, 0.510, 2e-4);
  EXPECT_EQ(m.rpe_time.count, 10u);
  EXPECT_NEAR(m.rpe_time.mean, 0.001, 2e-4);
  EXPECT_TRUE(m.segments.empty());
  EXPECT_EQ(m.rpe_distance.count, 0u);

  // align is not defined for a point
  EvaluateOptions o;
  o.align = true;
  ExpectInputError([&] { Evaluate(truth, {ReadEstimateFolder(est)}, o); }, "--align", {"static point"});

  // the output: metrics.json with the static block, no segment plot
  WriteEvaluation(Path("out"), ev);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(Path("out/metrics.json")));
  EXPECT_EQ(j["inputs"]["truth"]["format"], "static_point");
  EXPECT_NEAR(j["methods"][0]["static"]["displacement_from_first_epoch_m"]["final"].get<double>(), 0.01, 2e-4);
  EXPECT_TRUE(j["methods"][0]["rpe_m"]["by_distance"]["mean"].is_null());
  EXPECT_TRUE(fs::exists(Path("out/overhead.png")));
  EXPECT_TRUE(fs::exists(Path("out/error_vs_distance.png")));
  EXPECT_TRUE(fs::exists(Path("out/satellites.png")));
  EXPECT_FALSE(fs::exists(Path("out/segment_drift.png")));
}

TEST_F(EvaluateTest, UrbanNavTruthWithAnOffsetClock) {
  // 1 Hz truth at whole seconds; the estimate at .997 s, as a u-blox logs
  const gnss::LocalFrame hk(gnss::Geodetic{gnss::DegToRad(22.30115538), gnss::DegToRad(114.17900033), 6.6});
  std::string csv;
  char buf[256];
  for (int k = 0; k <= 120; ++k) {
    const gnss::Geodetic g = gnss::EcefToGeodetic(hk.EcefFromEnu(Vector3d(0.8 * k, 0.6 * k, 0)));
    std::snprintf(buf, sizeof(buf), "2051,%d,%.10f,%.10f,%.6f\n", 46701 + k, gnss::RadToDeg(g.lat_rad),
                  gnss::RadToDeg(g.lon_rad), g.h_m);
    csv += buf;
  }
  const std::string gt = Write("groundTruth_TST.csv", csv);
  const Truth truth = LoadTruth(gt);
  ASSERT_EQ(truth.format, TruthFormat::kUrbanNav);
  ASSERT_EQ(truth.antenna.size(), 121u);
  EXPECT_DOUBLE_EQ(truth.antenna[3].t_s, 2051 * 604800.0 + 46704);

  // estimate times relative to kT0 would not overlap: write them by hand
  std::string est = "gps_week,tow_s,x_m,y_m,z_m\n";
  for (int k = -1; k <= 119; ++k) {
    const double s = k + 0.997;
    const Vector3d r = hk.EcefFromEnu(Vector3d(0.8 * s, 0.6 * s, 0) + Vector3d(0, 0, 2.0));
    std::snprintf(buf, sizeof(buf), "2051,%.3f,%.4f,%.4f,%.4f\n", 46701 + s, r.x(), r.y(), r.z());
    est += buf;
  }
  Write("est/antenna_ecef.csv", est);
  Write("est/solution.json", "{\"method\": \"spp\"}");
  const MethodResult m = Only(Evaluate(truth, {ReadEstimateFolder(Path("est"))}, EvaluateOptions()));
  EXPECT_EQ(m.match.samples.size(), 120u);  // 46701 .. 46820; 46821 is after the last epoch
  EXPECT_EQ(m.match.outside_span, 1u);
  EXPECT_FALSE(m.has_trajectory_tum);
  EXPECT_NEAR(m.ape.mean, 2.0, 2e-3);  // 2 m up
  EXPECT_NEAR(m.ape_h.max, 0.0, 2e-3);
  EXPECT_EQ(m.drift[0].m.count, 4u);   // 0, 25, 50, 75 m of 119 m
  EXPECT_LT(m.drift[0].m.max, 2e-3);
  // --lever-arm: the antenna 2 m above the truth point, where the estimate is; then 1 m ahead
  // along the track (east-north-east, 0.8 : 0.6)
  auto ape = [&](const std::string& arm, const char* key) {
    RunEvaluateCommand({"--estimate", Path("est"), "--truth", gt, "--lever-arm", arm, "--out", Path("lev"), "--quiet"});
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(Path("lev/metrics.json")));
    EXPECT_EQ(j["inputs"]["truth"]["lever_arm_r_rv_inv_m"].size(), 3u);
    return j["methods"][0][key]["mean"].get<double>();
  };
  EXPECT_NEAR(ape("0,0,2", "ape_m"), 0.0, 2e-3);
  EXPECT_NEAR(ape("1,0,2", "ape_horizontal_m"), 1.0, 2e-3);
}

TEST_F(EvaluateTest, MetricsJsonAndPlotsThroughTheCommand) {
  const std::string ds = WriteDataset("ds", LPath, LYaw, 300.0);
  const Vector3d b(0.012, 0.016, 0.015);
  WriteEstimate("tdcp", "tdcp", Seconds(0, 300), [&](double s) { return Vector3d(LPath(s) + 0.2 * b * s); }, true);
  WriteEstimate("doppler", "doppler", Seconds(0, 300), [&](double s) { return Vector3d(LPath(s) + b * s); });
  EXPECT_EQ(RunEvaluateCommand({"--help"}), 0);
  ASSERT_EQ(RunEvaluateCommand({"--estimate", Path("tdcp"), "--estimate", Path("doppler"), "--truth", ds, "--out",
                                Path("out"), "--segments", "25,50,250", "--spacing", "25", "--quiet"}),
            0);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(Path("out/metrics.json")));
  for (const char* k : {"tool", "inputs", "enu_origin", "parameters", "notes", "methods", "plots"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["inputs"]["truth"]["path"], ds);
  EXPECT_EQ(j["inputs"]["truth"]["format"], "dataset");
  EXPECT_EQ(j["inputs"]["estimates"].size(), 2u);
  EXPECT_NEAR(j["enu_origin"]["lat_deg"].get<double>(), 43.782, 1e-6);
  EXPECT_EQ(j["parameters"]["segment_lengths_m"], nlohmann::json::array({25.0, 50.0, 250.0}));
  EXPECT_EQ(j["parameters"]["segment_spacing_m"], 25.0);
  EXPECT_EQ(j["parameters"]["align"], false);
  ASSERT_EQ(j["methods"].size(), 2u);
  const auto& d = j["methods"][1];
  EXPECT_EQ(d["method"], "doppler");
  for (const char* k : {"matching", "alignment", "ape_m", "ape_horizontal_m", "rpe_m", "drift", "drift_from_start_m"})
    EXPECT_TRUE(d.contains(k)) << k;
  for (const char* k : {"count", "rmse", "mean", "median", "std", "min", "max"}) EXPECT_TRUE(d["ape_m"].contains(k)) << k;
  for (const char* k : {"rmse", "mean", "median", "max"}) {
    EXPECT_TRUE(d["rpe_m"]["by_time"].contains(k)) << k;
    EXPECT_TRUE(d["rpe_m"]["by_distance"].contains(k)) << k;
  }
  const auto& pl = d["drift"]["per_length"];
  ASSERT_EQ(pl.size(), 3u);
  EXPECT_EQ(pl[0]["length_m"], 25.0);
  EXPECT_EQ(pl[0]["count"], 12);
  EXPECT_NEAR(pl[0]["mean_m"].get<double>(), 0.625, 2e-3);
  EXPECT_NEAR(pl[0]["median_pct"].get<double>(), 2.5, 0.01);
  EXPECT_NEAR(pl[0]["max_m"].get<double>(), 0.625, 2e-3);
  EXPECT_NEAR(pl[0]["horizontal"]["mean_pct"].get<double>(), 2.0, 0.01);
  EXPECT_EQ(pl[2]["count"], 3);  // 250 m from 0, 25, 50
  EXPECT_EQ(d["drift"]["segments"].size(), 12u + 11u + 3u);
  for (const char* k : {"start_t_s", "start_distance_m", "length_m", "error_m", "error_pct", "error_horizontal_m"})
    EXPECT_TRUE(d["drift"]["segments"][0].contains(k)) << k;
  EXPECT_TRUE(j["methods"][0]["satellites"].is_object());
  EXPECT_TRUE(d["satellites"].is_null());

  // the plots: readable PNGs; satellites.png because tdcp has satellites.csv
  for (const char* name : {"overhead.png", "error_vs_distance.png", "segment_drift.png", "satellites.png"}) {
    const cv::Mat img = cv::imread(Path(std::string("out/") + name));
    EXPECT_FALSE(img.empty()) << name;
  }
  EXPECT_EQ(j["plots"]["written"].size(), 4u);

  // without satellites.csv the plot is skipped, a stale one removed, and metrics.json says why
  ASSERT_EQ(RunEvaluateCommand({"--estimate", Path("doppler"), "--truth", ds, "--out", Path("out"), "--quiet"}), 0);
  EXPECT_FALSE(fs::exists(Path("out/satellites.png")));
  const nlohmann::json j2 = nlohmann::json::parse(std::ifstream(Path("out/metrics.json")));
  ASSERT_EQ(j2["plots"]["notes"].size(), 1u);
  EXPECT_NE(j2["plots"]["notes"][0].get<std::string>().find("satellites.csv"), std::string::npos);

  // the same method twice gets distinct labels
  const Evaluation ev = Evaluate(LoadTruth(ds), {ReadEstimateFolder(Path("tdcp")), ReadEstimateFolder(Path("tdcp"))},
                                 EvaluateOptions());
  EXPECT_NE(ev.methods[0].label, ev.methods[1].label);

  // deterministic output
  RunEvaluateCommand({"--estimate", Path("doppler"), "--truth", ds, "--out", Path("out2"), "--quiet"});
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_EQ(bytes(Path("out/overhead.png")), bytes(Path("out2/overhead.png")));
  EXPECT_EQ(bytes(Path("out/segment_drift.png")), bytes(Path("out2/segment_drift.png")));
}

TEST_F(EvaluateTest, BadArgumentsAndNoPartialOutput) {
  const std::string ds = WriteDataset("ds", LPath, LYaw, 60.0);
  WriteEstimate("est", "tdcp", Seconds(0, 60), LPath);
  const std::string out = Path("out");
  ExpectInputError([&] { RunEvaluateCommand({"--truth", ds, "--out", out}); }, "gvo evaluate", {"--estimate"});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--out", out}); }, "gvo evaluate", {"--truth"});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds}); }, "gvo evaluate", {"--out"});
  ExpectInputError([&] { RunEvaluateCommand({"--bogus"}); }, "--bogus", {"unknown"});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate"}); }, "--estimate", {"expected a value"});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds, "--out", out, "--segments", "25,x"}); },
                   "--segments", {"number"});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds, "--out", out, "--spacing", "0"}); },
                   "gvo evaluate: --spacing: value 0 is out of range [0.1, 1e6]", {});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds, "--out", out, "--segments", "-5"}); },
                   "gvo evaluate: --segments: value -5 is out of range (0, 1e6]", {});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds, "--out", out, "--segments", "25,25"}); },
                   "gvo evaluate: --segments: a length is given twice", {});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds, "--out", out, "--lever-arm", "1,2"}); },
                   "--lever-arm", {"X,Y,Z"});
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds, "--out", out, "--lever-arm", "1,0,0"}); },
                   "--lever-arm", {"applies to an UrbanNav truth", "dataset"});
  // an estimate that does not overlap the truth in time
  Write("late/antenna_ecef.csv", "gps_week,tow_s,x_m,y_m,z_m\n2134,300000,843230,-4534643,4390739\n");
  Write("late/solution.json", "{\"method\":\"x\"}");
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("late"), "--truth", ds, "--out", out}); },
                   Path("late") + "/antenna_ecef.csv", {"no epoch in common"});
  // a bad second estimate: nothing written at all
  Write("bad/antenna_ecef.csv", "gps_week,tow_s,x_m,y_m,z_m\n2134,223200,1,2\n");
  Write("bad/solution.json", "{\"method\":\"x\"}");
  ExpectInputError(
      [&] { RunEvaluateCommand({"--estimate", Path("est"), "--estimate", Path("bad"), "--truth", ds, "--out", out}); },
      Path("bad/antenna_ecef.csv") + ":2:", {"gps_week,tow_s,x_m,y_m,z_m"});
  EXPECT_FALSE(fs::exists(out));
  // --out naming a file
  const std::string file = Write("afile", "x");
  ExpectInputError([&] { RunEvaluateCommand({"--estimate", Path("est"), "--truth", ds, "--out", file, "--quiet"}); },
                   file, {"not a folder"});
}

// ---------------------------------------------------------------- malformed inputs

TEST_F(EvaluateTest, MalformedEstimateFilesNameFileAndLine) {
  const std::string csv = "antenna_ecef.csv";
  auto antenna = [&](const std::string& text) { return Write("e/" + csv, text); };
  std::string p = antenna("gps_week,tow,x,y,z\n");
  ExpectInputError([&] { ReadAntennaEcefCsv(p); }, p + ":1:", {"gps_week,tow_s,x_m,y_m,z_m"});
  p = antenna("gps_week,tow_s,x_m,y_m,z_m\n2134,1,1,2,3\n2134,2,1,2,nan\n");
  ExpectInputError([&] { ReadAntennaEcefCsv(p); }, p + ":3:", {"expected 'gps_week,tow_s,x_m,y_m,z_m'"});
  p = antenna("gps_week,tow_s,x_m,y_m,z_m\n2134,604800,1,2,3\n");
  ExpectInputError([&] { ReadAntennaEcefCsv(p); }, p + ":2:", {"604800"});
  p = antenna("# comment\ngps_week,tow_s,x_m,y_m,z_m\n2134,2,1,2,3\n\n2134,1,1,2,3\n");
  ExpectInputError([&] { ReadAntennaEcefCsv(p); }, p + ":5:", {"increase"});
  p = antenna("gps_week,tow_s,x_m,y_m,z_m\n");
  ExpectInputError([&] { ReadAntennaEcefCsv(p); }, p + ":", {"no epochs"});
  p = antenna("# comment\r\ngps_week,tow_s,x_m,y_m,z_m\r\n2134, 1.5 ,1,2,3\r\n");
  EXPECT_EQ(ReadAntennaEcefCsv(p).size(), 1u);  // CRLF, comments and spaces are fine

  p = Write("e/solution.json", "{\"method\": 3}");
  ExpectInputError([&] { ReadSolutionMethod(p); }, p + ":", {"\"method\""});
  p = Write("e/solution.json", "{\n  \"method\": \"tdcp\",\n  oops\n}");
  ExpectInputError([&] { ReadSolutionMethod(p); }, p + ":3:", {"JSON"});
  p = Write("e/trajectory.tum", "# t x y z qx qy qz qw\n1 2 3 4 0 0 0 1\n2 2 3 4 0 0 0\n");
  ExpectInputError([&] { ReadTumPositions(p); }, p + ":3:", {"t tx ty tz qx qy qz qw"});
  p = Write("e/trajectory.tum", "1 2 3 4 0 0 0 2\n");
  ExpectInputError([&] { ReadTumPositions(p); }, p + ":1:", {"unit quaternion"});
  p = Write("e/satellites.csv", "gps_week,tow_s,satellites\n2134,1,7\n2134,2,-1\n");
  ExpectInputError([&] { ReadSatellitesCsv(p); }, p + ":3:", {"satellites"});
  const std::string states_header = "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z\n";
  p = Write("e/states.csv", "gps_week,tow_s,nu,omega\n");
  ExpectInputError([&] { ReadStatesCsv(p); }, p + ":1:", {"gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z"});
  p = Write("e/states.csv", states_header + "2134,1,1,0,0,0,0,0.1\n2134,2,1,0,0,0,0\n");
  ExpectInputError([&] { ReadStatesCsv(p); }, p + ":3:", {"expected 'gps_week,tow_s,nu_x", "rad/s"});
  p = Write("e/states.csv", states_header + "2134,1,1,0,0,0,0,inf\n");
  ExpectInputError([&] { ReadStatesCsv(p); }, p + ":2:", {"body velocity"});
  p = Write("e/states.csv", states_header + "2134,1,2e4,0,0,0,0,0\n");
  ExpectInputError([&] { ReadStatesCsv(p); }, p + ":2:", {"1e4"});
  p = Write("e/states.csv", states_header + "2134,2,1,0,0,0,0,0\n2134,2,1,0,0,0,0,0\n");
  ExpectInputError([&] { ReadStatesCsv(p); }, p + ":3:", {"increase"});
  p = Write("e/states.csv", states_header);
  ExpectInputError([&] { ReadStatesCsv(p); }, p + ":", {"no epochs"});
  p = Write("e/states.csv", "# velocities\r\n" + states_header + "2134, 1.5 ,1,-0.1,0,0,0,0.25\r\n");
  ASSERT_EQ(ReadStatesCsv(p).size(), 1u);
  EXPECT_DOUBLE_EQ(ReadStatesCsv(p)[0].w[5], 0.25);

  // a folder without the files names what is missing
  fs::create_directories(Path("empty"));
  ExpectInputError([&] { ReadEstimateFolder(Path("empty")); }, Path("empty/antenna_ecef.csv"), {"no such file"});
  ExpectInputError([&] { ReadEstimateFolder(Path("nope")); }, Path("nope"), {"not a folder"});
}

TEST_F(EvaluateTest, MalformedTruthFilesNameFileAndLine) {
  // UrbanNav
  std::string p = Write("gt.csv", "2051,46701,22.3,114.1,6.5\n2051,46702,22.3,114.1\n");
  ExpectInputError([&] { LoadTruth(p); }, p + ":2:", {"gps_week,tow_s,lat_deg,lon_deg,h_m"});
  p = Write("gt.csv", "2051,46701,22.3,114.1,6.5\n2051,46701,22.3,114.1,6.5\n");
  ExpectInputError([&] { LoadTruth(p); }, p + ":2:", {"increase"});
  p = Write("gt.csv", "2051,46701,95.0,114.1,6.5\n");
  ExpectInputError([&] { LoadTruth(p); }, p + ":1:", {"latitude"});
  p = Write("gt.csv", "week,tow,lat,lon,h\n2051,46701,22.3,114.1,6.5\n");
  ExpectInputError([&] { LoadTruth(p); }, p + ":1:", {"UrbanNav"});
  // static point
  p = Write("pos.txt", "35.1 136.9\n");
  ExpectInputError([&] { LoadTruth(p); }, p + ":1:", {"unrecognised", "lat_deg lon_deg h_m"});
  p = Write("pos.txt", "35.1 136.9 104.8\n35.1 136.9 104.8\n");
  ExpectInputError([&] { LoadTruth(p); }, p + ":2:", {"single line"});
  p = Write("pos.txt", "35.1 abc 104.8");
  ExpectInputError([&] { LoadTruth(p); }, p + ":1:", {"lat_deg lon_deg h_m"});
  EXPECT_EQ(LoadTruth(Write("pos.txt", "35.134707705 136.977577939 104.853")).format,
            TruthFormat::kStaticPoint);  // no trailing newline, like base_position.txt
  // neither
  p = Write("junk.txt", "\n\nhello there\n");
  ExpectInputError([&] { LoadTruth(p); }, p + ":3:", {"unrecognised", "DATASET"});
  p = Write("empty.txt", "");
  ExpectInputError([&] { LoadTruth(p); }, p + ":", {"empty"});
  ExpectInputError([&] { LoadTruth(Path("missing")); }, Path("missing"), {"no such file"});

  // DATASET: lever arm and truth.csv problems
  const std::string ds = WriteDataset("ds", LPath, LYaw, 10.0);
  Write("ds/meta.yaml", "scenario:\n  name: x\n");
  ExpectInputError([&] { LoadTruth(ds); }, Path("ds/meta.yaml"), {"lever_arms"});
  Write("ds/meta.yaml", "lever_arms:\n  other: 1\n");
  ExpectInputError([&] { LoadTruth(ds); }, Path("ds/meta.yaml"), {"r_rv_inv_m"});
  Write("ds/meta.yaml", "lever_arms:\n  r_rv_inv_m: [0.6, 0]\n");
  ExpectInputError([&] { LoadTruth(ds); }, Path("ds/meta.yaml") + ":2:", {"r_rv_inv_m", "3 numbers"});
  Write("ds/meta.yaml", "lever_arms: [\n");
  ExpectInputError([&] { LoadTruth(ds); }, Path("ds/meta.yaml") + ":", {"YAML"});
  fs::remove(Path("ds/meta.yaml"));
  ExpectInputError([&] { LoadTruth(ds); }, Path("ds/meta.yaml"), {"no such file"});
  Write("ds/meta.yaml", "lever_arms:\n  r_rv_inv_m: [0.6, 0, 0.52]\n");
  EXPECT_EQ(LoadTruth(ds).antenna.size(), 41u);
  EXPECT_EQ(LoadTruth(Path("ds/truth.csv")).format, TruthFormat::kDataset);  // the file itself
  Write("ds/truth.csv", "gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw\n2134,1,1,2,3,0,0,0,1\n2134,2,1,2\n");
  ExpectInputError([&] { LoadTruth(ds); }, Path("ds/truth.csv") + ":3:", {"9 comma-separated"});
  fs::remove(Path("ds/truth.csv"));
  ExpectInputError([&] { LoadTruth(ds); }, ds, {"without truth.csv"});
}

}  // namespace
}  // namespace gvo::tools
