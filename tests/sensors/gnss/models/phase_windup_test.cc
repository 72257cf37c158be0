// Phase wind-up (Wu et al. 1993) against the model's published special case,
// and its path through the emulator into phase and Doppler.
#include "sensors/gnss/models/phase_windup.h"

#include <cmath>
#include <map>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/default_constellation.h"
#include "tests/testing/spinning_antenna.h"

namespace gvo::gnss {
namespace {

double Wrap(double cyc) { return cyc - std::floor(cyc + 0.5); }  // to [-0.5, 0.5)

Eigen::Vector3d Dir(double az, double el) {  // ENU, azimuth from north
  return Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
}

// Wu et al. (1993), and RTKLIB's windupcorr convention: a receiver antenna
// with a vertical boresight turned about the vertical by theta (counter-
// clockwise seen from above) adds -theta / 2 pi cycles, the same for every
// satellite whatever its direction and its own antenna orientation.
TEST(PhaseWindup, TurningAVerticalAntennaByThetaAddsMinusThetaOverTwoPiForEverySatellite) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  int n = 0;
  for (double az : {0.1, 1.3, 2.9, 4.0, 5.5})
    for (double el : {0.2, 0.6, 1.1, 1.5}) {
      const Eigen::Vector3d k = -Dir(az, el);  // satellite to receiver
      // an arbitrary satellite antenna frame, boresight towards the receiver
      const Eigen::Vector3d zs = k;
      const Eigen::Vector3d xs = zs.unitOrthogonal();
      const Eigen::Vector3d ys = zs.cross(xs);
      const Eigen::Vector3d x0 = Eigen::Vector3d(std::cos(0.4), std::sin(0.4), 0.0);
      const double w0 = PhaseWindupCycles(k, xs, ys, x0, up.cross(x0));
      for (double theta : {0.3, 1.0, 2.5, -2.0, 4.0}) {
        const Eigen::Vector3d x = Eigen::AngleAxisd(theta, up) * x0;
        const double w = PhaseWindupCycles(k, xs, ys, x, up.cross(x));
        EXPECT_NEAR(Wrap(w - w0 + theta / (2 * M_PI)), 0.0, 1e-9) << az << " " << el << " " << theta;
        ++n;
      }
    }
  EXPECT_EQ(n, 100);
  // the whole-cycle continuation keeps a steadily turning antenna continuous
  double prev = 0.0;
  const Eigen::Vector3d k = -Dir(1.0, 0.8), xs = k.unitOrthogonal(), ys = k.cross(xs);
  const double start = PhaseWindupCycles(k, xs, ys, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  for (int i = 1; i <= 100; ++i) {
    const double theta = 0.2 * i;  // 3.2 turns
    const Eigen::Vector3d x = Eigen::AngleAxisd(theta, up) * Eigen::Vector3d::UnitX();
    prev = ContinueWindup(PhaseWindupCycles(k, xs, ys, x, up.cross(x)), i == 1 ? start : prev);
  }
  EXPECT_NEAR(prev - start, -20.0 / (2 * M_PI), 1e-9);
}

using testing::SpinningAntenna;

// In the emulator (an exact receiver): against the same run without wind-up,
// each satellite's phase falls by omega t / 2 pi cycles (the satellite's own
// term is constant over the minute to within a few milli-cycles), its Doppler
// rises by omega / 2 pi Hz, and the code is untouched.
TEST(PhaseWindup, SpinningAntennaWindsEveryPhaseAndItsDoppler) {
  const GpsTime t0 = GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
  const NavData nav = testing::DefaultBroadcast(t0, t0 + 3600.0);
  EmulatorOptions o;
  o.DisableAllErrors();
  const double omega = 0.3;  // rad/s: 2.9 turns in 60 s
  const SpinningAntenna ant(t0, omega);
  const EmulatorOutput off = Emulate(o, nav, ant, nullptr, t0, t0 + 60.0);
  o.phase_windup = true;
  const EmulatorOutput on = Emulate(o, nav, ant, nullptr, t0, t0 + 60.0);
  std::map<SatId, double> first;
  int n = 0;
  for (size_t k = 0; k < on.obs.epochs.size(); ++k) {
    ASSERT_EQ(on.obs.epochs[k].sats.size(), off.obs.epochs[k].sats.size());
    const double t = on.obs.epochs[k].t - t0;
    for (size_t i = 0; i < on.obs.epochs[k].sats.size(); ++i) {
      const SignalObs& a = on.obs.epochs[k].sats[i].signals[0];
      const SignalObs& b = off.obs.epochs[k].sats[i].signals[0];
      EXPECT_EQ(a.pseudorange_m, b.pseudorange_m);
      const double d = a.phase_cyc - b.phase_cyc;
      const SatId s = on.obs.epochs[k].sats[i].sat;
      if (!first.count(s)) first[s] = d;
      EXPECT_NEAR(d - first[s], -omega * t / (2 * M_PI), 5e-3) << t;
      EXPECT_NEAR(a.doppler_hz - b.doppler_hz, omega / (2 * M_PI), 1e-3);
      ++n;
    }
  }
  EXPECT_GT(n, 300);
}

}  // namespace
}  // namespace gvo::gnss
