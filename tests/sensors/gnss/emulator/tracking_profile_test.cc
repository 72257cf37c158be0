// Stage "tracking" (sensors/gnss/emulator/tracking.h), second part: the tracking model of the
// receiver profiles through the statistics of whole runs: the carrier loop's motion deficit and
// hazard, half cycles, re-acquisition, pull-in, the phase threshold, ADR resets, duty cycling and
// clock jumps. tracking_test.cc has the code lock, its slips and the receiver-wide events.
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

// The carrier loop sees C/N0 - motion_loss_db x min(1, speed / motion_loss_speed_mps): at
// 30 dB-Hz and a 25 dB-Hz phase threshold, a deficit of 7 dB takes every phase at 1 m/s, one of
// 4 dB none, and standing still none either; motion_lock_loss_hz loses the lock at any C/N0
// while moving, so the arcs are geometric with p = 1 - exp(-h dt).
TEST_F(TrackingTest, MotionDeficitAndHazardOfTheCarrierLoop) {
  auto phase_share = [&](const EmulatorOptions& opt, double speed_mps, std::vector<int>* arcs) {
    const MovingAntenna ant(t0_, speed_mps);
    const EmulatorOutput out = Emulate(opt, nav_, ant, nullptr, t0_, t0_ + 3600.0);
    size_t n = 0, with = 0;
    for (const auto& ep : out.obs.epochs)
      for (const auto& so : ep.sats) {
        ++n;
        if (std::isfinite(L1(so).phase_cyc)) ++with;
      }
    if (arcs) *arcs = ClosedArcs(out);
    return double(with) / double(n);
  };
  EmulatorOptions o = ExactTracking(30.0);
  o.tracking.phase_min_cn0_dbhz = 25.0;
  o.tracking.motion_loss_db = 7.0;
  o.tracking.motion_loss_speed_mps = 1.0;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 0.0);
  EXPECT_EQ(phase_share(o, 0.0, nullptr), 1.0);
  o.tracking.motion_loss_db = 4.0;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 1.0);
  // half the deficit at half the speed: 9.8 dB x 0.5 = 4.9 dB keeps the phase, 10.2 x 0.5 does not
  o.tracking.motion_loss_db = 9.8;
  o.tracking.motion_loss_speed_mps = 2.0;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 1.0);
  o.tracking.motion_loss_db = 10.2;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 0.0);
  // the loss hazard sees the deficit too: at 30 dB-Hz with the hazard's midpoint at 26, moving
  // with a 7 dB deficit (23 dB-Hz for the loop, phase threshold off) loses the lock far more often
  EmulatorOptions z = ExactTracking(30.0);
  z.tracking.lock_loss_max_hz = 0.5;
  z.tracking.lock_loss_cn0_dbhz = 26.0;
  z.tracking.reacquire_min_s = z.tracking.reacquire_mean_s = 1.0;
  std::vector<int> standing_arcs, moving_arcs;
  phase_share(z, 0.0, &standing_arcs);
  z.tracking.motion_loss_db = 7.0;
  phase_share(z, 1.0, &moving_arcs);
  ASSERT_FALSE(moving_arcs.empty());
  // hazard 0.5 / (1 + e^2) = 0.060/s standing, 0.5 / (1 + e^-1.5) = 0.41/s moving
  EXPECT_NEAR(Mean(moving_arcs), 1.0 / (1.0 - std::exp(-0.5 / (1.0 + std::exp(-1.5)))), 0.3);
  EXPECT_GT(standing_arcs.empty() ? 1e9 : Mean(standing_arcs), 4.0 * Mean(moving_arcs));
  // the hazard at any C/N0
  EmulatorOptions h = ExactTracking(45.0);
  h.tracking.reacquire_min_s = h.tracking.reacquire_mean_s = 1.0;
  h.tracking.motion_lock_loss_hz = 0.3;
  h.tracking.motion_loss_speed_mps = 1.0;
  std::vector<int> arcs;
  phase_share(h, 1.0, &arcs);
  const double p = 1.0 - std::exp(-0.3);
  ASSERT_GT(arcs.size(), 3000u);
  EXPECT_NEAR(Mean(arcs), 1.0 / p, 0.05 / p);
  EXPECT_EQ(phase_share(h, 0.0, &arcs), 1.0);
  EXPECT_TRUE(arcs.empty());
}

