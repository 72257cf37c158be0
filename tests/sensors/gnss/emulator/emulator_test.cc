// The emulator as a whole (the driver over its stages, emulator/*_test.cc test each stage):
// exactness with errors off, signs, the receiver clock, mask, occlusion and dropouts, the
// documented error sizes and the options' validation.
#include "sensors/gnss/emulator/emulator.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/wgs84.h"
#include "tests/sensors/gnss/emulator/fixture.h"

namespace gvo::gnss {
namespace {

TEST_F(EmulatorTest, WithEveryErrorOffObservablesAreTheGeometry) {
  EmulatorOptions o;
  o.DisableAllErrors();
  const EmulatorOutput out = Run(o);
  ASSERT_EQ(out.obs.epochs.size(), 121u);
  const MovingAntenna ant(t0_, 1.0);
  double worst_code = 0, worst_phase = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    const auto& tr = out.truth[k];
    EXPECT_EQ(tr.clock_bias_s, 0.0);
    EXPECT_TRUE(tr.t_rx_true == ep.t);
    ASSERT_EQ(ep.sats.size(), tr.sats.size());
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const auto* eph = nav_.Find(ep.sats[i].sat, ep.t);
      const RangeSolution rs = SolveRange(*eph, ant.PositionEcef(ep.t), ep.t);
      const double expected = rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s;
      worst_code = std::max(worst_code, std::fabs(L1(ep.sats[i]).pseudorange_m - expected));
      const double phase_m = (L1(ep.sats[i]).phase_cyc - tr.sats[i].ambiguity_cyc) * kLambdaL1_m;
      worst_phase = std::max(worst_phase, std::fabs(phase_m - expected));
      EXPECT_EQ(L1(ep.sats[i]).phase_lli != 0, k == 0) << "lock is continuous with no errors";
    }
  }
  EXPECT_LT(worst_code, 1e-6);
  // the phase in cycles is around 1.2e8: its double resolution is 1.5e-8 cycles
  EXPECT_LT(worst_phase, 1e-5);
}

TEST_F(EmulatorTest, DopplerIsMinusThePhaseRateAndCodeMinusPhaseIsTwiceTheIonosphere) {
  EmulatorOptions o;
  o.noise.enabled = false;
  o.cycle_slips.enabled = false;
  // the receiver clock's white frequency noise (h0) makes the phase increment over 1 s differ
  // from the instantaneous frequency by ~0.1 m/s, as on a real TCXO: leave it out here
  o.receiver_clock.enabled = false;
  const EmulatorOutput out = Run(o);
  // multipath fades at up to ~1 rad/s of reflection phase: the mean of two Dopplers does not
  // integrate it to 0.02 cycles, so the Doppler check runs on a second emulation without it
  EmulatorOptions o_dopp = o;
  o_dopp.multipath.enabled = false;
  const EmulatorOutput dopp = Run(o_dopp);
  double worst_dopp = 0, worst_cmc = 0;
  int n = 0;
  for (size_t k = 1; k < out.obs.epochs.size(); ++k) {
    const auto& a = dopp.obs.epochs[k - 1];
    const auto& b = dopp.obs.epochs[k];
    std::map<SatId, const SatObs*> prev;
    for (const auto& s : a.sats) prev[s.sat] = &s;
    for (size_t i = 0; i < b.sats.size(); ++i) {
      const auto& s = b.sats[i];
      auto it = prev.find(s.sat);
      if (it == prev.end() || L1(s).phase_lli) continue;
      // RINEX: D = -d(phase)/dt (positive when approaching); the mean of the two epochs'
      // Doppler approximates the phase change over the interval
      const double rate = L1(s).phase_cyc - L1(*it->second).phase_cyc;
      const double mean_d = 0.5 * (L1(s).doppler_hz + L1(*it->second).doppler_hz);
      worst_dopp = std::max(worst_dopp, std::fabs(rate + mean_d));
      ++n;
    }
    // code minus carrier = 2 I + code multipath - phase multipath (noise off)
    const auto& e = out.obs.epochs[k];
    for (size_t i = 0; i < e.sats.size(); ++i) {
      const auto& tr = out.truth[k].sats[i];
      const double cmc = L1(e.sats[i]).pseudorange_m - (L1(e.sats[i]).phase_cyc - tr.ambiguity_cyc) * kLambdaL1_m;
      worst_cmc = std::max(worst_cmc, std::fabs(cmc - (2 * tr.iono_m + tr.mp_code_m - tr.mp_phase_m)));
    }
  }
  EXPECT_GT(n, 500);
  EXPECT_LT(worst_dopp, 0.02);  // cycles: the Doppler rate over 1 s is below 0.02 Hz/s
  EXPECT_LT(worst_cmc, 1e-4);
}

