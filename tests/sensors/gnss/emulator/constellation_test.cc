#include "sensors/gnss/emulator/constellation.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "sensors/gnss/constants.h"
#include "sensors/gnss/rinex/rinex_nav.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/default_constellation.h"
#include "tests/testing/scratch.h"

namespace gvo::gnss {
namespace {

TEST(Constellation, ShippedTleSetParses) {
  const auto tles = ParseTleSet(ReadFileOrThrow(testing::DefaultTlePath()), "tle");
  int gps = 0, gal = 0;
  for (const auto& t : tles) {
    (t.sat.sys == System::kGps ? gps : gal)++;
    // GPS: 2 rev/sidereal day, i ~ 55 deg; Galileo: 1.7 rev/day, i ~ 56 deg
    EXPECT_GT(t.mean_motion_radps, 1.5 * 2 * M_PI / 86400.0);
    EXPECT_NEAR(RadToDeg(t.inclination_rad), 55.5, 4.0) << t.sat.ToString();
    // element sets of the last week before the 2020-12-01 file
    EXPECT_LT(std::fabs(t.epoch - GpsTime::FromCalendar({2020, 12, 1, 0, 0, 0.0})), 7.0 * 86400.0);
  }
  EXPECT_EQ(gps, 30);
  EXPECT_EQ(gal, 22);
}

TEST(Constellation, GreenwichMeanSiderealTimeAtJ2000) {
  // IAU 1982: GMST at 2000-01-01 12:00 UT1 = 18h 41m 50.54841 s = 280.46061837 deg
  // (Astronomical Almanac; Vallado, "Fundamentals of Astrodynamics", eq. 3-45).
  const GpsTime j2000 = GpsFromUtc({2000, 1, 1, 12, 0, 0.0});
  EXPECT_NEAR(RadToDeg(GreenwichMeanSiderealAngle(j2000)), 280.46061837, 1e-6);
  // one solar day later the sidereal angle has advanced by 360.9856 deg
  const double d = RadToDeg(GreenwichMeanSiderealAngle(j2000 + 86400.0)) - 280.46061837;
  EXPECT_NEAR(std::remainder(d, 360.0), 0.98564736629, 1e-6);
}

TEST(Constellation, OrbitsHaveGnssRadiiAndPeriods) {
  for (const auto& m : testing::DefaultMasters()) {
    const double r = EvaluateEphemeris(m, m.toe).r_ecef_m.norm();
    const double expected = m.sat.sys == System::kGps ? 26560e3 : 29600e3;
    EXPECT_NEAR(r, expected, 400e3) << m.sat.ToString();
  }
}

TEST(Constellation, ReexpressedSetsDescribeTheSameOrbitAndClock) {
  const auto masters = testing::DefaultMasters();
  const GpsTime start = GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
  const NavData nav = GenerateBroadcast(masters, start, start + 6 * 3600.0, ConstellationOptions{});
  double worst_m = 0.0, worst_clock_m = 0.0;
  for (const auto& eph : nav.ephemerides) {
    const KeplerEphemeris* m = nullptr;
    for (const auto& x : masters)
      if (x.sat == eph.sat) m = &x;
    ASSERT_NE(m, nullptr);
    for (double dt = -3600.0; dt <= 3600.0; dt += 900.0) {
      const GpsTime t = eph.toe + dt;
      const SatState a = EvaluateEphemeris(eph, t), b = EvaluateEphemeris(*m, t);
      worst_m = std::max(worst_m, (a.r_ecef_m - b.r_ecef_m).norm());
      worst_clock_m = std::max(worst_clock_m, kSpeedOfLight_mps * std::fabs(a.clock_s - b.clock_s));
    }
  }
  EXPECT_LT(worst_m, 1e-4);
  EXPECT_LT(worst_clock_m, 1e-6);
  // sets every 2 h from the last set at or before the start through one after the end
  EXPECT_EQ(nav.ephemerides.size(), masters.size() * 5);
  EXPECT_TRUE(nav.gps_iono.valid);
  EXPECT_EQ(nav.leap_seconds, 18);
}

// The emulated satellite clocks drift as broadcast GPS clocks do: the RMS of af1 over the
// shipped constellation's GPS masters against that of every GPS satellite in the shared real
// navigation files (7.0e-12 s/s over 44 satellites: hksc1180.19n of 2019, Nagoya's base.nav
// of 2024). An estimator that leaves the clock change out of the phase difference then meets
// the error it would meet in the field (tdcp.satellite_clock_drift).
TEST(Constellation, SatelliteClockDriftsHaveTheRmsOfRealBroadcastOnes) {
  double sum = 0.0;
  int n = 0;
  for (const auto& m : testing::DefaultMasters()) {
    EXPECT_LE(std::fabs(m.af1_sps), 1.2e-11) << m.sat.ToString();
    if (m.sat.sys != System::kGps) continue;
    sum += m.af1_sps * m.af1_sps;
    ++n;
  }
  ASSERT_GE(n, 24);
  const double rms_sim = std::sqrt(sum / n);
  const std::string root = testing::RealDataDir();
  const std::vector<std::string> files = {root + "/urbannav_hk_20190428_tst_m8t_vehicle/hksc1180.19n",
                                          root + "/matrtklib_nagoya_20240624_mosaicx5_static/base.nav"};
  for (const auto& f : files)
    if (!std::filesystem::exists(f)) GTEST_SKIP() << "real navigation file not found: " << f << " (set GVO_REAL_DATA)";
  std::map<std::string, double> last_af1;  // one value per satellite and file: its last set
  for (const auto& f : files)
    for (const auto& e : ReadRinexNav(f).ephemerides)
      if (e.sat.sys == System::kGps) last_af1[f + e.sat.ToString()] = e.af1_sps;
  ASSERT_GE(last_af1.size(), 40u);
  double sum_real = 0.0;
  for (const auto& [key, af1] : last_af1) sum_real += af1 * af1;
  const double rms_real = std::sqrt(sum_real / static_cast<double>(last_af1.size()));
  std::printf("af1 RMS: emulated %.2e s/s over %d satellites, real %.2e s/s over %zu\n", rms_sim, n, rms_real,
              last_af1.size());
  EXPECT_NEAR(rms_sim / rms_real, 1.0, 0.25);
}

TEST(Constellation, SkyOverTorontoHasARealisticSatelliteCount) {
  const GpsTime t = GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
  const NavData nav = testing::DefaultBroadcast(t, t + 7200.0);
  const Eigen::Vector3d rx = GeodeticToEcef({DegToRad(43.782), DegToRad(-79.466), 150.0});
  for (double dt = 0; dt <= 7200; dt += 1800) {
    int gps = 0, gal = 0;
    for (const auto& m : testing::DefaultMasters()) {
      const auto* eph = nav.Find(m.sat, t + dt);
      ASSERT_NE(eph, nullptr);
      const AzEl a = AzimuthElevation(rx, EvaluateEphemeris(*eph, t + dt).r_ecef_m);
      if (a.el_rad > DegToRad(10.0)) (m.sat.sys == System::kGps ? gps : gal)++;
    }
    // with a 10 degree mask, a 30-satellite GPS constellation shows 6 to 12 and Galileo 4 to 11
    EXPECT_GE(gps, 6);
    EXPECT_LE(gps, 12);
    EXPECT_GE(gal, 4);
    EXPECT_LE(gal, 11);
  }
}

TEST(Constellation, BadTleInputIsAnErrorWithTheLine) {
  const std::string good =
      "G13\n1 24876U 97035A   20334.96836884 +.00000096 +00000-0 +00000-0 0  9990\n"
      "2 24876 055.4606 177.6943 0046391 058.6753 301.8606 02.00562032171136\n";
  EXPECT_EQ(ParseTleSet(good, "t.txt").size(), 1u);
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      ParseTleSet(text, "t.txt");
      ADD_FAILURE() << "no error for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("", "no satellites");
  expect_error("X13\n", "t.txt:1");
  expect_error("G13\n1 24876U\n2 24876\n", "t.txt:2");
  expect_error(good.substr(0, good.find("2 24876")), "not followed");
  std::string bad = good;
  bad.replace(bad.find("055.4606"), 8, "05x.4606");
  expect_error(bad, "t.txt:3");
  bad = good;
  bad.replace(bad.find("02.00562032"), 11, "99.00000000");
  expect_error(bad, "mean motion");
}

}  // namespace
}  // namespace gvo::gnss
