// Stage "satellite truth" (sensors/gnss/emulator/satellite_truth.h): the set the receiver picks,
// the true range against the broadcast one with the residuals off and on, the elevation mask,
// the line of sight's rates against differences of the geometry, and the blended orbit of a
// real navigation file.
#include "sensors/gnss/emulator/satellite_truth.h"

#include <cmath>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/emulator/channels.h"
#include "sensors/gnss/rinex/rinex.h"
#include "tests/sensors/gnss/emulator/fixture.h"
#include "tests/testing/scratch.h"

namespace gvo::gnss {
namespace {

using SatelliteTruthTest = EmulatorTest;

// The receiver of MovingAntenna at true time t, as the driver fills it for this stage.
emulator::ReceiverEpoch EpochAt(const AntennaTrajectory& ant, const GpsTime& t0, const GpsTime& t) {
  emulator::ReceiverEpoch ep;
  ep.T = ep.t = t;
  ep.t_rel = t - t0;
  ep.r_rx = ant.PositionEcef(t);
  ep.v_rx = ant.VelocityEcef(t);
  ep.geo = EcefToGeodetic(ep.r_rx);
  ep.local = LocalFrame(ep.geo);
  return ep;
}

TEST(SatelliteTruth, SelectEphPicksTheNearestSetWithinItsAge) {
  const GpsTime t0 = GpsTime::FromCalendar({2020, 12, 1, 12, 0, 0.0});
  KeplerEphemeris a, b;
  a.toe = t0;
  b.toe = t0 + 7200.0;
  const std::vector<const KeplerEphemeris*> ephs = {&a, &b};
  EXPECT_EQ(emulator::SelectEph(System::kGps, ephs, t0 + 3599.0), &a);
  EXPECT_EQ(emulator::SelectEph(System::kGps, ephs, t0 + 3600.0), &a);  // the first of equals
  EXPECT_EQ(emulator::SelectEph(System::kGps, ephs, t0 + 3601.0), &b);
  EXPECT_EQ(emulator::SelectEph(System::kGps, ephs, t0 + 7200.0 + 7201.0), &b);
  EXPECT_EQ(emulator::SelectEph(System::kGps, ephs, t0 + 7200.0 + 7202.0), nullptr);
  EXPECT_EQ(emulator::SelectEph(System::kGalileo, ephs, t0 + 7200.0 + 10800.0), &b);
  EXPECT_EQ(emulator::SelectEph(System::kGalileo, ephs, t0 - 10801.0), nullptr);
  EXPECT_EQ(emulator::MaxEphemerisAge_s(System::kGps), 7201.0);
  EXPECT_EQ(emulator::MaxEphemerisAge_s(System::kGalileo), 10800.0);
}

// With the residuals off the true range is the broadcast set's (range_model.h), no error is
// booked, and a satellite is kept exactly when it is at or above the mask.
TEST_F(SatelliteTruthTest, WithTheResidualsOffTheTrueRangeIsTheBroadcastOne) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.elevation_mask_deg = 30.0;
  const emulator::TruthSettings settings(o);
  const MovingAntenna ant(t0_, 1.0);
  const emulator::ReceiverEpoch ep = EpochAt(ant, t0_, t0_ + 100.0);
  int kept = 0, masked = 0;
  for (const auto& [sat, ch] : emulator::MakeChannels(o, nav_)) {
    emulator::SatelliteSolution sol;
    const bool up = emulator::SolveTrueRange(sat.sys, ch.truth, settings, ep, &sol);
    const KeplerEphemeris* eph = nav_.Find(sat, ep.t);
    ASSERT_NE(eph, nullptr);
    const RangeSolution rs = SolveRange(*eph, ep.r_rx, ep.t);
    const double el = AzimuthElevationEnu(ep.local.C_ge() * rs.u_rx_to_sat).el_rad;
    EXPECT_EQ(up, el >= DegToRad(30.0)) << sat.ToString();
    if (!up) {
      ++masked;
      continue;
    }
    ++kept;
    EXPECT_EQ(sol.eph, eph);
    EXPECT_NEAR(sol.rs.range_m, rs.range_m, 1e-6);
    EXPECT_NEAR(sol.rs.sat.clock_s, rs.sat.clock_s, 1e-15);
    EXPECT_NEAR(sol.azel.el_rad, el, 1e-12);
    emulator::AddBroadcastErrors(sat.sys, ch.truth, settings, ep.t, &sol);
    EXPECT_EQ(sol.range_err_orbit, 0.0);
    EXPECT_EQ(sol.clock_err_m, 0.0);
  }
  EXPECT_GT(kept, 3);
  EXPECT_GT(masked, 3);
}

// The residuals: the booked orbit error is the true minus the broadcast range (first order in
// the residual: under a millimetre for residuals of metres), the booked clock error the true
// minus the broadcast satellite clock.
TEST_F(SatelliteTruthTest, BookedErrorsAreTheTrueMinusTheBroadcastRangeAndClock) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.orbit.enabled = o.satellite_clock.enabled = true;
  o.orbit_radial_sigma_m = 2.0;
  o.orbit_along_sigma_m = 5.0;
  o.orbit_cross_sigma_m = 3.0;
  o.sat_clock_sigma_m = 4.0;
  const emulator::TruthSettings settings(o);
  const MovingAntenna ant(t0_, 1.0);
  const emulator::ReceiverEpoch ep = EpochAt(ant, t0_, t0_ + 1000.0);
  int n = 0;
  double largest = 0.0;
  for (const auto& [sat, ch] : emulator::MakeChannels(o, nav_)) {
    emulator::SatelliteSolution sol;
    if (!emulator::SolveTrueRange(sat.sys, ch.truth, settings, ep, &sol)) continue;
    emulator::AddBroadcastErrors(sat.sys, ch.truth, settings, ep.t, &sol);
    const RangeSolution rs = SolveRange(*nav_.Find(sat, ep.t), ep.r_rx, ep.t);
    EXPECT_NEAR(sol.range_err_orbit, sol.rs.range_m - rs.range_m, 1e-3) << sat.ToString();
    EXPECT_NEAR(sol.clock_err_m, kSpeedOfLight_mps * (sol.rs.sat.clock_s - rs.sat.clock_s), 1e-4);
    largest = std::max(largest, std::fabs(sol.range_err_orbit));
    ++n;
  }
  EXPECT_GT(n, 5);
  EXPECT_GT(largest, 0.5);  // the residuals are really there
}

