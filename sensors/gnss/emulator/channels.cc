#include "sensors/gnss/emulator/channels.h"

#include <cmath>

namespace gvo::gnss::emulator {

namespace {

// Seeds the streams of one channel (satellite index idx).
void SeedChannel(const EmulatorOptions& opt, uint64_t idx, SatChannel* ch) {
  const StreamSeeds& seeds = opt.seeds;
  Rng orbit_rng(DeriveSeed(seeds.Seed("orbit"), idx));
  // broadcast orbit errors vary over hours (the 12 h orbit and the 2 h upload cycle)
  ch->truth.orbit_r = SmoothProcess(&orbit_rng, opt.orbit_radial_sigma_m, 7200.0, 43200.0);
  ch->truth.orbit_a = SmoothProcess(&orbit_rng, opt.orbit_along_sigma_m, 7200.0, 43200.0);
  ch->truth.orbit_c = SmoothProcess(&orbit_rng, opt.orbit_cross_sigma_m, 7200.0, 43200.0);
  Rng clock_rng(DeriveSeed(seeds.Seed("satellite_clock"), idx));
  ch->truth.clock = SmoothProcess(&clock_rng, opt.sat_clock_sigma_m, 3600.0, 43200.0);
  Rng iono_rng(DeriveSeed(seeds.Seed("ionosphere"), idx));
  // the line-of-sight residual changes as the pierce point crosses ionospheric structure
  // of hundreds of km: tens of minutes to hours
  ch->propagation.iono = SmoothProcess(&iono_rng, opt.iono_residual_sat_fraction, 1800.0, 7200.0);
  Rng mp_rng(DeriveSeed(seeds.Seed("multipath"), idx));
  ch->multipath.code = SmoothProcess(&mp_rng, opt.mp_code_sigma_m, opt.mp_period_min_s, opt.mp_period_max_s);
  ch->multipath.phase = SmoothProcess(&mp_rng, 1.0, opt.mp_period_min_s, opt.mp_period_max_s);
  ch->multipath.phase0 = mp_rng.Uniform(0.0, 2.0 * M_PI);
  ch->signal.noise = Rng(DeriveSeed(seeds.Seed("noise"), idx));
  ch->tracking.slips = Rng(DeriveSeed(seeds.Seed("cycle_slips"), idx));
  ch->tracking.ambiguity = Rng(DeriveSeed(seeds.Seed("ambiguity"), idx));
  if (!opt.tracking.enabled) return;
  const TrackingOptions& tk = opt.tracking;
  Rng fading_rng(DeriveSeed(seeds.Seed("fading"), idx));
  ch->signal.fading = SmoothProcess(&fading_rng, tk.fading_sigma_db, tk.fading_period_min_s, tk.fading_period_max_s);
  TrackingState& ts = ch->tracking;
  ts.loss_of_lock = Rng(DeriveSeed(seeds.Seed("loss_of_lock"), idx));
  ts.half_cycle = Rng(DeriveSeed(seeds.Seed("half_cycle"), idx));
  ts.undetected_slips = Rng(DeriveSeed(seeds.Seed("undetected_slips"), idx));
  ts.adr_resets = Rng(DeriveSeed(seeds.Seed("adr_resets"), idx));
  ts.pull_in = Rng(DeriveSeed(seeds.Seed("pull_in"), idx));
  ts.lli_reports = Rng(DeriveSeed(seeds.Seed("lli_reports"), idx));
}

Atmosphere MakeAtmosphere(const EmulatorOptions& opt, const NavData& nav) {
  Atmosphere atm;
  atm.saastamoinen = opt.tropo_truth == TropoTruth::kSaastamoinenGmf;
  atm.tec_truth = opt.iono_truth == IonoTruth::kTecField;
  Rng tropo_rng(opt.seeds.Seed("troposphere"));
  atm.tropo_wet = SmoothProcess(&tropo_rng, opt.tropo_wet_residual_sigma_m, 3600.0, 21600.0);
  Rng iono_rng(opt.seeds.Seed("ionosphere"));
  atm.iono_common = SmoothProcess(&iono_rng, opt.iono_residual_fraction, 3600.0, 14400.0);
  if (atm.tec_truth) {
    Rng tec_rng(opt.seeds.Seed("tec_waves"));
    atm.tec = TecField(opt.tec_field, &tec_rng);
  }
  atm.klobuchar = nav.gps_iono.valid ? nav.gps_iono : KlobucharParams{};
  return atm;
}

}  // namespace

std::map<SatId, SatChannel> MakeChannels(const EmulatorOptions& opt, const NavData& nav) {
  std::map<SatId, SatChannel> channels;
  for (const auto& e : nav.ephemerides) {
    if (e.health != 0) continue;
    if (e.sat.sys == System::kGps && !opt.use_gps) continue;
    if (e.sat.sys == System::kGalileo && !opt.use_galileo) continue;
    if (e.sat.sys != System::kGps && e.sat.sys != System::kGalileo) continue;
    channels[e.sat].truth.ephs.push_back(&e);
  }
  for (auto& [sat, ch] : channels) {
    ch.sat = sat;
    if (opt.orbit_truth == OrbitTruth::kBlend) ch.truth.blend_sets = SetsByToe(ch.truth.ephs);
    SeedChannel(opt, static_cast<uint64_t>(sat.Index()), &ch);
  }
  return channels;
}

ReceiverStreams::ReceiverStreams(const EmulatorOptions& opt, const NavData& nav)
    : clock(opt.clock, Rng(opt.seeds.Seed("receiver_clock"))),
      atmosphere(MakeAtmosphere(opt, nav)),
      events{Rng(opt.seeds.Seed("duty_cycle")), Rng(opt.seeds.Seed("clock_jumps"))} {}

}  // namespace gvo::gnss::emulator