TEST_F(EmulatorTest, ErrorsHaveTheirDocumentedSizes) {
  EmulatorOptions o;
  const EmulatorOutput out = Run(o, 600.0);
  double max_mp_phase = 0, max_iono = 0, min_iono = 1e9, max_tropo = 0;
  double s2_code = 0, s2_phase = 0;
  long n = 0;
  for (const auto& tr : out.truth)
    for (const auto& s : tr.sats) {
      max_mp_phase = std::max(max_mp_phase, std::fabs(s.mp_phase_m));
      max_iono = std::max(max_iono, s.iono_m);
      min_iono = std::min(min_iono, s.iono_m);
      max_tropo = std::max(max_tropo, s.tropo_m);
      s2_code += s.noise_code_m * s.noise_code_m;
      s2_phase += s.noise_phase_m * s.noise_phase_m;
      ++n;
    }
  EXPECT_LT(max_mp_phase, kLambdaL1_m / 4);  // a reflected ray weaker than the direct one
  EXPECT_GT(max_mp_phase, 1e-3);
  EXPECT_GT(min_iono, 0.5);   // Klobuchar's 5 ns night floor times the residual
  EXPECT_LT(max_iono, 40.0);
  EXPECT_GT(max_tropo, 2.3);  // zenith ~2.4 m, 14 m at 10 degrees
  EXPECT_LT(max_tropo, 20.0);
  // thermal noise at 35..48 dB-Hz: code decimetres, phase about a millimetre
  EXPECT_GT(std::sqrt(s2_code / n), 0.2);
  EXPECT_LT(std::sqrt(s2_code / n), 1.5);
  EXPECT_GT(std::sqrt(s2_phase / n), 3e-4);
  EXPECT_LT(std::sqrt(s2_phase / n), 2e-3);
}

TEST_F(EmulatorTest, MaskOcclusionAndDropouts) {
  EmulatorOptions o;
  o.elevation_mask_deg = 15.0;
  o.dropouts = {{30.0, 15.0, 0}, {70.0, 15.0, 2}};
  const SectorOcclusion wall({{0.0, 180.0, 60.0}});  // everything east below 60 degrees
  const EmulatorOutput out = Run(o, 120.0, &wall);
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const double t = out.obs.epochs[k].t - t0_;
    const size_t n = out.obs.epochs[k].sats.size();
    if (t >= 30 && t < 45) {
      EXPECT_EQ(n, 0u) << t;
    }
    if (t >= 70 && t < 85) {
      EXPECT_EQ(n, 2u) << t;
    }
    if (t < 30) {
      EXPECT_GE(n, 4u);
    }
    for (const auto& s : out.truth[k].sats) {
      EXPECT_GE(RadToDeg(s.el_rad), 15.0);
      EXPECT_FALSE(RadToDeg(s.az_rad) <= 180.0 && RadToDeg(s.el_rad) < 60.0) << s.sat.ToString();
    }
    // after a full dropout every satellite comes back with a new lock
    if (t == 45) {
      for (const auto& s : out.obs.epochs[k].sats) EXPECT_TRUE(L1(s).phase_lli & kLliSlip);
    }
  }
}

TEST_F(EmulatorTest, ReceiverClockEntersCodeAndPhaseAlike) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.receiver_clock.enabled = true;
  const EmulatorOutput out = Run(o, 30.0);
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const double cb = kSpeedOfLight_mps * out.truth[k].clock_bias_s;
    EXPECT_NE(cb, 0.0);
    for (size_t i = 0; i < out.obs.epochs[k].sats.size(); ++i) {
      const auto& s = L1(out.obs.epochs[k].sats[i]);
      const auto& tr = out.truth[k].sats[i];
      const double phase_m = (s.phase_cyc - tr.ambiguity_cyc) * kLambdaL1_m;
      EXPECT_NEAR(s.pseudorange_m - phase_m, 0.0, 1e-4);
      // the range itself is at the true reception time, tag minus bias
      EXPECT_NEAR(out.truth[k].t_rx_true - out.obs.epochs[k].t, -out.truth[k].clock_bias_s, 6e-11);
    }
  }
}

// The tcxo_jumps class: the bias stays within +-1 ms, steps by exactly 1 ms,
// and code and phase step together (code minus carrier is continuous), as a
// u-blox receiver reports them; the Doppler does not step.
TEST_F(EmulatorTest, MillisecondClockJumpsEnterCodeAndPhaseAlike) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.receiver_clock.enabled = true;
  o.clock.SetClockClass(ClockClass::kTcxoJumps);
  o.clock.initial_bias_max_s = 1e-3;
  o.clock.initial_drift_sigma = 1e-5;  // 1 ms in 100 s at one sigma
  int jumps = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    o.seeds.base = seed;
    const EmulatorOutput out = Run(o, 600.0);
    std::map<SatId, double> cmc0;
    for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
      const auto& tr = out.truth[k];
      EXPECT_LT(std::fabs(tr.clock_bias_s), 1e-3);
      if (k > 0 && std::fabs(tr.clock_bias_s - out.truth[k - 1].clock_bias_s) > 5e-4) {
        ++jumps;
        EXPECT_NEAR(std::fabs(tr.clock_bias_s - out.truth[k - 1].clock_bias_s - out.truth[k - 1].clock_drift), 1e-3, 1e-6);
      }
      for (const auto& so : out.obs.epochs[k].sats) {
        const double cmc = L1(so).pseudorange_m - L1(so).phase_cyc * kLambdaL1_m;
        auto it = cmc0.find(so.sat);
        if (it == cmc0.end()) {
          cmc0[so.sat] = cmc;
        } else {
          EXPECT_NEAR(cmc, it->second, 1e-3);
          EXPECT_EQ(L1(so).phase_lli & kLliSlip, 0);  // no loss of lock at a clock step
        }
      }
    }
  }
  EXPECT_GE(jumps, 4);
}

TEST(EmulatorOptions, Validation) {
  EmulatorOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.mp_phase_alpha = 1.2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "gnss.errors.multipath.phase_alpha: value 1.2 is out of range [0, 1)");
  o = EmulatorOptions();
  o.use_gps = o.use_galileo = false;
  EXPECT_FALSE(o.IsValid(&why));
  o = EmulatorOptions();
  o.dropouts = {{0.0, -1.0, 0}};
  EXPECT_FALSE(o.IsValid(&why));
}

}  // namespace
}  // namespace gvo::gnss