// The half cycle is not resolved before half_cycle_min_s after the restart; with rate 1 it is
// resolved exactly then. With every span shifted and half_cycle_shift_lli, that epoch carries
// LLI bit 0 and the phase loses its half cycle there (the truth's offset goes 0.5 -> 0).
TEST_F(TrackingTest, HalfCycleWaitsItsMinimumAndAFlaggedRemoval) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.half_cycle = true;
  o.tracking.half_cycle_rate = 1.0;
  o.tracking.half_cycle_min_s = 7.0;
  o.tracking.half_cycle_shift_probability = 1.0;
  o.tracking.half_cycle_shift_lli = true;
  const EmulatorOutput out = Run(o, 120.0);
  std::map<SatId, int> age;
  size_t removals = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const SignalObs& s = L1(ep.sats[i]);
      const SatTruth& st = out.truth[k].sats.at(i);
      auto it = age.find(ep.sats[i].sat);
      const int a = it == age.end() ? 0 : it->second + 1;  // epochs (s) since the lock
      age[ep.sats[i].sat] = a;
      if (it == age.end() || a == 0) {
        EXPECT_TRUE(s.phase_lli & kLliSlip);  // the lock itself
      }
      EXPECT_EQ(bool(s.phase_lli & kLliHalfCycle), a < 7) << "age " << a;
      EXPECT_EQ(st.half_cycle_offset_cyc, a < 7 ? 0.5 : 0.0);
      if (a == 7) {
        EXPECT_TRUE(s.phase_lli & kLliSlip);
        ++removals;
      } else if (a > 0) {
        EXPECT_FALSE(s.phase_lli & kLliSlip) << "age " << a;
      }
    }
  }
  EXPECT_GE(removals, 4u);
  // without the flag, the removal is silent
  o.tracking.half_cycle_shift_lli = false;
  const EmulatorOutput quiet = Run(o, 120.0);
  size_t flagged = 0;
  std::map<SatId, int> seen;
  for (const auto& ep : quiet.obs.epochs)
    for (const auto& so : ep.sats) {
      flagged += (L1(so).phase_lli & kLliSlip) ? 1 : 0;
      ++seen[so.sat];
    }
  EXPECT_EQ(flagged, seen.size());  // only each satellite's lock
  // half_cycle_flag false (a phone's RINEX): the same phases, the same shifts in the truth, and
  // no LLI bit 1 anywhere
  o.tracking.half_cycle_flag = false;
  const EmulatorOutput unflagged = Run(o, 120.0);
  ASSERT_EQ(unflagged.obs.epochs.size(), quiet.obs.epochs.size());
  size_t shifted = 0;
  for (size_t k = 0; k < quiet.obs.epochs.size(); ++k) {
    ASSERT_EQ(unflagged.obs.epochs[k].sats.size(), quiet.obs.epochs[k].sats.size());
    for (size_t i = 0; i < quiet.obs.epochs[k].sats.size(); ++i) {
      const SignalObs& a = L1(quiet.obs.epochs[k].sats[i]);
      const SignalObs& b = L1(unflagged.obs.epochs[k].sats[i]);
      EXPECT_EQ(a.phase_cyc, b.phase_cyc);
      EXPECT_EQ(b.phase_lli & kLliHalfCycle, 0);
      EXPECT_EQ(a.phase_lli & kLliSlip, b.phase_lli & kLliSlip);
      shifted += unflagged.truth[k].sats[i].half_cycle_offset_cyc != 0.0;
    }
  }
  EXPECT_GT(shifted, 20u);
}

