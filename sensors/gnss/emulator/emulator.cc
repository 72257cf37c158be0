#include "sensors/gnss/emulator/emulator.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/emulator/channels.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::gnss {

const char* const kStreamNames[9] = {"receiver_clock", "orbit",     "satellite_clock",
                                     "troposphere",    "ionosphere", "multipath",
                                     "noise",          "cycle_slips", "ambiguity"};
const char* const kTrackingStreamNames[9] = {"fading",      "loss_of_lock", "half_cycle", "undetected_slips",
                                             "adr_resets",  "duty_cycle",   "clock_jumps", "pull_in",
                                             "lli_reports"};
const char* const kTruthStreamNames[1] = {"tec_waves"};

const std::vector<std::string>& TropoTruthNames() {
  static const std::vector<std::string> k = {"unb3m_niell", "saastamoinen_gmf"};
  return k;
}
const std::vector<std::string>& IonoTruthNames() {
  static const std::vector<std::string> k = {"klobuchar", "tec_field"};
  return k;
}
const std::vector<std::string>& OrbitTruthNames() {
  static const std::vector<std::string> k = {"nearest_set", "blend"};
  return k;
}

uint64_t StreamSeeds::Seed(const std::string& stream) const {
  auto it = overrides.find(stream);
  if (it != overrides.end()) return SplitMix64(it->second);
  return DeriveSeed(base, stream);
}

void EmulatorOptions::DisableAllErrors() {
  for (ErrorSwitch* s : {&receiver_clock, &orbit, &satellite_clock, &troposphere, &ionosphere,
                         &multipath, &noise, &cycle_slips})
    s->enabled = false;
  tracking.enabled = false;  // an exact receiver keeps its phase lock
  nlos.enabled = false;      // and sees only direct rays
  cabin = CabinOptions{};    // in the open
  phase_windup = false;
}

void TrackingOptions::Check(Checker c) const {
  c.Range("fading_sigma_db", fading_sigma_db, "[0, 30]");
  c.Range("fading_period_min_s", fading_period_min_s, "(0, 86400]");
  c.Range("fading_period_max_s", fading_period_max_s, "(0, 86400]");
  c.Require("fading_period_max_s", fading_period_max_s >= fading_period_min_s, "expected at least fading_period_min_s");
  c.Range("fading_speed_ref_mps", fading_speed_ref_mps, "[0, 100]");
  c.Range("fading_time_rate", fading_time_rate, "[0, 1]");
  c.Range("motion_loss_db", motion_loss_db, "[0, 30]");
  c.Range("motion_lock_loss_hz", motion_lock_loss_hz, "[0, 100]");
  c.Range("motion_loss_speed_mps", motion_loss_speed_mps, "(0, 100]");
  c.Require("clutter_ref_share", clutter_ref_share == 0.0 || (clutter_ref_share >= 0.05 && clutter_ref_share <= 1.0),
            "expected 0 (off) or a share in [0.05, 1]");
  c.Range("lock_loss_max_hz", lock_loss_max_hz, "[0, 100]");
  c.Range("lock_loss_cn0_dbhz", lock_loss_cn0_dbhz, "[0, 60]");
  c.Range("lock_loss_width_db", lock_loss_width_db, "(0, 20]");
  c.Range("reacquire_min_s", reacquire_min_s, "[0, 3600]");
  c.Range("reacquire_mean_s", reacquire_mean_s, "[0, 3600]");
  c.Require("reacquire_mean_s", reacquire_mean_s >= reacquire_min_s, "expected at least reacquire_min_s");
  c.Range("phase_min_cn0_dbhz", phase_min_cn0_dbhz, "[0, 60]");
  c.Range("pull_in_sigma_mps", pull_in_sigma_mps, "[0, 10]");
  c.Range("pull_in_tau_s", pull_in_tau_s, "(0, 3600]");
  c.Range("pull_in_settle_s", pull_in_settle_s, "(0, 3600]");
  c.Range("relock_share", relock_share, "[0, 1]");
  c.Range("restart_lli_share", restart_lli_share, "[0, 1]");
  c.Range("half_cycle_min_s", half_cycle_min_s, "[0, 3600]");
  c.Range("half_cycle_rate", half_cycle_rate, "(0, 1]");
  c.Range("half_cycle_shift_probability", half_cycle_shift_probability, "[0, 1]");
  c.Range("undetected_slip_rate", undetected_slip_rate, "[0, 1]");
  c.Range("adr_reset_rate", adr_reset_rate, "[0, 1]");
  c.Range("duty_cycle_off_share", duty_cycle_off_share, "[0, 1)");
  c.Range("clock_jumps_per_hour", clock_jumps_per_hour, "[0, 3600]");
  c.Range("clock_jump_max_s", clock_jump_max_s, "[0, 0.01]");
}

