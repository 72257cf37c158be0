// Stage "tracking" (sensors/gnss/emulator/tracking.h): the code lock and its slips, the
// receiver-wide events, re-locks and the world's blocked share scaling the fading and the motion
// deficit. tracking_profile_test.cc has the rest of the receiver profiles' tracking model (the
// carrier loop's motion deficit, half cycles, pull-in, ADR resets, duty cycling and clock jumps).
#include "sensors/gnss/emulator/tracking.h"

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/range_model.h"
#include "tests/sensors/gnss/emulator/fixture.h"

namespace gvo::gnss {
namespace {

using TrackingTest = EmulatorTest;

TEST(TrackingUnit, JumpCyclesIsANonZeroIntegerWithinItsBound) {
  Rng rng(3), sign(4);
  int negative = 0, at_bound = 0;
  for (int i = 0; i < 20000; ++i) {
    const int64_t j = emulator::JumpCycles(&rng, sign.Uniform(), 20);
    EXPECT_NE(j, 0);
    EXPECT_LE(std::llabs(j), 20);
    negative += j < 0;
    at_bound += std::llabs(j) == 20;
  }
  EXPECT_NEAR(negative / 20000.0, 0.5, 0.02);
  EXPECT_GT(at_bound, 700);  // 1 in 20
}

// A new lock draws a fresh ambiguity with LLI bit 0; held, with slips off, nothing changes; a
// slip (at a rate of one per epoch) adds 1 to 20 cycles with LLI bit 0.
TEST(TrackingUnit, ANewLockDrawsAnAmbiguityAndASlipAddsCycles) {
  EmulatorOptions o;
  o.cycle_slips.enabled = false;
  emulator::ReceiverEpoch ep;
  emulator::TrackingState st;
  st.ambiguity = Rng(11);
  Rng amb(11);
  emulator::TrackingResult r = emulator::Track(o, ep, 45.0, false, 0.0, 0.0, &st);
  EXPECT_TRUE(r.lli);
  EXPECT_TRUE(st.tracking);
  EXPECT_EQ(st.ambiguity_cyc, amb.UniformInt(-2000000, 2000000));
  const int64_t a0 = st.ambiguity_cyc;
  r = emulator::Track(o, ep, 45.0, false, 0.0, 0.0, &st);
  EXPECT_FALSE(r.lli);
  EXPECT_TRUE(r.phase_valid);
  EXPECT_EQ(st.ambiguity_cyc, a0);
  o.cycle_slips.enabled = true;
  o.slips_per_hour = 3600.0;  // x 10 below weak_cn0_dbhz: every epoch
  int64_t before = st.ambiguity_cyc;
  for (int i = 0; i < 50; ++i) {
    r = emulator::Track(o, ep, o.weak_cn0_dbhz - 1.0, false, 0.0, 0.0, &st);
    EXPECT_TRUE(r.lli);
    const int64_t jump = st.ambiguity_cyc - before;
    EXPECT_TRUE(jump != 0 && std::llabs(jump) <= 20) << jump;
    before = st.ambiguity_cyc;
  }
}

// NLOS switches: from the direct to a reflected path the lock restarts (a new ambiguity, LLI);
// with switch_keeps_lock the ambiguity steps by minus the path's whole cycles, with no LLI.
TEST(TrackingUnit, AnNlosSwitchRestartsOrStepsTheAmbiguity) {
  EmulatorOptions o;
  o.cycle_slips.enabled = false;
  o.nlos.enabled = true;
  emulator::ReceiverEpoch ep;
  emulator::TrackingState st;
  emulator::Track(o, ep, 45.0, false, 0.0, 0.0, &st);
  const int64_t a0 = st.ambiguity_cyc;
  emulator::TrackingResult r = emulator::Track(o, ep, 45.0, true, 3.3, 0.0, &st);
  EXPECT_TRUE(r.lli);
  EXPECT_NE(st.ambiguity_cyc, a0);
  EXPECT_TRUE(st.nlos);
  EXPECT_EQ(st.nlos_excess_m, 3.3);
  o.nlos.switch_keeps_lock = true;
  const int64_t a1 = st.ambiguity_cyc;
  r = emulator::Track(o, ep, 45.0, false, 0.0, 0.0, &st);  // back to the direct path
  EXPECT_FALSE(r.lli);
  EXPECT_EQ(st.ambiguity_cyc, a1 + std::llround(3.3 / kLambdaL1_m));
}

// The receiver-wide draws: two clock-jump and one duty-cycle sample per epoch whatever their
// outcome, no jump at the first epoch; none at all without the tracking model.
TEST(TrackingUnit, ReceiverEventsDrawAFixedNumberPerEpoch) {
  EmulatorOptions o;
  emulator::ReceiverEvents ev{Rng(1), Rng(2)};
  EXPECT_FALSE(ev.Draw(o, 1));
  EXPECT_EQ(ev.duty_cycle.Uniform(), Rng(1).Uniform());  // untouched
  o.tracking.enabled = true;
  o.tracking.clock_jumps_per_hour = 3600.0;  // a jump with probability 1 per 1 s epoch
  o.tracking.duty_cycle_off_share = 0.5;
  emulator::ReceiverEvents a{Rng(1), Rng(2)};
  Rng duty(1), jumps(2);
  for (long k = 0; k < 20; ++k) {
    const double before = a.clock_jump_s;
    const bool off = a.Draw(o, k);
    const double u = jumps.Uniform(), size = jumps.Uniform(-1.0, 1.0);
    EXPECT_EQ(off, duty.Uniform() < 0.5);
    EXPECT_NEAR(a.clock_jump_s - before, k == 0 || !(u < 1.0) ? 0.0 : o.tracking.clock_jump_max_s * size, 1e-15) << k;
  }
}

TEST_F(TrackingTest, LossOfLockIsFlaggedOnEveryNewLockAndEverySlip) {
  EmulatorOptions o;
  o.slips_per_hour = 360.0;  // one slip per satellite every 10 s on average
  const EmulatorOutput out = Run(o, 300.0);
  std::map<SatId, int64_t> last_amb;
  std::map<SatId, size_t> last_epoch;
  int slips = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const SatId id = ep.sats[i].sat;
      const int64_t amb = out.truth[k].sats[i].ambiguity_cyc;
      const bool lli = L1(ep.sats[i]).phase_lli & kLliSlip;
      const bool continuous = last_epoch.count(id) && last_epoch[id] + 1 == k;
      if (!continuous) {
        EXPECT_TRUE(lli) << "new lock of " << id.ToString() << " without LLI";
      }
      if (continuous && amb != last_amb[id]) {
        EXPECT_TRUE(lli) << "slip of " << id.ToString() << " without LLI";
        ++slips;
      }
      if (continuous && lli) {
        EXPECT_NE(amb, last_amb[id]);
      }
      last_amb[id] = amb;
      last_epoch[id] = k;
    }
  }
  EXPECT_GT(slips, 100);
}