TEST_F(TrackingTest, ReacquisitionDelayIsTheMinimumPlusAnExponential) {
  EmulatorOptions o = ExactTracking(20.0);
  o.tracking.lock_loss_max_hz = 100.0;  // lost at once after every re-acquisition
  o.tracking.lock_loss_cn0_dbhz = 40.0;
  o.tracking.reacquire_min_s = 2.0;
  o.tracking.reacquire_mean_s = 5.0;
  const EmulatorOutput out = Run(o, 3600.0);
  // gaps of missing phase: delay d = 2 + Exp(3) s from the loss epoch; the
  // phase returns at the first epoch at or after it, so a gap lasts ceil(d)
  // epochs: E = 2 + E[ceil(Exp(3))] = 2 + 1 / (1 - exp(-1/3))
  std::map<SatId, int> run;
  std::vector<int> gaps;
  for (const auto& ep : out.obs.epochs)
    for (const auto& so : ep.sats) {
      int& r = run[so.sat];
      if (!std::isfinite(L1(so).phase_cyc)) {
        if (r >= 0) ++r;
      } else {
        if (r > 0) gaps.push_back(r);
        r = 0;
      }
    }
  ASSERT_GT(gaps.size(), 2000u);
  EXPECT_NEAR(Mean(gaps), 2.0 + 1.0 / (1.0 - std::exp(-1.0 / 3.0)), 0.15);
}

TEST_F(TrackingTest, HalfCycleFlagAndShiftOfExactlyHalfALambda) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.half_cycle = true;
  o.tracking.half_cycle_rate = 0.25;
  o.tracking.half_cycle_shift_probability = 1.0;  // every flagged span is off by half a cycle
  const MovingAntenna ant(t0_, 1.0);
  const EmulatorOutput out = Run(o, 600.0);
  std::map<SatId, int> flagged;
  std::map<SatId, bool> cleared;
  int shifts = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const SignalObs& s = L1(ep.sats[i]);
      const SatTruth& tr = out.truth[k].sats[i];
      const auto* eph = nav_.Find(ep.sats[i].sat, ep.t);
      const RangeSolution rs = SolveRange(*eph, ant.PositionEcef(ep.t), ep.t);
      const double expected = rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s;
      const double offset_m = (s.phase_cyc - tr.ambiguity_cyc) * kLambdaL1_m - expected;
      const bool flag = (s.phase_lli & kLliHalfCycle) != 0;
      if (flag) {
        EXPECT_FALSE(cleared[ep.sats[i].sat]) << "the flag is only set from the (re-)acquisition on";
        ++flagged[ep.sats[i].sat];
        EXPECT_NEAR(offset_m, 0.5 * kLambdaL1_m, 1e-5);
        EXPECT_EQ(tr.half_cycle_offset_cyc, 0.5);
      } else {
        if (!cleared[ep.sats[i].sat]) ++shifts;
        cleared[ep.sats[i].sat] = true;
        EXPECT_NEAR(offset_m, 0.0, 1e-5);
      }
    }
  }
  EXPECT_GT(shifts, 4);
  // flagged epochs per satellite: geometric with mean 1 / rate
  double sum = 0;
  for (const auto& [sat, n] : flagged) sum += n;
  EXPECT_NEAR(sum / flagged.size(), 4.0, 2.5);
}