bool TrackingOptions::IsValid(std::string* why) const { return IsValidBy(*this, "tracking", why); }

void NlosOptions::Check(Checker c) const { c.Range("reflection_loss_db", reflection_loss_db, "[0, 40]"); }

bool NlosOptions::IsValid(std::string* why) const { return IsValidBy(*this, "nlos", why); }

void CabinOptions::Check(Checker c) const {
  c.Range("roof_loss_db", roof_loss_db, "[0, 60]");
  c.Range("glass_loss_db", glass_loss_db, "[0, 30]");
  c.Range("windshield_half_width_deg", windshield_half_width_deg, "[0, 180]");
  c.Range("windshield_top_deg", windshield_top_deg, "[-90, 90]");
  c.Range("window_top_deg", window_top_deg, "[-90, 90]");
}

bool CabinOptions::IsValid(std::string* why) const { return IsValidBy(*this, "cabin", why); }

void EmulatorOptions::Check(Checker c) const {
  c.Range("interval_s", interval_s, "[0.05, 60]");
  c.Range("elevation_mask_deg", elevation_mask_deg, "[-5, 60]");
  c.Require("constellations", use_gps || use_galileo, "at least one of gps and galileo must be used");
  const std::pair<const char*, const ErrorSwitch*> switches[] = {
      {"receiver_clock", &receiver_clock}, {"orbit", &orbit}, {"satellite_clock", &satellite_clock},
      {"troposphere", &troposphere},       {"ionosphere", &ionosphere}, {"multipath", &multipath},
      {"noise", &noise},                   {"cycle_slips", &cycle_slips}};
  const Checker errors = c.Scope("errors");
  for (const auto& [name, sw] : switches) errors.Scope(name).Range("scale", sw->scale, "[0, 100]");
  clock.Check(errors.Scope("receiver_clock"));
  Checker e = errors.Scope("orbit");
  e.Range("radial_sigma_m", orbit_radial_sigma_m, "[0, 100]");
  e.Range("along_sigma_m", orbit_along_sigma_m, "[0, 100]");
  e.Range("cross_sigma_m", orbit_cross_sigma_m, "[0, 100]");
  errors.Scope("satellite_clock").Range("sigma_m", sat_clock_sigma_m, "[0, 100]");
  e = errors.Scope("troposphere");
  e.Range("wet_residual_sigma_m", tropo_wet_residual_sigma_m, "[0, 0.5]");
  e.Range("relative_humidity", tropo_relative_humidity, "[0, 1]");
  e = errors.Scope("ionosphere");
  e.Range("residual_fraction", iono_residual_fraction, "[0, 1]");
  e.Range("residual_sat_fraction", iono_residual_sat_fraction, "[0, 1]");
  tec_field.Check(e);
  e = errors.Scope("multipath");
  e.Range("code_sigma_m", mp_code_sigma_m, "[0, 50]");
  e.Range("phase_alpha", mp_phase_alpha, "[0, 1)");
  e.Range("elevation_scale_deg", mp_elevation_scale_deg, "(0, 90]");
  e.Range("reflector_height_m", mp_reflector_height_m, "(0, 100]");
  e.Range("wall_alpha", mp_wall_alpha, "[0, 1)");
  e.Range("body_alpha", mp_body_alpha, "[0, 1)");
  e.Range("body_distance_m", mp_body_distance_m, "(0, 10]");
  e.Range("speed_ref_mps", mp_speed_ref_mps, "[0, 100]");
  e.Range("period_min_s", mp_period_min_s, "(0, 86400]");
  e.Range("period_max_s", mp_period_max_s, "(0, 86400]");
  e.Require("period_max_s", mp_period_max_s >= mp_period_min_s, "expected at least period_min_s");
  e = errors.Scope("noise");
  e.Range("cn0_zenith_dbhz", cn0_zenith_dbhz, "[20, 60]");
  e.Range("cn0_horizon_dbhz", cn0_horizon_dbhz, "[20, 60]");
  e.Require("cn0_zenith_dbhz", cn0_zenith_dbhz >= cn0_horizon_dbhz, "expected at least cn0_horizon_dbhz");
  e.Range("cn0_sigma_db", cn0_sigma_db, "[0, 10]");
  e.Range("dll_bandwidth_hz", dll_bandwidth_hz, "(0, 10]");
  e.Range("correlator_spacing_chips", correlator_spacing_chips, "(0, 1]");
  e.Range("pll_bandwidth_hz", pll_bandwidth_hz, "(0, 50]");
  e.Range("fll_bandwidth_hz", fll_bandwidth_hz, "(0, 50]");
  e.Range("integration_time_s", integration_time_s, "[0.001, 0.02]");
  e = errors.Scope("cycle_slips");
  e.Range("per_hour", slips_per_hour, "[0, 3600]");
  e.Range("weak_cn0_dbhz", weak_cn0_dbhz, "[0, 60]");
  e.Range("min_cn0_dbhz", min_cn0_dbhz, "[0, 60]");
  e.Require("min_cn0_dbhz", min_cn0_dbhz <= weak_cn0_dbhz, "expected at most weak_cn0_dbhz");
  tracking.Check(c.Scope("tracking"));
  nlos.Check(c.Scope("nlos"));
  cabin.Check(c.Scope("cabin"));
  for (size_t i = 0; i < dropouts.size(); ++i) {
    const Checker d = c.Scope("dropouts[" + std::to_string(i) + "]");
    d.Range("start_s", dropouts[i].start_s, "[0, 86400]");
    d.Range("duration_s", dropouts[i].duration_s, "(0, 86400]");
    d.Range("keep", dropouts[i].keep, "[0, 64]");
  }
}