TEST_F(TrackingTest, LogisticLossOfLockGivesAGeometricArcLength) {
  // At a constant C/N0 the loss hazard h = max / (1 + exp((C/N0 - c50) / w))
  // is constant, so an epoch in lock (after the first) loses lock with
  // p = 1 - exp(-h dt): the arc length is geometric with mean 1 / p.
  EmulatorOptions o = ExactTracking(30.0);
  o.tracking.lock_loss_max_hz = 0.6;
  o.tracking.lock_loss_cn0_dbhz = 31.0;
  o.tracking.lock_loss_width_db = 2.0;
  o.tracking.reacquire_min_s = o.tracking.reacquire_mean_s = 1.0;  // back at the next epoch
  const double h = 0.6 / (1.0 + std::exp((30.0 - 31.0) / 2.0));
  const double p = 1.0 - std::exp(-h);
  const EmulatorOutput out = Run(o, 3600.0);
  const std::vector<int> arcs = ClosedArcs(out);
  ASSERT_GT(arcs.size(), 3000u);
  // the standard error of the mean is sqrt(1 - p) / p / sqrt(n), under 1.5 %
  EXPECT_NEAR(Mean(arcs), 1.0 / p, 0.05 / p) << arcs.size() << " arcs";
  // code and Doppler stay while the phase is lost; the phase is missing on
  // exactly one epoch per loss (re-acquisition after 1 s)
  size_t missing = 0, total = 0;
  for (const auto& ep : out.obs.epochs)
    for (const auto& so : ep.sats) {
      ++total;
      EXPECT_TRUE(std::isfinite(L1(so).pseudorange_m));
      EXPECT_TRUE(std::isfinite(L1(so).doppler_hz));
      if (!std::isfinite(L1(so).phase_cyc)) ++missing;
    }
  // share missing = 1 / (mean arc + 1)
  EXPECT_NEAR(static_cast<double>(missing) / total, p / (1.0 + p), 0.01);
}