// The pull-in error of a fresh lock (TrackingOptions::pull_in_*), from two runs that differ only
// in it (its stream is drawn either way): the Doppler offset is minus the error f / lambda, with
// f = sigma exp(-age / settle) x and x a unit first-order Gauss-Markov process, so f divided by
// its envelope has unit variance at every age and the lag-1 correlation exp(-1 / tau) (Gelb,
// Applied Optimal Estimation, 1974, sec. 4.1: the process's conditional mean). The phase offset
// starts from 0 at each restart and grows by the trapezoid of f between epochs, which the
// Doppler offsets give independently. ADR resets at 0.1 per epoch give the many restarts.
TEST_F(TrackingTest, PullInErrorOfAFreshLockHasItsEnvelopeAndCorrelation) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.adr_reset_rate = 0.1;
  const EmulatorOutput off = Run(o, 3600.0);
  o.tracking.pull_in_sigma_mps = 0.05;
  o.tracking.pull_in_tau_s = 1.25;
  o.tracking.pull_in_settle_s = 4.0;
  const EmulatorOutput on = Run(o, 3600.0);
  ASSERT_EQ(on.obs.epochs.size(), off.obs.epochs.size());
  std::map<int, std::vector<double>> x_by_age;            // f / (sigma envelope) per age
  std::vector<std::pair<double, double>> pairs;           // consecutive x of one arc
  std::map<SatId, std::tuple<int, double, double>> last;  // age, f and the phase offset
  double worst_phase = 0.0, worst_truth = 0.0;
  for (size_t k = 0; k < on.obs.epochs.size(); ++k) {
    const auto& a = on.obs.epochs[k];
    const auto& b = off.obs.epochs[k];
    ASSERT_EQ(a.sats.size(), b.sats.size());
    std::map<SatId, std::tuple<int, double, double>> now;
    for (size_t i = 0; i < a.sats.size(); ++i) {
      const SignalObs& sa = L1(a.sats[i]);
      const SignalObs& sb = L1(b.sats[i]);
      ASSERT_EQ(sa.phase_lli, sb.phase_lli);
      const double f = -(sa.doppler_hz - sb.doppler_hz) * kLambdaL1_m;
      const double dphi_m = (sa.phase_cyc - sb.phase_cyc) * kLambdaL1_m;
      worst_truth = std::max(worst_truth, std::fabs(dphi_m - on.truth[k].sats[i].pull_in_phase_m));
      auto it = last.find(a.sats[i].sat);
      int age = 0;
      if (sa.phase_lli & kLliSlip) {
        worst_phase = std::max(worst_phase, std::fabs(dphi_m));  // 0 at the restart
      } else if (it != last.end()) {
        age = std::get<0>(it->second) + 1;
        const double trapezoid = 0.5 * (std::get<1>(it->second) + f);
        worst_phase = std::max(worst_phase, std::fabs(dphi_m - std::get<2>(it->second) - trapezoid));
      } else {
        continue;
      }
      const double x = f / (0.05 * std::exp(-age / 4.0));
      x_by_age[age].push_back(x);
      // (up to 8 s, while the error stands well above the Doppler's numerical noise)
      if (age >= 1 && age <= 8) pairs.push_back({std::get<1>(it->second) / (0.05 * std::exp(-(age - 1) / 4.0)), x});
      now[a.sats[i].sat] = {age, f, dphi_m};
    }
    last = now;
  }
  EXPECT_LT(worst_truth, 1e-6) << "the truth's pull_in_phase_m is the phase offset";
  EXPECT_LT(worst_phase, 1e-6) << "the phase offset is the trapezoid of the Doppler's";
  for (int age : {0, 1, 2, 4}) {
    const auto& v = x_by_age[age];
    ASSERT_GT(v.size(), 2000u) << age;
    double ss = 0;
    for (double x : v) ss += x * x;
    // the standard error of an RMS over n normal samples is RMS / sqrt(2 n), under 2 %
    EXPECT_NEAR(std::sqrt(ss / v.size()), 1.0, 0.06) << "age " << age;
  }
  double sxy = 0, sxx = 0, syy = 0;
  for (const auto& [x, y] : pairs) sxy += x * y, sxx += x * x, syy += y * y;
  ASSERT_GT(pairs.size(), 5000u);
  EXPECT_NEAR(sxy / std::sqrt(sxx * syy), std::exp(-1.0 / 1.25), 0.04);
}

