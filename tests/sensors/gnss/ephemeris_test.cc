// Broadcast ephemeris against published worked examples
// (docs/reference_values.md section 3):
// - G1: NGS (Remondi) bc_velo.c sample, PRN 20, 2001-07-23, as used in the
//   tests of kartverket/where (tests/apriori/orbit/test_broadcast.py, test_1);
// - E1: Galileo E01, 2019-07-01, CNES reference solution (same file, test_3).
#include "sensors/gnss/ephemeris.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/rinex/rinex_nav.h"
#include "tests/testing/numeric_jacobian.h"
#include "tests/testing/scratch.h"

namespace gvo::gnss {
namespace {

KeplerEphemeris CaseG1() {
  KeplerEphemeris e;
  e.sat = {System::kGps, 20};
  e.toc = GpsTime(1124, 93600.0);
  e.af0_s = -.857324339449e-4;
  e.af1_sps = -.272848410532e-11;
  e.af2_sps2 = 0.0;
  e.iode = 20;
  e.crs_m = 88.6875;
  e.delta_n_radps = .465376527657e-8;
  e.m0_rad = 1.05827953357;
  e.cuc_rad = .457651913166e-5;
  e.e = .223578442819e-2;
  e.cus_rad = .177137553692e-5;
  e.sqrt_a = 5153.79589081;
  e.toe = GpsTime(1124, 93600.0);
  e.cic_rad = .651925802231e-7;
  e.omega0_rad = 1.64046615454;
  e.cis_rad = -.856816768646e-7;
  e.i0_rad = .961685061380;
  e.crc_m = 344.96875;
  e.omega_rad = 2.06374037770;
  e.omega_dot_radps = -.856928551657e-8;
  e.idot_radps = .342514267094e-9;
  e.tgd_s = -.651925802231e-8;
  e.iodc = 276;
  return e;
}

TEST(Ephemeris, GpsWorkedExampleRemondi) {
  const KeplerEphemeris e = CaseG1();
  const GpsTime t(1124, 86400.0);
  const SatState s = EvaluateEphemeris(e, t);
  EXPECT_NEAR(s.r_ecef_m.x(), -12611434.19782218677, 1e-4);
  EXPECT_NEAR(s.r_ecef_m.y(), -13413103.97797041245, 1e-4);
  EXPECT_NEAR(s.r_ecef_m.z(), 19062913.07357876940, 1e-4);
  EXPECT_NEAR(s.v_ecef_mps.x(), 266.2803795674, 1e-4);
  EXPECT_NEAR(s.v_ecef_mps.y(), -2424.7683468482, 1e-4);
  EXPECT_NEAR(s.v_ecef_mps.z(), -1529.7620784616, 1e-4);
  // clock: polynomial, relativistic term and TGD
  const double poly_m = -25696.047654177062, rel_m = -0.012570413426601913;
  EXPECT_NEAR(s.clock_s * kSpeedOfLight_mps, poly_m + rel_m - e.tgd_s * kSpeedOfLight_mps, 1e-6);
}

TEST(Ephemeris, GalileoUsesItsOwnGravitationalConstant) {
  KeplerEphemeris e;
  e.sat = {System::kGalileo, 1};
  e.af0_s = -6.374700460583e-4;
  e.af1_sps = -8.085976332950e-12;
  e.toc = e.toe = GpsTime(2060, 86400.0);
  e.crs_m = 210.625;
  e.delta_n_radps = 2.413671967697e-9;
  e.m0_rad = 0.5641607228729;
  e.cuc_rad = 9.929761290550e-6;
  e.e = 1.870252890512e-4;
  e.cus_rad = 7.383525371552e-6;
  e.sqrt_a = 5440.612319946;
  e.cic_rad = -3.725290298462e-9;
  e.omega0_rad = 0.2424721177655;
  e.cis_rad = 1.657754182816e-7;
  e.i0_rad = 0.9878562635157;
  e.crc_m = 195.8125;
  e.omega_rad = 3.073143357419;
  e.omega_dot_radps = -5.291648989849e-9;
  e.idot_radps = 2.003654888840e-10;
  const SatState s = EvaluateEphemeris(e, GpsTime(2060, 91800.0));
  EXPECT_NEAR(s.r_ecef_m.x(), -14015916.0717073, 1e-4);
  EXPECT_NEAR(s.r_ecef_m.y(), -12803962.9429849, 1e-4);
  EXPECT_NEAR(s.r_ecef_m.z(), -22708607.3906834, 1e-4);
  // af0 + af1 dt = -6.375137103305e-4 s; relativistic -4.266422241696e-10 s (the GPS F differs
  // from Galileo's by 7e-17 relative: far below this tolerance)
  EXPECT_NEAR(s.clock_s, -6.375137103305e-4 - 4.266422241696e-10, 1e-15);
}

TEST(Ephemeris, VelocityAndClockDriftAreDerivatives) {
  const KeplerEphemeris e = CaseG1();
  const GpsTime t(1124, 90000.0);
  const SatState s = EvaluateEphemeris(e, t);
  auto pos = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    const SatState q = EvaluateEphemeris(e, t + x[0]);
    Eigen::VectorXd out(4);
    out << q.r_ecef_m, q.clock_s * 1e6;
    return out;
  };
  const Eigen::MatrixXd J = testing::NumericJacobian(pos, Eigen::VectorXd::Zero(1), 0.0, 1e-2);
  Eigen::MatrixXd analytic(4, 1);
  analytic << s.v_ecef_mps, s.clock_drift_sps * 1e6;
  EXPECT_TRUE(testing::JacobianNear(analytic, J, 1e-5));
}

TEST(Ephemeris, ClockOffsetAloneIsTheFullEvaluationsClock) {
  // SatelliteClockOffset is EvaluateEphemeris' clock without the orbit (TransmitTimeFromPseudorange
  // uses it): the same number, bit for bit, over a day around toe
  const KeplerEphemeris e = CaseG1();
  for (double dt = -43200.0; dt <= 43200.0; dt += 997.0) {
    const GpsTime t = e.toe + dt;
    EXPECT_EQ(SatelliteClockOffset(e, t), EvaluateEphemeris(e, t).clock_s) << dt;
  }
}

TEST(Ephemeris, KeplerSolverConverges) {
  for (double e : {0.0, 0.01, 0.2, 0.7}) {
    for (double m = -6.0; m < 6.0; m += 0.37) {
      const double E = SolveKepler(m, e);
      EXPECT_NEAR(E - e * std::sin(E), m, 1e-13);
    }
  }
}

TEST(Ephemeris, SelectPicksNearestHealthyWithinValidity) {
  NavData nav;
  KeplerEphemeris a = CaseG1(), b = CaseG1(), bad = CaseG1();
  b.toe = a.toe + 7200.0;
  bad.toe = a.toe + 3600.0;
  bad.health = 1;
  nav.ephemerides = {a, b, bad};
  EXPECT_EQ(nav.Select(a.sat, a.toe + 3000.0)->toe, a.toe);
  EXPECT_EQ(nav.Select(a.sat, a.toe + 4000.0)->toe, b.toe);
  EXPECT_FALSE(nav.Select(a.sat, a.toe + 7200.0 * 3).has_value());
  EXPECT_FALSE(nav.Select({System::kGps, 3}, a.toe).has_value());
}

// The index (BuildIndex) must give the full scan's answer: the same nearest healthy set, the
// first of two equally near ones, and none outside the validity; an index made for another
// list (changed since, or copied) is not used.
TEST(Ephemeris, IndexedFindMatchesTheScan) {
  NavData nav;
  for (int k = 0; k < 6; ++k)
    for (int prn : {7, 3, 12}) {
      KeplerEphemeris e = CaseG1();
      e.sat = {System::kGps, prn};
      e.toe = CaseG1().toe + 7200.0 * k;
      e.health = (prn == 12 && k == 2) ? 1 : 0;
      nav.ephemerides.push_back(e);
    }
  KeplerEphemeris twin = nav.ephemerides[4];  // PRN 3 at the second toe, listed again
  twin.iode = 99;
  nav.ephemerides.push_back(twin);
  NavData scan = nav;  // never indexed
  nav.BuildIndex();
  const GpsTime t0 = CaseG1().toe;
  for (int prn : {7, 3, 12, 5})
    for (double dt = -9000.0; dt < 7200.0 * 7; dt += 450.0) {
      const SatId sat{System::kGps, prn};
      // the position in the list, -1 for none
      auto at = [&](const NavData& n) {
        const KeplerEphemeris* e = n.Find(sat, t0 + dt);
        return e ? e - n.ephemerides.data() : -1;
      };
      EXPECT_EQ(at(nav), at(scan)) << prn << " " << dt;
      if (prn == 5) {
        EXPECT_EQ(at(nav), -1);
      }
    }
  EXPECT_EQ(nav.Find({System::kGps, 3}, t0 + 7200.0)->iode, CaseG1().iode);  // the first of the two
  // a list changed after indexing: the scan sees the new set
  KeplerEphemeris late = CaseG1();
  late.sat = {System::kGps, 5};
  nav.ephemerides.push_back(late);
  ASSERT_NE(nav.Find({System::kGps, 5}, t0), nullptr);
  const NavData copy = nav;
  ASSERT_NE(copy.Find({System::kGps, 5}, t0), nullptr);
  EXPECT_EQ(copy.Find({System::kGps, 5}, t0)->sat.prn, 5);
}

}  // namespace
}  // namespace gvo::gnss