TEST_F(TrackingTest, RelocksWithinTheIntervalAndSilentRestartsAfterAGap) {
  // At a constant hazard a share relock_share of the losses lock again within
  // the interval (the phase is there at the next epoch with LLI bit 0 and a
  // new ambiguity); the others leave the phase missing, and of the restarts
  // after a missing phase only restart_lli_share carry LLI bit 0. Either way
  // the ambiguity is new (the truth's), so a silent restart is seen only by its gap.
  for (const double relock : {0.0, 0.5}) {
    for (const double flagged : {0.0, 0.3, 1.0}) {
      EmulatorOptions o = ExactTracking(30.0);
      o.tracking.lock_loss_max_hz = 0.6;
      o.tracking.lock_loss_cn0_dbhz = 31.0;
      o.tracking.reacquire_min_s = o.tracking.reacquire_mean_s = 1.0;
      o.tracking.relock_share = relock;
      o.tracking.restart_lli_share = flagged;
      const EmulatorOutput out = Run(o, 3600.0);
      struct Prev {
        bool valid = false;
        int64_t ambiguity = 0;
      };
      std::map<SatId, Prev> prev;
      size_t relocks = 0, gaps_opened = 0, returns = 0, returns_flagged = 0, returns_same_ambiguity = 0;
      size_t relocks_same_ambiguity = 0;
      for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
        const auto& ep = out.obs.epochs[k];
        std::map<SatId, Prev> next;
        for (size_t i = 0; i < ep.sats.size(); ++i) {
          const SignalObs& s = L1(ep.sats[i]);
          const SatTruth& st = out.truth[k].sats.at(i);
          ASSERT_EQ(st.sat, ep.sats[i].sat);
          const bool valid = std::isfinite(s.phase_cyc);
          const bool bit0 = s.phase_lli & kLliSlip;
          auto it = prev.find(ep.sats[i].sat);
          if (it != prev.end()) {
            if (it->second.valid && valid && bit0) {
              ++relocks;
              if (st.ambiguity_cyc == it->second.ambiguity) ++relocks_same_ambiguity;
            }
            if (it->second.valid && !valid) ++gaps_opened;
            if (!it->second.valid && valid) {
              ++returns;
              if (bit0) ++returns_flagged;
              if (st.ambiguity_cyc == it->second.ambiguity) ++returns_same_ambiguity;
            }
          }
          // a missing phase keeps the last ambiguity seen, to compare the return with
          next[ep.sats[i].sat] = {valid, valid || it == prev.end() ? st.ambiguity_cyc : it->second.ambiguity};
        }
        prev.swap(next);
      }
      const size_t losses = relocks + gaps_opened;
      ASSERT_GT(losses, 2000u) << relock << " " << flagged;
      // binomial standard errors: under 1.2 % (losses) and 1.1 % (returns)
      EXPECT_NEAR(double(relocks) / double(losses), relock, 0.045) << relocks << " of " << losses;
      ASSERT_GT(returns, 1000u);
      EXPECT_NEAR(double(returns_flagged) / double(returns), flagged, 0.045) << returns_flagged << " of " << returns;
      // the re-acquisition draws a jump in +-1000 cycles: hardly ever the old ambiguity
      EXPECT_LE(relocks_same_ambiguity, relocks / 100 + 1);
      EXPECT_LE(returns_same_ambiguity, returns / 100 + 1);
    }
  }
}