bool EmulatorOptions::IsValid(std::string* why) const { return IsValidBy(*this, "gnss", why); }

namespace {

using emulator::SatChannel;

// A satellite that is received at this epoch.
struct Candidate {
  SatChannel* ch;
  emulator::SatelliteSolution sol;
  bool nlos = false;  // the direct ray is blocked: received by a reflection
  double nlos_excess_m = 0.0;
};

ObsHeader MakeHeader(const EmulatorOptions& opt, const Eigen::Vector3d& r0) {
  ObsHeader h;
  h.version = "3.03";
  h.receiver_type = "GVO-EMULATOR";
  h.antenna_type = "GVO-PATCH";
  h.interval_s = opt.interval_s;
  h.approx_x_m = r0.x();
  h.approx_y_m = r0.y();
  h.approx_z_m = r0.z();
  const std::vector<std::string> types = {"C1C", "L1C", "D1C", "S1C"};
  if (opt.use_gps) h.obs_types.push_back({'G', types});
  if (opt.use_galileo) h.obs_types.push_back({'E', types});
  return h;
}

// The receiver at epoch k: its clock, the tracking model's receiver-wide draws, the antenna's
// place and motion, and the processes' arguments (all but the attitude, AddAttitude).
emulator::ReceiverEpoch BeginEpoch(const EmulatorOptions& opt, long k, const GpsTime& start,
                                   const AntennaTrajectory& antenna, emulator::ReceiverStreams* rx,
                                   emulator::ProcessArgument* mp_arg, emulator::ProcessArgument* fade_arg) {
  if (k > 0) rx->clock.Step(opt.interval_s);
  emulator::ReceiverEpoch ep;
  ep.duty_off = rx->events.Draw(opt, k);
  const double f_clock = opt.receiver_clock.Factor();
  ep.T = start + k * opt.interval_s;  // receiver tag
  ep.bias_s = f_clock * rx->clock.bias_s() + rx->events.clock_jump_s;
  ep.drift = f_clock * rx->clock.drift();
  ep.t = ep.T - ep.bias_s;  // true reception time
  ep.t_rel = ep.t - start;
  ep.r_rx = antenna.PositionEcef(ep.t);
  ep.v_rx = antenna.VelocityEcef(ep.t);
  const double speed_mps = ep.v_rx.norm();
  mp_arg->Advance(k == 0, ep.t_rel, speed_mps, opt.interval_s);
  fade_arg->Advance(k == 0, ep.t_rel, speed_mps, opt.interval_s);
  ep.mp_arg_s = mp_arg->value;
  ep.mp_arg_rate = mp_arg->rate;
  ep.fade_arg_s = fade_arg->value;
  // the carrier loop's C/N0 deficit and extra hazard while moving scale with this (tracking "Motion")
  ep.motion_factor = std::min(1.0, speed_mps / opt.tracking.motion_loss_speed_mps);
  ep.geo = EcefToGeodetic(ep.r_rx);
  ep.local = LocalFrame(ep.geo);
  return ep;
}

// The antenna's attitude now and kRateStep_s on (wind-up, scatterers on the vehicle).
void AddAttitude(const EmulatorOptions& opt, const AntennaTrajectory& antenna, emulator::ReceiverEpoch* ep) {
  const bool body_multipath = opt.multipath.Factor() > 0.0 && opt.mp_body_alpha > 0.0;
  ep->have_attitude = (opt.phase_windup || body_multipath || opt.cabin.enabled()) && antenna.AttitudeEcef(ep->t, &ep->C_ea) &&
                      antenna.AttitudeEcef(ep->t + emulator::kRateStep_s, &ep->C_ea_next);
}

// The satellites that are received at ep: above the mask, and not occluded (or NLOS), in SatId
// order; scheduled dropouts keep the highest. A channel that is not received loses its lock.
// Returns the share of the satellites above the mask whose line of sight is blocked (NLOS
// included; the scheduled dropouts are not the world's).
double SelectCandidates(const EmulatorOptions& opt, const emulator::TruthSettings& truth,
                      const SkyOcclusion* occlusion, const emulator::ReceiverEpoch& ep, double tt,
                      std::map<SatId, SatChannel>* channels, std::vector<Candidate>* cands) {
  cands->clear();
  Candidate cd{nullptr, {}};  // reused: SolveTrueRange writes every field of cd.sol it keeps
  int above_mask = 0, blocked = 0;
  for (auto& [sat, ch] : *channels) {
    cd.ch = &ch;
    cd.nlos_excess_m = 0.0;
    if (!emulator::SolveTrueRange(sat.sys, ch.truth, truth, ep, &cd.sol)) {
      ch.tracking.tracking = false;
      continue;
    }
    ++above_mask;
    const bool received = emulator::Received(opt.nlos, occlusion, ep, cd.sol.rs.u_rx_to_sat, &cd.nlos, &cd.nlos_excess_m);
    if (!received || cd.nlos) ++blocked;
    if (!received) {
      ch.tracking.tracking = false;
      continue;
    }
    emulator::AddBroadcastErrors(sat.sys, ch.truth, truth, ep.t, &cd.sol);
    cands->push_back(cd);
  }
  for (const auto& d : opt.dropouts) {
    if (tt >= d.start_s && tt < d.start_s + d.duration_s) {
      std::stable_sort(cands->begin(), cands->end(),
                       [](const Candidate& a, const Candidate& b) { return a.sol.azel.el_rad > b.sol.azel.el_rad; });
      for (size_t i = static_cast<size_t>(d.keep); i < cands->size(); ++i) (*cands)[i].ch->tracking.tracking = false;
      if (cands->size() > static_cast<size_t>(d.keep)) cands->resize(d.keep);
    }
  }
  std::sort(cands->begin(), cands->end(), [](const Candidate& a, const Candidate& b) { return a.ch->sat < b.ch->sat; });
  return above_mask > 0 ? static_cast<double>(blocked) / above_mask : 0.0;
}

// The stages' terms of one satellite-epoch.
struct Terms {
  emulator::PathTerm tropo, iono, nlos;
  emulator::Windup windup;
  emulator::MultipathTerms mp;
  emulator::SignalTerms noise;
  emulator::TrackingResult track;
};

// The observation of a tracked satellite from its terms.
SignalObs Observe(const EmulatorOptions& opt, const emulator::ReceiverEpoch& ep, const RangeSolution& rs,
                  const emulator::TrackingState& ts, const Terms& x) {
  const double lambda = kLambdaL1_m, c = kSpeedOfLight_mps;
  const double clock_term = c * (ep.bias_s - rs.sat.clock_s);
  const double rho_dot = rs.RangeRate(ep.v_rx);
  SignalObs s;
  s.code = "1C";
  s.pseudorange_m = rs.range_m + clock_term + x.tropo.m + x.iono.m + x.mp.code_m + x.nlos.m + x.noise.code_m;
  s.phase_cyc = (rs.range_m + clock_term + x.tropo.m - x.iono.m + x.mp.phase_m + x.nlos.m + x.noise.phase_m) / lambda +
                static_cast<double>(ts.ambiguity_cyc);
  if (opt.phase_windup) s.phase_cyc += x.windup.cyc;
  if (opt.tracking.enabled)
    s.phase_cyc = x.track.phase_valid ? s.phase_cyc + ts.half_offset_cyc + ts.pull_in_phase_m / lambda : kNaN;
  const double phase_rate = rho_dot + c * (ep.drift - rs.sat.clock_drift_sps) + x.tropo.rate_mps - x.iono.rate_mps +
                            x.mp.rate_mps + x.nlos.rate_mps + x.track.pull_in_mps;
  s.doppler_hz = -phase_rate / lambda + x.noise.doppler_hz;
  if (opt.phase_windup) s.doppler_hz -= x.windup.rate_cps;
  s.cn0_dbhz = x.noise.cn0_dbhz;
  s.phase_lli = (x.track.lli ? kLliSlip : 0) | (x.track.phase_valid && x.track.half_flag ? kLliHalfCycle : 0);
  return s;
}

// What the emulator knew of a tracked satellite.
SatTruth Truth(const Candidate& cd, const Terms& x) {
  const emulator::TrackingState& ts = cd.ch->tracking;
  const bool phase_valid = x.track.phase_valid;
  SatTruth st;
  st.sat = cd.ch->sat;
  st.range_m = cd.sol.rs.range_m;
  st.az_rad = cd.sol.azel.az_rad;
  st.el_rad = cd.sol.azel.el_rad;
  st.sat_clock_error_m = cd.sol.clock_err_m;
  st.orbit_error_los_m = cd.sol.range_err_orbit;
  st.tropo_m = x.tropo.m;
  st.iono_m = x.iono.m;
  st.mp_code_m = x.mp.code_m;
  st.mp_phase_m = x.mp.phase_m;
  st.noise_code_m = x.noise.code_m;
  st.noise_phase_m = x.noise.phase_m;
  st.ambiguity_cyc = ts.ambiguity_cyc;
  st.half_cycle_offset_cyc = phase_valid ? ts.half_offset_cyc : 0.0;
  st.slip = x.track.lli;
  st.phase_valid = phase_valid;
  st.undetected_slip = x.track.undetected;
  st.nlos = cd.nlos;
  st.nlos_excess_m = x.nlos.m;
  st.windup_cyc = x.windup.cyc;
  st.pull_in_phase_m = phase_valid ? ts.pull_in_phase_m : 0.0;
  st.cn0_dbhz = x.noise.cn0_dbhz;
  return st;
}

}  // namespace

