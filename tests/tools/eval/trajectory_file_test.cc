// tools/eval/trajectory_file.h: the trajectory files of other estimators (TUM, KITTI, RTKLIB .pos,
// ECEF CSV), their detection, their frames and points, and their errors.
#include "tools/eval/trajectory_file.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sensors/common/error.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/expect_input_error.h"
#include "tests/tools/eval/eval_fixture.h"
#include "tools/cli/commands.h"
#include "tools/eval/evaluate.h"

namespace gvo::tools {
namespace {

using Eigen::Vector3d;
using namespace eval_testing;  // NOLINT: the synthetic world (eval_fixture.h)

// A 60 m path: 40 m east, then 20 m north, at 1 m/s.
Vector3d Path60(double s) { return s <= 40.0 ? Vector3d(s, 0, 0) : Vector3d(40, s - 40.0, 0); }
double Yaw60(double s) { return s < 40.0 ? 0.0 : M_PI / 2; }

// rnx2rtkp 2.4.3 b34 (Debian's rtklib) on one simulated epoch, printed in three layouts: its own
// conversions of one single-point solution to latitude/longitude and to ECEF, and of GPST to UTC
// (GPS - UTC = 18 s since 2017-01-01, IERS Bulletin C 52). A reader that converts any of them
// differently from RTKLIB disagrees with the others.
const char* const kPosLlhGpst =
    "% program   : rnx2rtkp ver.2.4.3 b34\n"
    "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n"
    "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  "
    "sdun(m) age(s)  ratio\n"
    "2134 223200.000   43.782020219  -79.465986404   159.7103   5   6   7.9010   6.1152  14.7234  -3.6467   2.6283  "
    "-8.4781   0.00    0.0\n";
const char* const kPosEcefCalendar =
    "% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n"
    "%  GPST                      x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  "
    "sdyz(m)  sdzx(m) age(s)  ratio\n"
    "2020/12/01 14:00:00.000    843232.1677  -4534648.3755   4390747.9208   5   6   6.9586  14.2712   8.0317  -6.7163  "
    "-8.5840   2.9661   0.00    0.0\n";
const char* const kPosDmsUtc =
    "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n"
    "%  UTC             latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  "
    "sdeu(m)  sdue(m) age(s)  ratio\n"
    "2134 223182.000   43 46 55.27279  -79 27 57.55105   159.7103   5   6   7.9010   6.1152  14.7234  -3.6467   2.6283  "
    "-8.4781   0.00    0.0\n";

class TrajectoryFileTest : public EvalTest {
 protected:
  // A TUM file of the truth's vehicle poses on Path60 (yaw Yaw60, antenna at kLever), in the ENU
  // frame of kFrame, every second; `comment` goes first.
  std::string WriteTum(const std::string& name, const std::string& comment, const Vector3d& offset_g = Vector3d::Zero()) {
    std::string text = comment + "# t tx ty tz qx qy qz qw\n";
    char buf[256];
    for (int s = 0; s <= 60; ++s) {
      const Eigen::Matrix3d C_gv = Eigen::AngleAxisd(Yaw60(s), Vector3d::UnitZ()).toRotationMatrix();
      const Vector3d r = Path60(s) - C_gv * kLever + offset_g;
      const Eigen::Quaterniond q(C_gv);
      std::snprintf(buf, sizeof(buf), "%.6f %.5f %.5f %.5f %.9f %.9f %.9f %.9f\n", kT0 + s, r.x(), r.y(), r.z(), q.x(),
                    q.y(), q.z(), q.w());
      text += buf;
    }
    return Write(name, text);
  }
  // An ECEF CSV of `point(s)` (ENU of kFrame), at the truth's 4 Hz (the vehicle origin jumps at
  // the corner, where the truth turns on the spot).
  std::string WriteEcefCsv(const std::string& name, const std::function<Vector3d(double)>& point) {
    std::string text = "gps_week,tow_s,x_m,y_m,z_m\n";
    char buf[160];
    for (double s = 0.0; s <= 60.0; s += 0.25) {
      const Vector3d r = kFrame.EcefFromEnu(point(s));
      std::snprintf(buf, sizeof(buf), "%d,%.4f,%.4f,%.4f,%.4f\n", kWeek, kTow0 + s, r.x(), r.y(), r.z());
      text += buf;
    }
    return Write(name, text);
  }
  static double WorstDrift(const MethodResult& m) {
    double worst = 0.0;
    for (const auto& d : m.drift) worst = std::max(worst, d.m.max);
    return worst;
  }
};

TEST_F(TrajectoryFileTest, EachFormatIsToldFromItsContent) {
  EXPECT_EQ(DetectTrajectoryFormat(Write("a.pos", kPosLlhGpst)), TrajectoryFormat::kRtklibPos);
  EXPECT_EQ(DetectTrajectoryFormat(Write("a.csv", "\ngps_week,tow_s,x_m,y_m,z_m\n2134,0,1,2,3\n")),
            TrajectoryFormat::kEcefCsv);
  EXPECT_EQ(DetectTrajectoryFormat(Write("a.tum", "# comment\n1 0 0 0 0 0 0 1\n")), TrajectoryFormat::kTum);
  EXPECT_EQ(DetectTrajectoryFormat(Write("a.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n")), TrajectoryFormat::kKitti);
  testing::ExpectInputError([&] { DetectTrajectoryFormat(Write("b.txt", "# x\n1 2 3 4 5\n")); },
                            {"b.txt:2", "5 fields", "--format"});
  testing::ExpectInputError([&] { DetectTrajectoryFormat(Write("c.txt", "# only a comment\n\n")); },
                            {"c.txt", "no data rows"});
  testing::ExpectInputError([&] { ParseTrajectoryFormat("pos", "--format"); }, {"--format", "'pos'", "rtklib_pos"});
  testing::ExpectInputError([&] { ParseTrajectoryPoint("camera", "--point"); }, {"--point", "vehicle or antenna"});
}

TEST_F(TrajectoryFileTest, RtklibLayoutsAndTimeSystemsGiveOnePosition) {
  const std::vector<TimedPoint> a = ReadRtklibPos(Write("llh.pos", kPosLlhGpst));
  const std::vector<TimedPoint> b = ReadRtklibPos(Write("ecef.pos", kPosEcefCalendar));
  const std::vector<TimedPoint> c = ReadRtklibPos(Write("dms.pos", kPosDmsUtc));
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  ASSERT_EQ(c.size(), 1u);
  // 2020/12/01 14:00:00 GPST is week 2134, tow 223200 (rnx2rtkp's own header line says so)
  EXPECT_NEAR(a[0].t_s, kT0, 1e-6);
  EXPECT_NEAR(b[0].t_s, kT0, 1e-6);
  EXPECT_NEAR(c[0].t_s, kT0, 1e-6);  // UTC 223182 + 18 s
  // the printed precision: 1e-9 deg (0.1 mm), 1e-5 arcsec (0.3 mm), 0.1 mm
  EXPECT_LT((a[0].r - b[0].r).norm(), 1e-3);
  EXPECT_LT((c[0].r - b[0].r).norm(), 1e-3);
  // JST is UTC + 9 h
  std::string jst = kPosEcefCalendar;
  jst.replace(jst.find("%  GPST"), 7, "%  JST ");
  jst.replace(jst.find("2020/12/01 14:00:00.000"), 23, "2020/12/01 23:00:00.000");
  EXPECT_NEAR(ReadRtklibPos(Write("jst.pos", jst))[0].t_s, kT0 + 18.0, 1e-6);
}

TEST_F(TrajectoryFileTest, RtklibFilesItCannotScoreAreRefusedByLine) {
  std::string geoid = kPosLlhGpst;
  geoid.replace(geoid.find("WGS84/ellipsoidal"), 17, "WGS84/geodetic");
  testing::ExpectInputError([&] { ReadRtklibPos(Write("g.pos", geoid)); }, {"g.pos:2", "WGS84/geodetic", "ellipsoidal"});
  std::string tokyo = kPosLlhGpst;
  tokyo.replace(tokyo.find("WGS84/ellipsoidal"), 5, "Tokyo");
  testing::ExpectInputError([&] { ReadRtklibPos(Write("k.pos", tokyo)); }, {"k.pos:2", "Tokyo/ellipsoidal"});
  std::string enu = kPosEcefCalendar;
  enu.replace(enu.find("x-ecef(m)"), 9, "e-baseline(m)");
  testing::ExpectInputError([&] { ReadRtklibPos(Write("e.pos", enu)); }, {"e.pos:2", "e-baseline", "relative"});
  testing::ExpectInputError([&] { ReadRtklibPos(Write("n.pos", "% nothing here\n2134 1.0 1 2 3 5 6\n")); },
                            {"n.pos", "no RTKLIB column line"});
  const std::string header(kPosLlhGpst, std::string(kPosLlhGpst).find("2134 "));
  testing::ExpectInputError([&] { ReadRtklibPos(Write("h.pos", header)); }, {"h.pos", "no epochs"});
  testing::ExpectInputError([&] { ReadRtklibPos(Write("q.pos", header + "2134 1.0 43.7 -79.4 150.0 0 6\n")); },
                            {"q.pos:4", "Q (1-6)"});
  testing::ExpectInputError(
      [&] {
        ReadRtklibPos(Write("t.pos", header + "2134 2.0 43.7 -79.4 150.0 5 6\n2134 1.0 43.7 -79.4 150.0 5 6\n"));
      },
      {"t.pos:5", "times must increase"});
  testing::ExpectInputError([&] { ReadRtklibPos(Write("l.pos", header + "2134 1.0 97.0 -79.4 150.0 5 6\n")); },
                            {"l.pos:4", "latitude and longitude in degrees"});
}

// A TUM file of the truth's own vehicle poses scores zero, in the frame its comment names or in
// the truth's meta.yaml frame; with --point antenna its translation is the antenna, 0.79 m from
// the truth's (the lever arm), in the same direction all along the east leg.
TEST_F(TrajectoryFileTest, TumPosesAreTheVehicleInTheirEnuFrame) {
  const Truth truth = LoadTruth(WriteDataset("ds", Path60, Yaw60, 60.0));
  const TrajectoryContext context = ContextOfTruth(truth);
  ASSERT_TRUE(context.enu_origin.has_value());
  const std::string bare = WriteTum("bare.tum", "");
  // the same poses 5 m west of another origin, 5 m east of kFrame's
  gnss::Geodetic east = gnss::EcefToGeodetic(kFrame.EcefFromEnu(Vector3d(5.0, 0.0, 0.0)));
  char comment[200];
  std::snprintf(comment, sizeof(comment), "# g origin: lat_deg %.11f lon_deg %.11f h_m %.6f\n",
                gnss::RadToDeg(east.lat_rad), gnss::RadToDeg(east.lon_rad), east.h_m);
  const std::string shifted = WriteTum("shifted.tum", comment, Vector3d(-5.0, 0.0, 0.0));
  const Evaluation ev = Evaluate(truth,
                                 {ReadTrajectoryFile(bare, TrajectoryFormat::kAuto, TrajectoryPoint::kDefault, context),
                                  ReadTrajectoryFile(shifted, TrajectoryFormat::kTum, TrajectoryPoint::kDefault, context)},
                                 EvaluateOptions());
  ASSERT_EQ(ev.methods.size(), 2u);
  for (const MethodResult& m : ev.methods) {
    EXPECT_EQ(m.format, "tum");
    EXPECT_EQ(m.interpolation, "linear");
    EXPECT_LT(m.ape.rmse, 2e-3) << m.label;
  }
  const EstimateFolder a = ReadTrajectoryFile(bare, TrajectoryFormat::kTum, TrajectoryPoint::kAntenna, context);
  const Evaluation ea = Evaluate(truth, {a}, EvaluateOptions());
  EXPECT_NEAR(ea.methods[0].ape.rmse, kLever.norm(), 0.05);
  // no origin anywhere
  TrajectoryContext none = context;
  none.enu_origin.reset();
  testing::ExpectInputError([&] { ReadTrajectoryFile(bare, TrajectoryFormat::kTum, TrajectoryPoint::kDefault, none); },
                            {"bare.tum", "'# g origin", "DATASET"});
  testing::ExpectInputError(
      [&] {
        ReadTrajectoryFile(Write("vo.tum", "# gvo estimate: vo: vehicle frame v in g, the vehicle frame of the first "
                                           "image (not ENU)\n1 0 0 0 0 0 0 1\n"),
                           TrajectoryFormat::kTum, TrajectoryPoint::kDefault, context);
      },
      {"vo.tum", "not ENU", "--estimate DIR"});
  testing::ExpectInputError(
      [&] {
        ReadTrajectoryFile(Write("bad.tum", "# g origin: lat 1 lon 2\n1 0 0 0 0 0 0 1\n"), TrajectoryFormat::kTum,
                           TrajectoryPoint::kDefault, context);
      },
      {"bad.tum", "expected '# g origin: lat_deg A lon_deg B h_m C'"});
}

// Positions of the vehicle origin, read with --point vehicle, score zero against the truth's
// vehicle origin, and 0.79 m (the lever arm) when taken as the antenna.
TEST_F(TrajectoryFileTest, PositionFilesAreTheAntennaOrWithPointVehicleTheVehicle) {
  const Truth truth = LoadTruth(WriteDataset("ds", Path60, Yaw60, 60.0));
  const TrajectoryContext context = ContextOfTruth(truth);
  const std::string vehicle = WriteEcefCsv("vehicle.csv", [](double s) {
    return Vector3d(Path60(s) - Eigen::AngleAxisd(Yaw60(s), Vector3d::UnitZ()).toRotationMatrix() * kLever);
  });
  const std::string antenna = WriteEcefCsv("antenna.csv", Path60);
  const Evaluation ev =
      Evaluate(truth,
               {ReadTrajectoryFile(vehicle, TrajectoryFormat::kAuto, TrajectoryPoint::kVehicle, context),
                ReadTrajectoryFile(vehicle, TrajectoryFormat::kEcefCsv, TrajectoryPoint::kDefault, context, "as_antenna"),
                ReadTrajectoryFile(antenna, TrajectoryFormat::kAuto, TrajectoryPoint::kDefault, context)},
               EvaluateOptions());
  ASSERT_EQ(ev.methods.size(), 3u);
  EXPECT_LT(ev.methods[0].ape.rmse, 1e-3);
  EXPECT_NEAR(ev.methods[1].ape.rmse, kLever.norm(), 0.05);
  EXPECT_LT(ev.methods[2].ape.rmse, 1e-3);
  EXPECT_LT(WorstDrift(ev.methods[2]), 1e-3);
  EXPECT_EQ(ev.methods[1].label, "as_antenna");
  // a truth without a vehicle origin
  TrajectoryContext urban = context;
  urban.truth_has_vehicle = false;
  testing::ExpectInputError(
      [&] { ReadTrajectoryFile(vehicle, TrajectoryFormat::kAuto, TrajectoryPoint::kVehicle, urban); },
      {"vehicle.csv", "--point vehicle", "DATASET"});
}

// KITTI poses: the camera frame c0 on the Earth (10 m forward is 10 m north, 1 m down is 1 m
// down), a KITTI truth with its times, an estimate row by row, and what does not fit.
TEST_F(TrajectoryFileTest, KittiPosesAreScoredAgainstAKittiTruthRowByRow) {
  const Vector3d o = KittiCameraToEcef(Vector3d::Zero());
  const gnss::LocalFrame at_o(gnss::EcefToGeodetic(o));
  EXPECT_LT((at_o.EnuFromEcef(KittiCameraToEcef(Vector3d(0, 0, 10))) - Vector3d(0, 10, 0)).norm(), 1e-6);
  EXPECT_LT((at_o.EnuFromEcef(KittiCameraToEcef(Vector3d(2, 1, 0))) - Vector3d(2, 0, -1)).norm(), 1e-6);
  std::string poses, drifted, times;
  char buf[200];
  for (int k = 0; k <= 40; ++k) {
    std::snprintf(buf, sizeof(buf), "1 0 0 0 0 1 0 0 0 0 1 %.3f\n", 1.5 * k);  // 1.5 m a frame along z
    poses += buf;
    std::snprintf(buf, sizeof(buf), "1 0 0 %.4f 0 1 0 0 0 0 1 %.3f\n", 0.01 * k, 1.5 * k);  // 1 cm a frame right
    drifted += buf;
    std::snprintf(buf, sizeof(buf), "%.6e\n", 0.1 * k);
    times += buf;
  }
  Write("kitti/poses.txt", poses);
  Write("kitti/times.txt", times);
  const Truth truth = LoadTruth(Path("kitti"));
  EXPECT_EQ(truth.format, TruthFormat::kKitti);
  ASSERT_EQ(truth.antenna.size(), 41u);
  EXPECT_NEAR(truth.antenna.back().t_s, 4.0, 1e-9);
  const TrajectoryContext context = ContextOfTruth(truth);
  EvaluateOptions opt;
  opt.segment_lengths_m = {30.0};
  opt.segment_spacing_m = 15.0;
  const Evaluation ev =
      Evaluate(truth,
               {ReadTrajectoryFile(Write("est/exact.txt", poses), TrajectoryFormat::kAuto, TrajectoryPoint::kDefault, context),
                ReadTrajectoryFile(Write("est/drifted.txt", drifted), TrajectoryFormat::kKitti, TrajectoryPoint::kDefault,
                                   context)},
               opt);
  EXPECT_LT(ev.methods[0].ape.rmse, 1e-6);
  // 30 m is 20 frames: 0.2 m sideways over each segment
  ASSERT_EQ(ev.methods[1].drift.size(), 1u);
  EXPECT_NEAR(ev.methods[1].drift[0].m.mean, 0.2, 1e-3);
  // without times.txt: 10 Hz
  Write("kitti10/poses.txt", poses);
  EXPECT_NEAR(LoadTruth(Path("kitti10/poses.txt")).antenna.back().t_s, 4.0, 1e-9);
  testing::ExpectInputError(
      [&] {
        ReadTrajectoryFile(Write("long.txt", poses + "1 0 0 0 0 1 0 0 0 0 1 99\n"), TrajectoryFormat::kKitti,
                           TrajectoryPoint::kDefault, context);
      },
      {"long.txt", "42 poses for the truth's 41 frames"});
  testing::ExpectInputError(
      [&] { ReadTrajectoryFile(Path("est/exact.txt"), TrajectoryFormat::kKitti, TrajectoryPoint::kAntenna, context); },
      {"exact.txt", "--point does not apply"});
  const TrajectoryContext dataset = ContextOfTruth(LoadTruth(WriteDataset("ds", Path60, Yaw60, 60.0)));
  testing::ExpectInputError(
      [&] { ReadTrajectoryFile(Path("est/exact.txt"), TrajectoryFormat::kAuto, TrajectoryPoint::kDefault, dataset); },
      {"exact.txt", "KITTI --truth"});
  Write("kitti_bad/poses.txt", poses);
  Write("kitti_bad/times.txt", "0\n0.1\n");
  testing::ExpectInputError([&] { LoadTruth(Path("kitti_bad")); }, {"times.txt", "2 times for the 41 poses"});
}

// Through the command: a bare TUM file and an RTKLIB file beside an estimate folder, the format
// and points in metrics.json, and a wrong --format named.
TEST_F(TrajectoryFileTest, TheCommandScoresFilesBesideFolders) {
  const std::string ds = WriteDataset("ds", Path60, Yaw60, 60.0);
  const std::string tum = WriteTum("mine.tum", "");
  ASSERT_EQ(RunEvaluateCommand({"--estimate", tum, "--truth", ds, "--out", Path("out"), "--quiet"}), 0);
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(Path("out/metrics.json")));
  ASSERT_EQ(j["methods"].size(), 1u);
  EXPECT_EQ(j["methods"][0]["label"], "mine");
  EXPECT_EQ(j["methods"][0]["format"], "tum");
  EXPECT_EQ(j["methods"][0]["interpolation"], "linear");
  bool noted = false;
  for (const auto& n : j["notes"]) noted = noted || n.get<std::string>().find("interpolated linearly") != std::string::npos;
  EXPECT_TRUE(noted);
  testing::ExpectInputError(
      [&] { RunEvaluateCommand({"--estimate", tum, "--format", "g2o", "--truth", ds, "--out", Path("o2")}); },
      {"--format", "'g2o'"});
  testing::ExpectInputError(
      [&] { RunEvaluateCommand({"--estimate", Path("none.pos"), "--truth", ds, "--out", Path("o3")}); },
      {"none.pos", "no such file"});
}

}  // namespace
}  // namespace gvo::tools