// clutter_ref_share r: the fading and the motion deficit scale with the epoch's blocked share b
// as b / r. The second derivation: b counted from the open-sky run's geometry (the satellites
// above the mask, and those of them in the wall's sector). A wall over the whole eastern half;
// at 30 dB-Hz, a 25 dB-Hz phase threshold, a 10 dB deficit and r = 0.8, the loop's C/N0 is
// 30 - 12.5 b, so the phase is there exactly at the epochs with b <= 0.4 (re-acquisition at once).
// In open sky there is neither deficit nor fading; with r = 0 both have their full size.
TEST_F(TrackingTest, TheWorldsBlockedShareScalesTheFadingAndTheMotionDeficit) {
  EmulatorOptions o = ExactTracking(30.0);
  o.tracking.phase_min_cn0_dbhz = 25.0;
  o.tracking.motion_loss_db = 10.0;
  o.tracking.reacquire_min_s = o.tracking.reacquire_mean_s = 0.0;
  o.tracking.clutter_ref_share = 0.8;
  const double duration_s = 3600.0;
  const EmulatorOutput open = Run(o, duration_s);
  std::vector<double> b;  // per epoch, from the open sky's satellites
  size_t n_open = 0, with_open = 0;
  for (size_t k = 0; k < open.truth.size(); ++k) {
    int east = 0;
    for (const auto& st : open.truth[k].sats) {
      const double az = std::fmod(RadToDeg(st.az_rad) + 360.0, 360.0);
      east += az < 180.0;
    }
    b.push_back(open.truth[k].sats.empty() ? 0.0 : double(east) / double(open.truth[k].sats.size()));
    for (const auto& so : open.obs.epochs[k].sats) {
      ++n_open;
      with_open += std::isfinite(L1(so).phase_cyc);
    }
  }
  EXPECT_EQ(with_open, n_open);  // open sky: no deficit
  const SectorOcclusion wall({{0.0, 180.0, 90.0}});
  const EmulatorOutput walled = Run(o, duration_s, &wall);
  ASSERT_EQ(walled.obs.epochs.size(), b.size());
  int checked = 0, without = 0;
  for (size_t k = 0; k < b.size(); ++k) {
    if (std::abs(b[k] - 0.4) < 1e-9 || walled.obs.epochs[k].sats.empty()) continue;
    for (const auto& so : walled.obs.epochs[k].sats) {
      EXPECT_EQ(std::isfinite(L1(so).phase_cyc), b[k] <= 0.4) << "epoch " << k << " b " << b[k];
      ++checked;
      without += b[k] > 0.4;
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_GT(without, 1000);  // both cases occur
  EXPECT_LT(without, checked - 1000);
  // the hazard at any C/N0 while moving: none in open sky
  EmulatorOptions h = ExactTracking(45.0);
  h.tracking.motion_lock_loss_hz = 0.3;
  h.tracking.clutter_ref_share = 0.4;
  EXPECT_TRUE(ClosedArcs(Run(h, 600.0)).empty());
  EXPECT_FALSE(ClosedArcs(Run(h, 600.0, &wall)).empty());
  // the fading: 5 dB at r, none in open sky, linear in 1 / r, the full size with r = 0
  EmulatorOptions f = ExactTracking(30.0);
  f.tracking.fading_sigma_db = 5.0;
  f.tracking.clutter_ref_share = 0.4;
  for (const auto& ep : Run(f, 600.0).obs.epochs)
    for (const auto& so : ep.sats) EXPECT_EQ(L1(so).cn0_dbhz, 30.0);
  const EmulatorOutput at_04 = Run(f, 600.0, &wall);
  f.tracking.clutter_ref_share = 0.8;
  const EmulatorOutput at_08 = Run(f, 600.0, &wall);
  f.tracking.clutter_ref_share = 0.0;
  const EmulatorOutput full = Run(f, 600.0, &wall);
  int faded = 0;
  for (size_t k = 0; k < at_04.obs.epochs.size(); ++k)
    for (size_t j = 0; j < at_04.obs.epochs[k].sats.size(); ++j) {
      const double d04 = L1(at_04.obs.epochs[k].sats[j]).cn0_dbhz - 30.0;
      EXPECT_NEAR(d04, 2.0 * (L1(at_08.obs.epochs[k].sats[j]).cn0_dbhz - 30.0), 1e-9);
      EXPECT_NEAR(d04, b[k] / 0.4 * (L1(full.obs.epochs[k].sats[j]).cn0_dbhz - 30.0), 1e-9);
      faded += std::abs(d04) > 0.5;
    }
  EXPECT_GT(faded, 100);
}

}  // namespace
}  // namespace gvo::gnss