EmulatorOutput Emulate(const EmulatorOptions& opt, const NavData& nav, const AntennaTrajectory& antenna,
                       const SkyOcclusion* occlusion, const GpsTime& start, const GpsTime& end) {
  EmulatorOutput out;
  // channels: one per satellite of the wanted systems, in SatId order, and the receiver's streams
  std::map<SatId, SatChannel> channels = emulator::MakeChannels(opt, nav);
  emulator::ReceiverStreams rx(opt, nav);
  const emulator::TruthSettings truth_settings(opt);
  // the arguments of the multipath processes (mp_speed_ref_mps) and of the fading
  // (tracking.fading_speed_ref_mps): time, or time_rate t + distance / speed_ref
  emulator::ProcessArgument mp_arg{opt.mp_speed_ref_mps, 0.0};
  emulator::ProcessArgument fade_arg{opt.tracking.fading_speed_ref_mps, opt.tracking.fading_time_rate};
  const std::array<Eigen::Vector3d, 4> body_scatterers = emulator::BodyScatterers(opt.mp_body_distance_m);
  out.obs.header = MakeHeader(opt, antenna.PositionEcef(start));
  const long n_epochs = static_cast<long>(std::floor((end - start) / opt.interval_s + 1e-9)) + 1;
  out.obs.epochs.reserve(n_epochs);
  out.truth.reserve(n_epochs);

  std::vector<Candidate> cands;
  for (long k = 0; k < n_epochs; ++k) {
    emulator::ReceiverEpoch ep = BeginEpoch(opt, k, start, antenna, &rx, &mp_arg, &fade_arg);
    const emulator::SiteTroposphere site = emulator::TroposphereAtSite(opt, rx.atmosphere, ep.geo, ep.t);
    ep.blocked_share = SelectCandidates(opt, truth_settings, occlusion, ep, ep.T - start, &channels, &cands);
    if (opt.tracking.clutter_ref_share > 0.0) ep.clutter = ep.blocked_share / opt.tracking.clutter_ref_share;
    AddAttitude(opt, antenna, &ep);

    ObsEpoch epoch;
    epoch.t = ep.T;
    EpochTruth truth;
    truth.t_rx_true = ep.t;
    truth.clock_bias_s = ep.bias_s;
    truth.clock_drift = ep.drift;
    truth.clock_jump_s = rx.events.clock_jump_s;
    truth.r_antenna_ecef = ep.r_rx;
    for (Candidate& cd : cands) {
      SatChannel& ch = *cd.ch;
      const RangeSolution& rs = cd.sol.rs;
      const double el = cd.sol.azel.el_rad;
      const emulator::LineOfSight los = emulator::LineOfSightRates(rs, ep.v_rx, ep.local, el);
      // propagation, multipath, signal: the slowly varying part of the phase range with its
      // rates, then the C/N0 and the thermal noise
      Terms x;
      x.tropo = emulator::Troposphere(opt, rx.atmosphere, site, ep, el, los);
      x.iono = emulator::Ionosphere(opt, rx.atmosphere, ch.propagation, ep, cd.sol.azel, los);
      x.mp = emulator::Multipath(opt, ch.multipath, ep, occlusion, el, los, cd.nlos, body_scatterers);
      x.nlos = emulator::NlosPath(cd.nlos, cd.nlos_excess_m, occlusion, ep, los);
      x.windup = emulator::PhaseWindup(opt, ep, rs, los, &ch.propagation);
      const double cabin_db = ep.have_attitude ? emulator::CabinLossDb(opt.cabin, ep.C_ea, los.u) : 0.0;
      x.noise = emulator::Signal(opt, el, cd.nlos, ep.fade_arg_s, &ch.signal, ep.clutter, cabin_db);
      if (!emulator::Trackable(opt, x.noise.cn0_dbhz)) {
        ch.tracking.tracking = false;
        continue;
      }
      // tracking: lock, slips and the tracking model
      x.track = emulator::Track(opt, ep, x.noise.cn0_dbhz, cd.nlos, x.nlos.m, x.nlos.rate_mps, &ch.tracking);
      SatObs so;
      so.sat = ch.sat;
      so.signals.push_back(Observe(opt, ep, rs, ch.tracking, x));
      epoch.sats.push_back(std::move(so));
      truth.sats.push_back(Truth(cd, x));
    }
    out.obs.epochs.push_back(std::move(epoch));
    out.truth.push_back(std::move(truth));
  }
  return out;
}

}  // namespace gvo::gnss
