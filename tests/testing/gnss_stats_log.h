// A hand-built GNSS log for the gvo gnss-stats tests (tests/tools/gnss_quality/gnss_stats*_test.cc):
// exact observables whose arcs, LLI flags and DDs are known by hand.
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/observation.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/default_constellation.h"
#include "tools/gnss_quality/gnss_stats.h"

namespace gvo::testing {

// 20 epochs at 1 s with a 3 s gap between epochs 9 and 10, a static receiver
// with a 0.1 ms clock offset, exact GPS L1 observables (no atmosphere) of the
// three highest satellites A, B, C and one satellite D below the mask:
//   A: phase everywhere; LLI bit 0 at epoch 5; half-cycle bit at epochs 3 and 15
//      -> arcs 5, 5, 10 (bit 0), 3, 2, 5, 5, 5 (any bit)
//   B: no phase at 12 and 13, phase 0 at 17 and 3 cycles more from 18 on, with no LLI
//      (a silent re-lock across a one-epoch gap) -> arcs 10, 2, 3, 2
//   C: absent at 0 and 1, LLI bit 0 at its first epoch 2 -> arcs 8, 10
struct Synthetic {
  gnss::ObsData obs;
  gnss::NavData nav;
  gnss::Geodetic where;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  bool have_low = false;  // D found
};

inline double EpochTime(int k) { return k < 10 ? k : k + 2; }

inline Synthetic MakeSynthetic() {
  Synthetic s;
  const gnss::GpsTime t0(2139, 2 * 86400.0 + 10 * 3600.0 + 600.0);  // 10 min after a whole hour
  s.nav = testing::DefaultBroadcast(t0 - 3600.0, t0 + 3600.0);
  s.where.lat_rad = gnss::DegToRad(43.66);
  s.where.lon_rad = gnss::DegToRad(-79.40);
  s.where.h_m = 120.0;
  s.r = gnss::GeodeticToEcef(s.where);
  // the GPS satellites by elevation at t0
  std::vector<std::pair<double, gnss::SatId>> sky;
  for (int prn = 1; prn <= 32; ++prn) {
    const gnss::SatId sat{gnss::System::kGps, prn};
    const gnss::KeplerEphemeris* eph = s.nav.Find(sat, t0);
    if (!eph) continue;
    const auto rs = gnss::SolveRange(*eph, s.r, t0);
    sky.push_back({gnss::AzimuthElevation(s.r, rs.sat.r_ecef_m).el_rad, sat});
  }
  std::sort(sky.rbegin(), sky.rend());
  std::vector<gnss::SatId> use = {sky.at(0).second, sky.at(1).second, sky.at(2).second};
  for (const auto& [el, sat] : sky)
    if (el > gnss::DegToRad(3) && el < gnss::DegToRad(12)) {
      use.push_back(sat);
      s.have_low = true;
      break;
    }
  const double clock_s = 1e-4;
  s.obs.header.obs_types = {{'G', {"C1C", "L1C", "D1C", "S1C"}}};
  s.obs.header.interval_s = 1.0;
  for (int k = 0; k < 20; ++k) {
    gnss::ObsEpoch e;
    e.t = t0 + EpochTime(k);
    const gnss::GpsTime t_true = e.t - clock_s;
    for (size_t i = 0; i < use.size(); ++i) {
      if (i == 2 && k < 2) continue;  // C absent
      const gnss::KeplerEphemeris* eph = s.nav.Find(use[i], e.t);
      const gnss::RangeSolution rs = gnss::SolveRange(*eph, s.r, t_true);
      gnss::SatObs so;
      so.sat = use[i];
      gnss::SignalObs sig;
      sig.code = "1C";
      sig.pseudorange_m = rs.range_m + gnss::kSpeedOfLight_mps * (clock_s - rs.sat.clock_s);
      // a different integer ambiguity per arc
      const double n_cyc = 1000.0 * static_cast<double>(i + 1) + (i == 0 && k >= 5 ? 7 : 0) + (k >= 10 ? 11 : 0) +
                           (i == 1 && k >= 18 ? 3 : 0);
      sig.phase_cyc = (sig.pseudorange_m + n_cyc * gnss::kLambdaL1_m) / gnss::kLambdaL1_m;
      sig.doppler_hz = -(rs.RangeRate(Eigen::Vector3d::Zero()) -
                         gnss::kSpeedOfLight_mps * rs.sat.clock_drift_sps) / gnss::kLambdaL1_m;
      sig.cn0_dbhz = i == 0 ? 45.0 : i == 1 ? 35.0 : i == 2 ? 40.0 : 30.0;
      if (i == 0 && k == 5) sig.phase_lli = gnss::kLliSlip;
      if (i == 0 && (k == 3 || k == 15)) sig.phase_lli = gnss::kLliHalfCycle;
      if (i == 1 && (k == 12 || k == 13)) sig.phase_cyc = gnss::kNaN;
      if (i == 1 && k == 17) sig.phase_cyc = 0.0;
      if (i == 2 && k == 2) sig.phase_lli = gnss::kLliSlip;
      so.signals.push_back(sig);
      e.sats.push_back(so);
    }
    s.obs.epochs.push_back(e);
  }
  return s;
}

// The options for exact observables (no atmosphere).
inline tools::GnssStatsOptions ExactOptions() {
  tools::GnssStatsOptions o;
  o.troposphere = o.ionosphere = false;  // the observables carry no atmosphere
  return o;
}

}  // namespace gvo::testing