// TrackingOptions::phase_min_cn0_dbhz: with C/N0 from 25 dB-Hz at the horizon to 45 at the zenith
// and no noise, satellites rise through and set through a threshold of 35 dB-Hz over two hours.
// With a re-acquisition delay of exactly 1 s, which has passed long before a satellite comes back
// above, a phase is there exactly when its C/N0 is at or above the threshold: lost at once below it
// (a setting satellite), locked at the first epoch at or above it (a rising one).
TEST_F(TrackingTest, NoPhaseLockBelowTheReceiversThreshold) {
  EmulatorOptions o = ExactTracking(40.0);
  o.cn0_zenith_dbhz = 45.0;
  o.cn0_horizon_dbhz = 25.0;
  o.tracking.phase_min_cn0_dbhz = 35.0;
  o.tracking.reacquire_min_s = o.tracking.reacquire_mean_s = 1.0;
  const EmulatorOutput out = Run(o, 7200.0);
  size_t mismatched = 0, losses = 0, gains = 0;
  std::map<SatId, bool> had;
  for (const auto& ep : out.obs.epochs) {
    std::map<SatId, bool> now;
    for (const auto& so : ep.sats) {
      const SignalObs& s = L1(so);
      const bool phase = std::isfinite(s.phase_cyc);
      EXPECT_TRUE(std::isfinite(s.pseudorange_m));
      if (phase != (s.cn0_dbhz >= 35.0)) ++mismatched;
      auto it = had.find(so.sat);
      if (it != had.end()) {
        losses += it->second && !phase;
        gains += !it->second && phase;
      }
      now[so.sat] = phase;
    }
    had = now;
  }
  EXPECT_EQ(mismatched, 0u);
  EXPECT_GT(losses, 2u) << "satellites setting through the threshold";
  EXPECT_GT(gains, 2u) << "satellites rising through it";
}

TEST_F(TrackingTest, AdrResetsAndDutyCyclingGiveTheConfiguredArcsAndGaps) {
  {
    // resets only: after the first epoch each epoch resets with rate r, mean arc 1 / r
    EmulatorOptions o = ExactTracking(40.0);
    o.tracking.adr_reset_rate = 0.4;
    const std::vector<int> arcs = ClosedArcs(Run(o, 3600.0));
    ASSERT_GT(arcs.size(), 8000u);
    EXPECT_NEAR(Mean(arcs), 2.5, 0.08);
  }
  {
    // duty cycling only: phase missing on the share s of the epochs, every
    // satellite together, and the next phase restarts (LLI bit 0)
    EmulatorOptions o = ExactTracking(40.0);
    o.tracking.duty_cycle_off_share = 0.3;
    const EmulatorOutput out = Run(o, 3600.0);
    size_t off = 0;
    std::map<SatId, bool> was_off;
    for (const auto& ep : out.obs.epochs) {
      size_t missing = 0;
      for (const auto& so : ep.sats) {
        const bool miss = !std::isfinite(L1(so).phase_cyc);
        missing += miss;
        if (!miss && was_off[so.sat]) {
          EXPECT_TRUE(L1(so).phase_lli & kLliSlip);
        }
        was_off[so.sat] = miss;
      }
      EXPECT_TRUE(missing == 0 || missing == ep.sats.size());
      off += missing > 0;
    }
    EXPECT_NEAR(static_cast<double>(off) / out.obs.epochs.size(), 0.3, 0.03);
  }
}

TEST_F(TrackingTest, ClockJumpsEnterCodeAndPhaseAlike) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.clock_jumps_per_hour = 360.0;  // one every 10 s
  o.tracking.clock_jump_max_s = 1e-3;
  const EmulatorOutput out = Run(o, 600.0);
  int jumps = 0;
  std::map<SatId, double> cmc0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& tr = out.truth[k];
    EXPECT_EQ(tr.clock_bias_s, tr.clock_jump_s);  // the receiver clock model is off
    EXPECT_LE(std::fabs(tr.clock_jump_s - (k ? out.truth[k - 1].clock_jump_s : 0.0)), 1e-3);
    if (k > 0 && tr.clock_jump_s != out.truth[k - 1].clock_jump_s) ++jumps;
    for (const auto& so : out.obs.epochs[k].sats) {
      // code minus carrier stays constant across the jumps (no LLI: the phase is continuous)
      const double cmc = L1(so).pseudorange_m - L1(so).phase_cyc * kLambdaL1_m;
      auto it = cmc0.find(so.sat);
      if (it == cmc0.end()) cmc0[so.sat] = cmc;
      else EXPECT_NEAR(cmc, it->second, 1e-3);
    }
  }
  EXPECT_GT(jumps, 30);
  EXPECT_LT(jumps, 95);
}

}  // namespace
}  // namespace gvo::gnss
