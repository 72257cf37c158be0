#include "tools/eval/truth.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "sensors/gnss/wgs84.h"
#include "tools/eval/metrics.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;
using gvo::testing::RealDataDir;

// The real ground truths load. The readers' errors on synthetic files are
// tested with the evaluation fixture in tests/tools/eval/evaluate_test.cc
// (MalformedTruthFilesNameFileAndLine).

// A reference point driving a circle of 40 m anticlockwise at 1 Hz, after 3 s at rest: with
// the antenna 1 m ahead, 0.5 m to the left (towards the centre) and 1.5 m up, plane geometry
// puts it sqrt((40 - 0.5)^2 + 1^2) from the centre and 1.5 m up. The central difference of a
// circle's neighbours is its tangent, so the figure is exact up to the ENU frames' curvature.
TEST(AntennaAlongTrack, ACircleWithALeverArm) {
  const gnss::Geodetic origin{gnss::DegToRad(22.3), gnss::DegToRad(114.18), 10.0};
  const gnss::LocalFrame frame(origin);
  const double radius = 40.0, speed = 5.0;
  std::vector<TimedPoint> track;
  auto on_circle = [&](double theta) { return Eigen::Vector3d(radius * std::cos(theta), radius * std::sin(theta), 0.0); };
  for (int k = 0; k < 3; ++k) track.push_back({1e9 + k, frame.EcefFromEnu(on_circle(0.0))});
  for (int k = 1; k <= 40; ++k) track.push_back({1e9 + 2 + k, frame.EcefFromEnu(on_circle(speed * k / radius))});
  const Eigen::Vector3d arm(1.0, 0.5, 1.5);
  const std::vector<TimedPoint> antenna = AntennaAlongTrack(track, arm);
  ASSERT_EQ(antenna.size(), track.size());
  const double expected = std::hypot(radius - 0.5, 1.0);
  for (size_t i = 3; i + 1 < antenna.size(); ++i) {
    const Eigen::Vector3d a = frame.EnuFromEcef(antenna[i].r);
    EXPECT_NEAR(a.head<2>().norm(), expected, 1e-4) << i;
    EXPECT_NEAR(a.z(), 1.5, 1e-4) << i;
    // ahead of the reference point along the anticlockwise tangent
    const Eigen::Vector3d p = frame.EnuFromEcef(track[i].r);
    const Eigen::Vector3d tangent(-p.y(), p.x(), 0.0);
    EXPECT_NEAR((a - p).dot(tangent.normalized()), 1.0, 1e-4) << i;
  }
  // at rest before the first motion: the first moving sample's heading (the tangent at
  // (40, 0) is north, so the antenna is 1 m north and 0.5 m west of the point)
  const Eigen::Vector3d a0 = frame.EnuFromEcef(antenna[0].r) - frame.EnuFromEcef(track[0].r);
  EXPECT_GT(a0.y(), 0.9);
  EXPECT_LT(a0.x(), -0.3);
  // a lever arm of zero leaves the track as it is
  const std::vector<TimedPoint> same = AntennaAlongTrack(track, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < track.size(); ++i) EXPECT_LT((same[i].r - track[i].r).norm(), 1e-9);
}

TEST(EvaluateRealData, UrbanNavGroundTruthLoads) {
  const std::string path = RealDataDir() + "/urbannav_hk_20190428_tst_m8t_vehicle/groundTruth_TST.csv";
  if (!fs::exists(path)) GTEST_SKIP() << "real data not found at " << path << " (set GVO_REAL_DATA)";
  const Truth t = LoadTruth(path);
  EXPECT_EQ(t.format, TruthFormat::kUrbanNav);
  // TOW 46701..47185 every second: 485 rows (484 s)
  ASSERT_EQ(t.antenna.size(), 485u);
  EXPECT_DOUBLE_EQ(t.antenna.front().t_s, 2051 * 604800.0 + 46701);
  EXPECT_DOUBLE_EQ(t.antenna.back().t_s, 2051 * 604800.0 + 47185);
  const gnss::Geodetic g = gnss::EcefToGeodetic(t.antenna.front().r);
  EXPECT_NEAR(gnss::RadToDeg(g.lat_rad), 22.30115538, 1e-8);
  EXPECT_NEAR(gnss::RadToDeg(g.lon_rad), 114.17900033, 1e-8);
  EXPECT_NEAR(g.h_m, 6.59589290, 1e-4);
  // the path is about 1.98 km long
  EXPECT_NEAR(TravelledDistance(t.antenna).back(), 1980.0, 60.0);
}

TEST(EvaluateRealData, MatRtklibStaticPointsLoad) {
  const std::string dir = RealDataDir() + "/matrtklib_nagoya_20240624_mosaicx5_static";
  if (!fs::exists(dir)) GTEST_SKIP() << "real data not found at " << dir << " (set GVO_REAL_DATA)";
  const Truth rover = LoadTruth(dir + "/rover_position.txt");
  const Truth base = LoadTruth(dir + "/base_position.txt");
  ASSERT_EQ(rover.format, TruthFormat::kStaticPoint);
  ASSERT_EQ(base.format, TruthFormat::kStaticPoint);
  // the two antennas are about 1 m apart
  EXPECT_NEAR((rover.antenna[0].r - base.antenna[0].r).norm(), 1.0, 0.2);
}

}  // namespace
}  // namespace gvo::tools