// The line of sight's elevation and azimuth rates against central differences of the geometry
// over +-0.5 s, and u_next against the line of sight solved kRateStep_s later.
TEST_F(SatelliteTruthTest, LineOfSightRatesAreTheGeometrysDerivatives) {
  const MovingAntenna ant(t0_, 10.0);
  const GpsTime t = t0_ + 300.0;
  const LocalFrame local(EcefToGeodetic(ant.PositionEcef(t)));
  auto azel_at = [&](const KeplerEphemeris& eph, const GpsTime& tt) {
    return AzimuthElevationEnu(local.C_ge() * SolveRange(eph, ant.PositionEcef(tt), tt).u_rx_to_sat);
  };
  int n = 0;
  for (const SatId& sat : {SatId{System::kGps, 1}, SatId{System::kGps, 5}, SatId{System::kGps, 12},
                           SatId{System::kGps, 20}, SatId{System::kGps, 25}}) {
    const KeplerEphemeris* eph = nav_.Find(sat, t);
    if (!eph) continue;
    const RangeSolution rs = SolveRange(*eph, ant.PositionEcef(t), t);
    const AzEl azel = AzimuthElevationEnu(local.C_ge() * rs.u_rx_to_sat);
    if (azel.el_rad < DegToRad(10.0) || azel.el_rad > DegToRad(80.0)) continue;
    const emulator::LineOfSight los = emulator::LineOfSightRates(rs, ant.VelocityEcef(t), local, azel.el_rad);
    const AzEl plus = azel_at(*eph, t + 0.5), minus = azel_at(*eph, t - 0.5);
    const double el_rate = plus.el_rad - minus.el_rad;
    const double az_rate = std::remainder(plus.az_rad - minus.az_rad, 2.0 * M_PI);
    EXPECT_NEAR(los.el_dot, el_rate, 1e-3 * std::fabs(el_rate) + 1e-9) << sat.ToString();
    EXPECT_NEAR(los.az_dot, az_rate, 1e-3 * std::fabs(az_rate) + 1e-9) << sat.ToString();
    const Eigen::Vector3d u_later =
        SolveRange(*eph, ant.PositionEcef(t + emulator::kRateStep_s), t + emulator::kRateStep_s).u_rx_to_sat;
    EXPECT_LT((los.u_next - u_later).norm(), 1e-10);
    EXPECT_EQ(los.u, rs.u_rx_to_sat);
    ++n;
  }
  EXPECT_GE(n, 2);
}

// With a real navigation file (UrbanNav, 2019-04-28, GPS sets every 2 h) the
// nearest-set truth jumps where the set changes, the blended one does not: the
// third difference of the phase range at 1 s (a few 1e-5 m for a smooth
// orbit) across the set changes of 40 minutes.
TEST(SatelliteTruth, BlendedOrbitIsContinuousAcrossSetChangesOfARealNavFile) {
  const std::string path = gvo::testing::RealDataDir() + "/urbannav_hk_20190428_tst_m8t_vehicle/hksc1180.19n";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data not found at " << path << " (set GVO_REAL_DATA)";
  const NavData nav = ReadRinexNav(path);
  struct Static : AntennaTrajectory {
    Eigen::Vector3d r = GeodeticToEcef({DegToRad(22.30), DegToRad(114.18), 10.0});
    Eigen::Vector3d PositionEcef(const GpsTime&) const override { return r; }
    Eigen::Vector3d VelocityEcef(const GpsTime&) const override { return Eigen::Vector3d::Zero(); }
  } ant;
  const GpsTime t0 = GpsTime::FromCalendar({2019, 4, 28, 12, 40, 0.0});
  auto worst_third_difference = [&](OrbitTruth truth) {
    EmulatorOptions o;
    o.DisableAllErrors();
    o.use_galileo = false;
    o.orbit.enabled = true;  // the blend only: the residual processes at zero
    o.orbit_radial_sigma_m = o.orbit_along_sigma_m = o.orbit_cross_sigma_m = 0.0;
    o.orbit_truth = truth;
    const EmulatorOutput out = Emulate(o, nav, ant, nullptr, t0, t0 + 2400.0);
    std::map<SatId, std::vector<double>> range;
    for (const ObsEpoch& e : out.obs.epochs)
      for (const SatObs& s : e.sats) range[s.sat].push_back(s.signals.at(0).phase_cyc * kLambdaL1_m);
    double worst = 0.0;
    for (const auto& [sat, r] : range)
      for (size_t i = 3; i < r.size(); ++i) worst = std::max(worst, std::fabs(r[i] - 3 * r[i - 1] + 3 * r[i - 2] - r[i - 3]));
    return worst;
  };
  const double nearest = worst_third_difference(OrbitTruth::kNearestSet);
  const double blend = worst_third_difference(OrbitTruth::kBlend);
  EXPECT_GT(nearest, 0.05);
  EXPECT_LT(blend, 1e-3);
  std::printf("worst third difference of the phase range: nearest set %.3f m, blend %.2e m\n", nearest, blend);
}

}  // namespace
}  // namespace gvo::gnss
