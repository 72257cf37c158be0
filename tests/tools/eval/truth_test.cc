#include "tools/eval/truth.h"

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
// tested with the evaluation fixture in tests/tools/evaluate_test.cc
// (MalformedTruthFilesNameFileAndLine).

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