#include <cstdlib>
#include <filesystem>

#include "sensors/gnss/rinex/rinex.h"
#include "tests/testing/scratch.h"

namespace gvo::gnss {
namespace {

// BeiDou broadcast orbits from a real navigation file (UrbanNav's hksc1180.19b): the GEO
// satellites (PRN 1-5) must come out nearly geostationary, the IGSO and MEO ones at their radii
// (BDS-SIS-ICD-B1I-3.0: GEO and IGSO 42164 km, MEO 27906 km), and the velocity must be the
// derivative of the position, for the GEO transformation too.
TEST(Ephemeris, BeidouOrbitsFromARealNavigationFile) {
  const std::string path = gvo::testing::RealDataDir() + "/urbannav_hk_20190428_tst_m8t_vehicle/hksc1180.19b";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real BeiDou navigation file not found at " << path;
  const NavData nav = ReadRinexNav(path);
  int geo = 0, other = 0;
  for (const auto& e : nav.ephemerides) {
    ASSERT_EQ(e.sat.sys, System::kBeidou);
    const SatState s0 = EvaluateEphemeris(e, e.toe);
    const double r_km = s0.r_ecef_m.norm() / 1e3;
    const bool is_geo = e.sat.prn <= 5;
    const bool is_meo = e.sqrt_a * e.sqrt_a < 3.5e7;
    EXPECT_NEAR(r_km, is_meo ? 27906.0 : 42164.0, 400.0) << e.sat.ToString();
    if (is_geo) {
      // a GEO inclined by 1-2 degrees swings north-south by ~1000 km at up to ~100 m/s in
      // ECEF; a wrong frame rotation would show its 3 km/s inertial speed
      EXPECT_LT((EvaluateEphemeris(e, e.toe + 3600.0).r_ecef_m - s0.r_ecef_m).norm(), 8e5) << e.sat.ToString();
      EXPECT_LT(s0.v_ecef_mps.norm(), 200.0) << e.sat.ToString();
      ++geo;
    } else {
      ++other;
    }
    auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return EvaluateEphemeris(e, e.toe + x[0]).r_ecef_m; };
    const Eigen::MatrixXd J = testing::NumericJacobian(f, Eigen::VectorXd::Zero(1), 0.0, 1e-2);
    EXPECT_TRUE(testing::JacobianNear(Eigen::MatrixXd(s0.v_ecef_mps), J, 1e-3)) << e.sat.ToString();
  }
  EXPECT_GT(geo, 10);
  EXPECT_GT(other, 10);
}

// The blended true orbit (BlendedBroadcastState) on a real navigation file:
// the UrbanNav GPS file hksc1180.19n (2019-04-28, sets every 2 h). Across the
// midpoint between two toes, where a receiver using the nearest set
// (NavData::Find) switches, the nearest-set orbit jumps by decimetres; the
// blend is continuous in position, velocity and clock, its velocity is the
// derivative of its position, it equals each set at that set's toe, and the
// nearest set differs from it by a broadcast-sized error (under 10 m).
TEST(BlendedBroadcast, ContinuousAcrossRealSetChanges) {
  const std::string path = gvo::testing::RealDataDir() + "/urbannav_hk_20190428_tst_m8t_vehicle/hksc1180.19n";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data not found at " << path << " (set GVO_REAL_DATA)";
  const NavData nav = ReadRinexNav(path);
  std::map<SatId, std::vector<const KeplerEphemeris*>> by_sat;
  for (const auto& e : nav.ephemerides)
    if (e.sat.sys == System::kGps && e.health == 0) by_sat[e.sat].push_back(&e);
  constexpr double kMaxAge = 7201.0, eps = 1e-3;
  int pairs = 0;
  double max_nearest_jump_m = 0.0, max_blend_jump_m = 0.0, max_blend_clock_jump_s = 0.0, max_rate_err = 0.0;
  double max_bcast_err_m = 0.0;
  for (const auto& [sat, v] : by_sat) {
    const auto sets = SetsByToe(v);
    for (size_t i = 0; i + 1 < sets.size(); ++i) {
      const KeplerEphemeris &a = *sets[i], &b = *sets[i + 1];
      if (b.toe - a.toe > 2 * kMaxAge) continue;
      ++pairs;
      const GpsTime mid = a.toe + 0.5 * (b.toe - a.toe);
      // the nearest set switches at the midpoint
      const Eigen::Vector3d jn = EvaluateEphemeris(b, mid + eps).r_ecef_m - EvaluateEphemeris(a, mid - eps).r_ecef_m;
      const SatState sm = BlendedBroadcastState(sets, mid - eps, kMaxAge), sp = BlendedBroadcastState(sets, mid + eps, kMaxAge);
      max_nearest_jump_m = std::max(max_nearest_jump_m, (jn - 2 * eps * sp.v_ecef_mps).norm());
      max_blend_jump_m = std::max(max_blend_jump_m, (sp.r_ecef_m - sm.r_ecef_m - 2 * eps * sp.v_ecef_mps).norm());
      max_blend_clock_jump_s =
          std::max(max_blend_clock_jump_s, std::fabs(sp.clock_s - sm.clock_s - 2 * eps * sp.clock_drift_sps));
      // continuity at the toe of b (one interval ends, the next starts) and equality to b there
      const SatState tm = BlendedBroadcastState(sets, b.toe - eps, kMaxAge), tp = BlendedBroadcastState(sets, b.toe + eps, kMaxAge);
      max_blend_jump_m = std::max(max_blend_jump_m, (tp.r_ecef_m - tm.r_ecef_m - 2 * eps * tp.v_ecef_mps).norm());
      EXPECT_LT((tp.v_ecef_mps - tm.v_ecef_mps).norm(), 1e-2);  // 2 ms of a 0.6 m/s^2 orbit
      EXPECT_LT((BlendedBroadcastState(sets, b.toe, kMaxAge).r_ecef_m - EvaluateEphemeris(b, b.toe).r_ecef_m).norm(), 1e-6);
      // velocity and clock drift are the derivatives (a central difference over 1 s)
      for (double f : {0.1, 0.5, 0.9}) {
        const GpsTime t = a.toe + f * (b.toe - a.toe);
        const SatState s0 = BlendedBroadcastState(sets, t, kMaxAge);
        const SatState s1 = BlendedBroadcastState(sets, t + 0.5, kMaxAge), s2 = BlendedBroadcastState(sets, t - 0.5, kMaxAge);
        max_rate_err = std::max(max_rate_err, (s0.v_ecef_mps - (s1.r_ecef_m - s2.r_ecef_m)).norm());
        EXPECT_NEAR(s0.clock_drift_sps, s1.clock_s - s2.clock_s, 1e-15);
        max_bcast_err_m = std::max(max_bcast_err_m, (s0.r_ecef_m - EvaluateEphemeris(*(f < 0.5 ? &a : &b), t).r_ecef_m).norm());
      }
    }
  }
  ASSERT_GT(pairs, 20);
  EXPECT_GT(max_nearest_jump_m, 0.05);  // the legacy truth jumps
  EXPECT_LT(max_blend_jump_m, 1e-5);
  EXPECT_LT(max_blend_clock_jump_s, 1e-14);
  EXPECT_LT(max_rate_err, 5e-5);
  EXPECT_GT(max_bcast_err_m, 0.01);
  EXPECT_LT(max_bcast_err_m, 10.0);
  RecordProperty("max_nearest_jump_m", std::to_string(max_nearest_jump_m));
  RecordProperty("max_bcast_err_m", std::to_string(max_bcast_err_m));
  std::printf("pairs %d, nearest-set jump at the switch up to %.3f m, blend %.2e m, broadcast - blend up to %.3f m\n",
              pairs, max_nearest_jump_m, max_blend_jump_m, max_bcast_err_m);
}

TEST(BlendedBroadcast, SetsByToeAndEdges) {
  KeplerEphemeris a = CaseG1(), b = CaseG1(), c = CaseG1();
  b.toe = a.toe + 7200.0;
  b.m0_rad += 1e-6;  // a slightly different orbit
  c.toe = a.toe + 7200.0;  // a duplicate toe: dropped
  KeplerEphemeris d = CaseG1();
  d.toe = a.toe + 16.0;  // 16 s after a (an upload): dropped
  const auto sets = SetsByToe({&b, &a, &c, &d});
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(SetsByToe({&b, &a, &c, &d}, 10.0).size(), 3u);
  EXPECT_EQ(sets[0], &a);
  EXPECT_EQ(sets[1], &b);
  // outside the toes: the nearest set alone
  EXPECT_EQ(BlendedBroadcastState(sets, a.toe - 100, 7201).r_ecef_m, EvaluateEphemeris(a, a.toe - 100).r_ecef_m);
  EXPECT_EQ(BlendedBroadcastState(sets, b.toe + 100, 7201).r_ecef_m, EvaluateEphemeris(b, b.toe + 100).r_ecef_m);
  // a gap beyond twice the validity: no blend
  EXPECT_EQ(BlendedBroadcastState(sets, a.toe + 100, 3000).r_ecef_m, EvaluateEphemeris(a, a.toe + 100).r_ecef_m);
}

}  // namespace
}  // namespace gvo::gnss
