// Stage "channels" (sensors/gnss/emulator/channels.h): which satellites get a channel, and that
// every stream is seeded from its own name (and the satellite's index), so that a seed moves
// only its own stream's samples.
#include "sensors/gnss/emulator/channels.h"

#include <cmath>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "sensors/gnss/emulator/receiver_profile.h"
#include "sensors/gnss/rinex/rinex.h"
#include "tests/sensors/gnss/emulator/fixture.h"

namespace gvo::gnss {
namespace {

using ChannelsTest = EmulatorTest;

// One channel per healthy satellite of the used systems, in SatId order, holding that
// satellite's sets in the navigation file's order.
TEST_F(ChannelsTest, OneChannelPerHealthySatelliteOfTheUsedSystems) {
  ASSERT_FALSE(nav_.ephemerides.empty());
  const SatId sick = nav_.ephemerides.front().sat;
  for (auto& e : nav_.ephemerides)
    if (e.sat == sick) e.health = 1;
  EmulatorOptions o;
  o.use_galileo = false;
  const std::map<SatId, emulator::SatChannel> channels = emulator::MakeChannels(o, nav_);
  std::map<SatId, std::vector<const KeplerEphemeris*>> expected;
  for (const auto& e : nav_.ephemerides)
    if (e.health == 0 && e.sat.sys == System::kGps) expected[e.sat].push_back(&e);
  ASSERT_GT(expected.size(), 20u);
  ASSERT_EQ(channels.size(), expected.size());
  for (const auto& [sat, ch] : channels) {
    EXPECT_EQ(ch.sat, sat);
    EXPECT_NE(sat, sick);
    EXPECT_EQ(ch.truth.ephs, expected.at(sat));
    EXPECT_TRUE(ch.truth.blend_sets.empty());  // only with OrbitTruth::kBlend
    EXPECT_FALSE(ch.tracking.tracking);
  }
}

// A satellite's stream is Rng(DeriveSeed(StreamSeeds::Seed(name), SatId::Index())): the first
// samples of the channel's generators are those of generators seeded so here. The multipath
// stream draws the code process, the phase wander and then the ground ray's phase offset.
TEST_F(ChannelsTest, EachStreamIsSeededFromItsNameAndTheSatellitesIndex) {
  EmulatorOptions o;
  o.seeds.base = 7;
  o.seeds.overrides["ambiguity"] = 1234;
  const auto channels = emulator::MakeChannels(o, nav_);
  ASSERT_FALSE(channels.empty());
  for (const auto& [sat, c] : channels) {
    emulator::SatChannel ch = c;  // the generators advance as they draw
    const uint64_t idx = static_cast<uint64_t>(sat.Index());
    auto stream = [&](const char* name) { return Rng(DeriveSeed(o.seeds.Seed(name), idx)); };
    EXPECT_EQ(ch.signal.noise.Normal(), stream("noise").Normal());
    EXPECT_EQ(ch.tracking.slips.Uniform(), stream("cycle_slips").Uniform());
    Rng amb(DeriveSeed(SplitMix64(1234), idx));
    EXPECT_EQ(ch.tracking.ambiguity.UniformInt(-5, 5000), amb.UniformInt(-5, 5000));
    Rng mp = stream("multipath");
    const SmoothProcess code(&mp, o.mp_code_sigma_m, o.mp_period_min_s, o.mp_period_max_s);
    const SmoothProcess phase(&mp, 1.0, o.mp_period_min_s, o.mp_period_max_s);
    EXPECT_EQ(ch.multipath.phase0, mp.Uniform(0.0, 2.0 * M_PI));
    EXPECT_EQ(ch.multipath.code.Value(33.0), code.Value(33.0));
    EXPECT_EQ(ch.multipath.phase.Value(33.0), phase.Value(33.0));
    Rng orbit = stream("orbit");
    const SmoothProcess radial(&orbit, o.orbit_radial_sigma_m, 7200.0, 43200.0);
    EXPECT_EQ(ch.truth.orbit_r.Value(100.0), radial.Value(100.0));
    // the tracking model is off: its generators are the unseeded default
    EXPECT_EQ(ch.tracking.loss_of_lock.Uniform(), Rng().Uniform());
    EXPECT_TRUE(ch.signal.fading.empty());
  }
  o.tracking.enabled = true;
  for (const auto& [sat, c] : emulator::MakeChannels(o, nav_)) {
    emulator::SatChannel ch = c;
    const uint64_t idx = static_cast<uint64_t>(sat.Index());
    EXPECT_EQ(ch.tracking.loss_of_lock.Uniform(), Rng(DeriveSeed(o.seeds.Seed("loss_of_lock"), idx)).Uniform());
    EXPECT_EQ(ch.tracking.pull_in.Normal(), Rng(DeriveSeed(o.seeds.Seed("pull_in"), idx)).Normal());
  }
}

// The receiver-wide streams are seeded by their names alone; the TEC field only when used.
TEST_F(ChannelsTest, ReceiverStreamsAreSeededByTheirNames) {
  EmulatorOptions o;
  o.tracking.enabled = true;
  emulator::ReceiverStreams rx(o, nav_);
  EXPECT_EQ(rx.events.duty_cycle.Uniform(), Rng(o.seeds.Seed("duty_cycle")).Uniform());
  EXPECT_EQ(rx.events.clock_jumps.Uniform(), Rng(o.seeds.Seed("clock_jumps")).Uniform());
  EXPECT_EQ(rx.events.clock_jump_s, 0.0);
  Rng tropo(o.seeds.Seed("troposphere"));
  EXPECT_EQ(rx.atmosphere.tropo_wet.Value(500.0),
            SmoothProcess(&tropo, o.tropo_wet_residual_sigma_m, 3600.0, 21600.0).Value(500.0));
  EXPECT_FALSE(rx.atmosphere.saastamoinen);
  EXPECT_FALSE(rx.atmosphere.tec_truth);
  EXPECT_EQ(rx.atmosphere.klobuchar.valid, nav_.gps_iono.valid);
}

TEST_F(ChannelsTest, SameSeedSameBytesAndStreamsAreIndependent) {
  EmulatorOptions o;
  const EmulatorOutput a = Run(o, 60.0), b = Run(o, 60.0);
  EmulatorOptions o2 = o;
  o2.seeds.overrides["noise"] = 99;
  const EmulatorOutput c = Run(o2, 60.0);
  ASSERT_EQ(a.obs.epochs.size(), c.obs.epochs.size());
  bool code_differs = false;
  for (size_t k = 0; k < a.obs.epochs.size(); ++k) {
    ASSERT_EQ(a.obs.epochs[k].sats.size(), b.obs.epochs[k].sats.size());
    for (size_t i = 0; i < a.obs.epochs[k].sats.size(); ++i) {
      const auto& x = L1(a.obs.epochs[k].sats[i]);
      const auto& y = L1(b.obs.epochs[k].sats[i]);
      EXPECT_EQ(x.pseudorange_m, y.pseudorange_m);
      EXPECT_EQ(x.phase_cyc, y.phase_cyc);
      EXPECT_EQ(x.doppler_hz, y.doppler_hz);
      EXPECT_EQ(x.cn0_dbhz, y.cn0_dbhz);
    }
    ASSERT_EQ(a.truth[k].sats.size(), c.truth[k].sats.size());
    EXPECT_EQ(a.truth[k].clock_bias_s, c.truth[k].clock_bias_s);
    for (size_t i = 0; i < a.truth[k].sats.size(); ++i) {
      const auto& x = a.truth[k].sats[i];
      const auto& z = c.truth[k].sats[i];
      // every other stream is untouched by the noise seed
      EXPECT_EQ(x.mp_code_m, z.mp_code_m);
      EXPECT_EQ(x.mp_phase_m, z.mp_phase_m);
      EXPECT_EQ(x.iono_m, z.iono_m);
      EXPECT_EQ(x.tropo_m, z.tropo_m);
      EXPECT_EQ(x.sat_clock_error_m, z.sat_clock_error_m);
      EXPECT_EQ(x.orbit_error_los_m, z.orbit_error_los_m);
      EXPECT_EQ(x.ambiguity_cyc, z.ambiguity_cyc);
      code_differs |= x.noise_code_m != z.noise_code_m;
    }
  }
  EXPECT_TRUE(code_differs);
}

TEST_F(ChannelsTest, ProfilesAreDeterministicAndTheirStreamsIndependent) {
  for (const std::string& name : ReceiverProfileNames()) {
    SCOPED_TRACE(name);
    EmulatorOptions o;
    ASSERT_TRUE(ApplyReceiverProfile(name, &o));
    std::string why;
    ASSERT_TRUE(o.IsValid(&why)) << why;
    EXPECT_EQ(FormatRinexObs(Run(o, 300.0).obs), FormatRinexObs(Run(o, 300.0).obs));
  }
  // survey is the defaults, byte for byte
  EmulatorOptions survey;
  ASSERT_TRUE(ApplyReceiverProfile("survey", &survey));
  EXPECT_EQ(FormatRinexObs(Run(survey, 120.0).obs), FormatRinexObs(Run(EmulatorOptions(), 120.0).obs));
  EmulatorOptions bad;
  EXPECT_FALSE(ApplyReceiverProfile("m8t", &bad));
  // another half-cycle seed moves only the half-cycle flags and offsets, and the LLI bit 0
  // that ublox sets where a half cycle is removed (half_cycle_shift_lli)
  EmulatorOptions a;
  ApplyReceiverProfile("ublox", &a);
  EmulatorOptions b = a;
  b.seeds.overrides["half_cycle"] = 77;
  const EmulatorOutput x = Run(a, 300.0), y = Run(b, 300.0);
  ASSERT_EQ(x.obs.epochs.size(), y.obs.epochs.size());
  bool flags_differ = false;
  size_t removals_flagged = 0;
  std::map<SatId, int> prev_x, prev_y;  // the previous epoch's LLI of each run
  for (size_t k = 0; k < x.obs.epochs.size(); ++k) {
    ASSERT_EQ(x.obs.epochs[k].sats.size(), y.obs.epochs[k].sats.size());
    std::map<SatId, int> now_x, now_y;
    for (size_t i = 0; i < x.obs.epochs[k].sats.size(); ++i) {
      const SatId sat = x.obs.epochs[k].sats[i].sat;
      const SignalObs &p = L1(x.obs.epochs[k].sats[i]), &q = L1(y.obs.epochs[k].sats[i]);
      EXPECT_EQ(p.pseudorange_m, q.pseudorange_m);
      EXPECT_EQ(p.cn0_dbhz, q.cn0_dbhz);
      EXPECT_EQ(std::isfinite(p.phase_cyc), std::isfinite(q.phase_cyc));
      if ((p.phase_lli & kLliSlip) != (q.phase_lli & kLliSlip)) {
        // the run with the bit resolved its half cycle here: bit 1 set before, clear now
        const bool in_x = p.phase_lli & kLliSlip;
        const SignalObs& r = in_x ? p : q;
        const std::map<SatId, int>& before = in_x ? prev_x : prev_y;
        auto it = before.find(sat);
        ASSERT_NE(it, before.end());
        EXPECT_TRUE(it->second & kLliHalfCycle);
        EXPECT_FALSE(r.phase_lli & kLliHalfCycle);
        ++removals_flagged;
      }
      EXPECT_EQ(x.truth[k].sats[i].ambiguity_cyc, y.truth[k].sats[i].ambiguity_cyc);
      flags_differ |= (p.phase_lli & kLliHalfCycle) != (q.phase_lli & kLliHalfCycle);
      now_x[sat] = p.phase_lli;
      now_y[sat] = q.phase_lli;
    }
    prev_x.swap(now_x);
    prev_y.swap(now_y);
  }
  EXPECT_TRUE(flags_differ);
  EXPECT_GT(removals_flagged, 0u);
}

}  // namespace
}  // namespace gvo::gnss
