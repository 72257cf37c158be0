#include "sensors/gnss/emulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include <Eigen/Geometry>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/ionosphere.h"
#include "sensors/gnss/phase_windup.h"
#include "sensors/gnss/range_model.h"
#include "sensors/gnss/troposphere.h"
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
  phase_windup = false;
}

namespace {

bool Check(bool ok, const char* msg, std::string* why) {
  if (!ok) *why = msg;
  return ok;
}

bool ScaleOk(const ErrorSwitch& s) { return s.scale >= 0.0 && s.scale <= 100.0; }

}  // namespace

bool TrackingOptions::IsValid(std::string* why) const {
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  return Check(in(fading_sigma_db, 0, 30), "tracking.fading_sigma_db must be in [0, 30]", why) &&
         Check(fading_period_min_s > 0 && fading_period_min_s <= fading_period_max_s && fading_period_max_s <= 86400,
               "tracking fading periods must satisfy 0 < min <= max <= 86400", why) &&
         Check(in(fading_speed_ref_mps, 0, 100), "tracking.fading_speed_ref_mps must be in [0, 100]", why) &&
         Check(in(fading_time_rate, 0, 1), "tracking.fading_time_rate must be in [0, 1]", why) &&
         Check(in(motion_loss_db, 0, 30), "tracking.motion_loss_db must be in [0, 30]", why) &&
         Check(in(motion_lock_loss_hz, 0, 100), "tracking.motion_lock_loss_hz must be in [0, 100]", why) &&
         Check(motion_loss_speed_mps > 0 && motion_loss_speed_mps <= 100,
               "tracking.motion_loss_speed_mps must be in (0, 100]", why) &&
         Check(in(lock_loss_max_hz, 0, 100), "tracking.lock_loss_max_hz must be in [0, 100]", why) &&
         Check(in(lock_loss_cn0_dbhz, 0, 60), "tracking.lock_loss_cn0_dbhz must be in [0, 60]", why) &&
         Check(lock_loss_width_db > 0 && lock_loss_width_db <= 20, "tracking.lock_loss_width_db must be in (0, 20]",
               why) &&
         Check(reacquire_min_s >= 0 && reacquire_mean_s >= reacquire_min_s && reacquire_mean_s <= 3600,
               "tracking re-acquisition must satisfy 0 <= reacquire_min_s <= reacquire_mean_s <= 3600", why) &&
         Check(in(phase_min_cn0_dbhz, 0, 60), "tracking.phase_min_cn0_dbhz must be in [0, 60]", why) &&
         Check(in(pull_in_sigma_mps, 0, 10), "tracking.pull_in_sigma_mps must be in [0, 10]", why) &&
         Check(pull_in_tau_s > 0 && pull_in_tau_s <= 3600, "tracking.pull_in_tau_s must be in (0, 3600]", why) &&
         Check(pull_in_settle_s > 0 && pull_in_settle_s <= 3600, "tracking.pull_in_settle_s must be in (0, 3600]",
               why) &&
         Check(in(relock_share, 0, 1), "tracking.relock_share must be in [0, 1]", why) &&
         Check(in(restart_lli_share, 0, 1), "tracking.restart_lli_share must be in [0, 1]", why) &&
         Check(in(half_cycle_min_s, 0, 3600), "tracking.half_cycle_min_s must be in [0, 3600]", why) &&
         Check(half_cycle_rate > 0 && half_cycle_rate <= 1, "tracking.half_cycle_rate must be in (0, 1]", why) &&
         Check(in(half_cycle_shift_probability, 0, 1), "tracking.half_cycle_shift_probability must be in [0, 1]", why) &&
         Check(in(undetected_slip_rate, 0, 1), "tracking.undetected_slip_rate must be in [0, 1]", why) &&
         Check(in(adr_reset_rate, 0, 1), "tracking.adr_reset_rate must be in [0, 1]", why) &&
         Check(duty_cycle_off_share >= 0 && duty_cycle_off_share < 1, "tracking.duty_cycle_off_share must be in [0, 1)",
               why) &&
         Check(in(clock_jumps_per_hour, 0, 3600), "tracking.clock_jumps_per_hour must be in [0, 3600]", why) &&
         Check(in(clock_jump_max_s, 0, 1e-2), "tracking.clock_jump_max_s must be in [0, 0.01]", why);
}

bool NlosOptions::IsValid(std::string* why) const {
  return Check(reflection_loss_db >= 0 && reflection_loss_db <= 40, "nlos.reflection_loss_db must be in [0, 40]", why);
}

bool EmulatorOptions::IsValid(std::string* why) const {
  for (const ErrorSwitch* s : {&receiver_clock, &orbit, &satellite_clock, &troposphere, &ionosphere,
                               &multipath, &noise, &cycle_slips})
    if (!ScaleOk(*s)) return Check(false, "every error scale must be in [0, 100]", why);
  if (!clock.IsValid(why)) return false;
  if (!tracking.IsValid(why)) return false;
  if (!nlos.IsValid(why)) return false;
  if (iono_truth == IonoTruth::kTecField && !tec_field.IsValid(why)) return false;
  if (!(tropo_relative_humidity >= 0.0 && tropo_relative_humidity <= 1.0))
    return Check(false, "troposphere relative_humidity must be in [0, 1]", why);
  return Check(interval_s >= 0.05 && interval_s <= 60.0, "interval_s must be in [0.05, 60]", why) &&
         Check(elevation_mask_deg >= -5.0 && elevation_mask_deg <= 60.0,
               "elevation_mask_deg must be in [-5, 60]", why) &&
         Check(use_gps || use_galileo, "at least one of gps and galileo must be used", why) &&
         Check(orbit_radial_sigma_m >= 0 && orbit_radial_sigma_m <= 100 && orbit_along_sigma_m >= 0 &&
                   orbit_along_sigma_m <= 100 && orbit_cross_sigma_m >= 0 && orbit_cross_sigma_m <= 100,
               "orbit sigmas must be in [0, 100] m", why) &&
         Check(sat_clock_sigma_m >= 0 && sat_clock_sigma_m <= 100, "sat_clock_sigma_m must be in [0, 100]", why) &&
         Check(tropo_wet_residual_sigma_m >= 0 && tropo_wet_residual_sigma_m <= 0.5,
               "tropo_wet_residual_sigma_m must be in [0, 0.5]", why) &&
         Check(iono_residual_fraction >= 0 && iono_residual_fraction <= 1 && iono_residual_sat_fraction >= 0 &&
                   iono_residual_sat_fraction <= 1,
               "ionosphere residual fractions must be in [0, 1]", why) &&
         Check(mp_code_sigma_m >= 0 && mp_code_sigma_m <= 50, "mp_code_sigma_m must be in [0, 50]", why) &&
         Check(mp_phase_alpha >= 0 && mp_phase_alpha < 1, "mp_phase_alpha must be in [0, 1)", why) &&
         Check(mp_elevation_scale_deg > 0 && mp_elevation_scale_deg <= 90,
               "mp_elevation_scale_deg must be in (0, 90]", why) &&
         Check(mp_wall_alpha >= 0 && mp_wall_alpha < 1, "mp_wall_alpha must be in [0, 1)", why) &&
         Check(mp_body_alpha >= 0 && mp_body_alpha < 1, "mp_body_alpha must be in [0, 1)", why) &&
         Check(mp_speed_ref_mps >= 0 && mp_speed_ref_mps <= 100, "mp_speed_ref_mps must be in [0, 100]", why) &&
         Check(mp_body_distance_m > 0 && mp_body_distance_m <= 10, "mp_body_distance_m must be in (0, 10]", why) &&
         Check(mp_reflector_height_m > 0 && mp_reflector_height_m <= 100,
               "mp_reflector_height_m must be in (0, 100]", why) &&
         Check(mp_period_min_s > 0 && mp_period_max_s >= mp_period_min_s && mp_period_max_s <= 86400,
               "multipath periods must satisfy 0 < min <= max <= 86400", why) &&
         Check(cn0_zenith_dbhz >= cn0_horizon_dbhz && cn0_horizon_dbhz >= 20 && cn0_zenith_dbhz <= 60,
               "C/N0 must satisfy 20 <= horizon <= zenith <= 60 dB-Hz", why) &&
         Check(cn0_sigma_db >= 0 && cn0_sigma_db <= 10, "cn0_sigma_db must be in [0, 10]", why) &&
         Check(dll_bandwidth_hz > 0 && dll_bandwidth_hz <= 10, "dll_bandwidth_hz must be in (0, 10]", why) &&
         Check(correlator_spacing_chips > 0 && correlator_spacing_chips <= 1,
               "correlator_spacing_chips must be in (0, 1]", why) &&
         Check(pll_bandwidth_hz > 0 && pll_bandwidth_hz <= 50, "pll_bandwidth_hz must be in (0, 50]", why) &&
         Check(fll_bandwidth_hz > 0 && fll_bandwidth_hz <= 50, "fll_bandwidth_hz must be in (0, 50]", why) &&
         Check(integration_time_s >= 0.001 && integration_time_s <= 0.02,
               "integration_time_s must be in [0.001, 0.02]", why) &&
         Check(slips_per_hour >= 0 && slips_per_hour <= 3600, "slips_per_hour must be in [0, 3600]", why) &&
         Check(min_cn0_dbhz >= 0 && min_cn0_dbhz <= weak_cn0_dbhz, "min_cn0_dbhz must be in [0, weak_cn0_dbhz]", why) &&
         [&] {
           for (const auto& d : dropouts)
             if (!(d.start_s >= 0 && d.duration_s > 0 && d.keep >= 0 && d.keep <= 64)) {
               *why = "a dropout needs start_s >= 0, duration_s > 0 and 0 <= keep <= 64";
               return false;
             }
           return true;
         }();
}

namespace {

// Per-satellite random state, created once for every satellite of the nav data.
struct SatChannel {
  SatId sat;
  std::vector<const KeplerEphemeris*> ephs;  // sorted by toe
  std::vector<const KeplerEphemeris*> blend_sets;  // OrbitTruth::kBlend: by toe, distinct toes
  SmoothProcess orbit_r, orbit_a, orbit_c, clock, iono, mp_code, mp_phase;
  double mp_phase0 = 0.0;
  Rng noise, slips, ambiguity;
  bool tracking = false;
  int64_t ambiguity_cyc = 0;
  // the tracking model (TrackingOptions; unused when it is off)
  SmoothProcess fading;
  Rng loss_of_lock, half_cycle, undetected_slips, adr_resets, pull_in, lli_reports;
  double pull_in_x = 0.0;        // the unit Gauss-Markov state of the pull-in frequency error
  double pull_in_phase_m = 0.0;  // its integral since the last restart (trapezoid over the epochs)
  double pull_in_prev_mps = 0.0; // the error at the previous epoch
  double lock_t_s = 0.0;         // t_rel of the last restart (pull-in envelope, half-cycle delay)
  bool phase_lock = false;
  double reacquire_at_s = 0.0;   // t_rel at which a lost phase lock returns
  bool half_pending = false;     // the half-cycle ambiguity is not resolved yet (LLI bit 1)
  bool phase_reported = false;   // the phase was in this satellite's last observation
  double half_offset_cyc = 0.0;  // 0 or 0.5 while pending
  bool phase_gap = false;        // the phase was missing (duty cycling): the next one restarts
  bool nlos = false;             // NLOS at the last tracked epoch, and its excess path
  double nlos_excess_m = 0.0;
  double windup_cyc = 0.0;       // the phase wind-up, continued from epoch to epoch
};

// The carrier phase error of a direct ray plus one reflected ray of relative amplitude alpha
// and phase psi: lambda / 2 pi atan2(alpha sin psi, 1 + alpha cos psi), and its rate for the
// rates of psi and alpha. cos psi is returned for the code term of the same ray.
struct TwoRay {
  double phase_m = 0.0, rate_mps = 0.0, cos_psi = 1.0;
};
TwoRay TwoRayPhase(double alpha, double psi, double psi_rate, double alpha_rate = 0.0) {
  const double sp = std::sin(psi), cp = std::cos(psi);
  const double den = 1.0 + 2.0 * alpha * cp + alpha * alpha;
  TwoRay r;
  r.phase_m = kLambdaL1_m / (2.0 * M_PI) * std::atan2(alpha * sp, 1.0 + alpha * cp);
  r.rate_mps = kLambdaL1_m / (2.0 * M_PI) * (alpha * (alpha + cp) / den * psi_rate + sp / den * alpha_rate);
  r.cos_psi = cp;
  return r;
}

// The step of the finite differences that give the geometric rates (s).
constexpr double kRateStep_s = 0.01;

// The argument of a process that runs in time (speed_ref 0) or in time_rate t + distance /
// speed_ref: integrated by the trapezoid over the epochs' speeds; rate is its derivative.
struct ProcessArgument {
  double speed_ref_mps = 0.0, time_rate = 0.0;
  double value = 0.0, rate = 1.0;
  void Advance(bool first, double t_rel, double speed_mps, double interval_s) {
    if (speed_ref_mps <= 0.0) {
      value = t_rel;
      rate = 1.0;
      return;
    }
    const double now = time_rate + speed_mps / speed_ref_mps;
    if (!first) value += 0.5 * (now + rate) * interval_s;
    rate = now;
  }
};

// Scatterers on the vehicle (EmulatorOptions::mp_body_alpha), in the antenna frame, for a
// distance scale d: at x 1, 0.8, 1.25 and 0.9 of d, azimuths 0, 100, 190 and 280 degrees,
// 0.2 m below the antenna.
std::array<Eigen::Vector3d, 4> BodyScatterers(double d) {
  static const double kScale[4] = {1.0, 0.8, 1.25, 0.9};
  static const double kAzDeg[4] = {0.0, 100.0, 190.0, 280.0};
  std::array<Eigen::Vector3d, 4> p;
  for (int j = 0; j < 4; ++j) {
    const double az = DegToRad(kAzDeg[j]);
    p[j] = Eigen::Vector3d(kScale[j] * d * std::cos(az), kScale[j] * d * std::sin(az), -0.2);
  }
  return p;
}

// A non-zero random integer number of cycles (an ambiguity jump).
int64_t JumpCycles(Rng* rng, double u_sign, int64_t max_cycles) {
  const int64_t j = rng->UniformInt(1, max_cycles);
  return u_sign < 0.5 ? -j : j;
}

const KeplerEphemeris* SelectEph(const SatChannel& ch, const GpsTime& t) {
  const double max_dt = ch.sat.sys == System::kGalileo ? 10800.0 : 7201.0;
  const KeplerEphemeris* best = nullptr;
  double best_dt = 0.0;
  for (const KeplerEphemeris* e : ch.ephs) {
    const double dt = std::fabs(t - e->toe);
    if (dt <= max_dt && (!best || dt < best_dt)) {
      best = e;
      best_dt = dt;
    }
  }
  return best;
}

// Radial, along-track and cross-track unit vectors of a satellite state.
void RacAxes(const SatState& s, Eigen::Vector3d* r, Eigen::Vector3d* a, Eigen::Vector3d* c) {
  *r = s.r_ecef_m.normalized();
  *c = s.r_ecef_m.cross(s.v_ecef_mps).normalized();
  *a = c->cross(*r);
}

double DbToRatio(double db) { return std::pow(10.0, db / 10.0); }

}  // namespace

EmulatorOutput Emulate(const EmulatorOptions& opt, const NavData& nav, const AntennaTrajectory& antenna,
                       const SkyOcclusion* occlusion, const GpsTime& start, const GpsTime& end) {
  EmulatorOutput out;
  // channels: one per satellite of the wanted systems, in SatId order
  std::map<SatId, SatChannel> channels;
  for (const auto& e : nav.ephemerides) {
    if (e.health != 0) continue;
    if (e.sat.sys == System::kGps && !opt.use_gps) continue;
    if (e.sat.sys == System::kGalileo && !opt.use_galileo) continue;
    if (e.sat.sys != System::kGps && e.sat.sys != System::kGalileo) continue;
    channels[e.sat].ephs.push_back(&e);
  }
  const double fo = opt.orbit.Factor(), fc = opt.satellite_clock.Factor();
  const double ft = opt.troposphere.Factor(), fi = opt.ionosphere.Factor();
  const double fm = opt.multipath.Factor(), fn = opt.noise.Factor(), fs = opt.cycle_slips.Factor();
  for (auto& [sat, ch] : channels) {
    ch.sat = sat;
    if (opt.orbit_truth == OrbitTruth::kBlend) ch.blend_sets = SetsByToe(ch.ephs);
    const uint64_t idx = static_cast<uint64_t>(sat.Index());
    Rng orbit_rng(DeriveSeed(opt.seeds.Seed("orbit"), idx));
    // broadcast orbit errors vary over hours (the 12 h orbit and the 2 h upload cycle)
    ch.orbit_r = SmoothProcess(&orbit_rng, opt.orbit_radial_sigma_m, 7200.0, 43200.0);
    ch.orbit_a = SmoothProcess(&orbit_rng, opt.orbit_along_sigma_m, 7200.0, 43200.0);
    ch.orbit_c = SmoothProcess(&orbit_rng, opt.orbit_cross_sigma_m, 7200.0, 43200.0);
    Rng clock_rng(DeriveSeed(opt.seeds.Seed("satellite_clock"), idx));
    ch.clock = SmoothProcess(&clock_rng, opt.sat_clock_sigma_m, 3600.0, 43200.0);
    Rng iono_rng(DeriveSeed(opt.seeds.Seed("ionosphere"), idx));
    // the line-of-sight residual changes as the pierce point crosses ionospheric structure
    // of hundreds of km: tens of minutes to hours
    ch.iono = SmoothProcess(&iono_rng, opt.iono_residual_sat_fraction, 1800.0, 7200.0);
    Rng mp_rng(DeriveSeed(opt.seeds.Seed("multipath"), idx));
    ch.mp_code = SmoothProcess(&mp_rng, opt.mp_code_sigma_m, opt.mp_period_min_s, opt.mp_period_max_s);
    ch.mp_phase = SmoothProcess(&mp_rng, 1.0, opt.mp_period_min_s, opt.mp_period_max_s);
    ch.mp_phase0 = mp_rng.Uniform(0.0, 2.0 * M_PI);
    ch.noise = Rng(DeriveSeed(opt.seeds.Seed("noise"), idx));
    ch.slips = Rng(DeriveSeed(opt.seeds.Seed("cycle_slips"), idx));
    ch.ambiguity = Rng(DeriveSeed(opt.seeds.Seed("ambiguity"), idx));
    if (opt.tracking.enabled) {
      Rng fading_rng(DeriveSeed(opt.seeds.Seed("fading"), idx));
      ch.fading = SmoothProcess(&fading_rng, opt.tracking.fading_sigma_db, opt.tracking.fading_period_min_s,
                                opt.tracking.fading_period_max_s);
      ch.loss_of_lock = Rng(DeriveSeed(opt.seeds.Seed("loss_of_lock"), idx));
      ch.half_cycle = Rng(DeriveSeed(opt.seeds.Seed("half_cycle"), idx));
      ch.undetected_slips = Rng(DeriveSeed(opt.seeds.Seed("undetected_slips"), idx));
      ch.adr_resets = Rng(DeriveSeed(opt.seeds.Seed("adr_resets"), idx));
      ch.pull_in = Rng(DeriveSeed(opt.seeds.Seed("pull_in"), idx));
      ch.lli_reports = Rng(DeriveSeed(opt.seeds.Seed("lli_reports"), idx));
    }
  }
  const TrackingOptions& tk = opt.tracking;
  Rng duty_rng(opt.seeds.Seed("duty_cycle"));
  Rng clock_jump_rng(opt.seeds.Seed("clock_jumps"));
  // the arguments of the multipath processes (mp_speed_ref_mps) and of the fading
  // (tracking.fading_speed_ref_mps): time, or time_rate t + distance / speed_ref
  ProcessArgument mp_arg{opt.mp_speed_ref_mps, 0.0}, fade_arg{tk.fading_speed_ref_mps, tk.fading_time_rate};
  const bool body_multipath = fm > 0.0 && opt.mp_body_alpha > 0.0;
  const std::array<Eigen::Vector3d, 4> body_scatterers = BodyScatterers(opt.mp_body_distance_m);
  const double pull_in_rho = std::exp(-opt.interval_s / tk.pull_in_tau_s);  // its correlation per epoch
  double clock_jump_s = 0.0;
  Rng tropo_rng(opt.seeds.Seed("troposphere"));
  const SmoothProcess tropo_wet(&tropo_rng, opt.tropo_wet_residual_sigma_m, 3600.0, 21600.0);
  Rng iono_rng(opt.seeds.Seed("ionosphere"));
  const SmoothProcess iono_common(&iono_rng, opt.iono_residual_fraction, 3600.0, 14400.0);
  ReceiverClock rx_clock(opt.clock, Rng(opt.seeds.Seed("receiver_clock")));
  // the independent atmosphere truth (atmosphere_truth.h)
  const bool saast = opt.tropo_truth == TropoTruth::kSaastamoinenGmf;
  const bool tec_truth = opt.iono_truth == IonoTruth::kTecField;
  TecField tec;
  if (tec_truth) {
    Rng tec_rng(opt.seeds.Seed("tec_waves"));
    tec = TecField(opt.tec_field, &tec_rng);
  }
  const double f_clock = opt.receiver_clock.Factor();

  // header
  ObsHeader& h = out.obs.header;
  h.version = "3.03";
  h.receiver_type = "GVO-EMULATOR";
  h.antenna_type = "GVO-PATCH";
  h.interval_s = opt.interval_s;
  const Eigen::Vector3d r0 = antenna.PositionEcef(start);
  h.approx_x_m = r0.x();
  h.approx_y_m = r0.y();
  h.approx_z_m = r0.z();
  const std::vector<std::string> types = {"C1C", "L1C", "D1C", "S1C"};
  if (opt.use_gps) h.obs_types.push_back({'G', types});
  if (opt.use_galileo) h.obs_types.push_back({'E', types});

  const double mask_rad = DegToRad(opt.elevation_mask_deg);
  const double lambda = kLambdaL1_m;
  const double c = kSpeedOfLight_mps;
  const double sigma_scale_mp = fm;
  const KlobucharParams kNoIono{};
  const long n_epochs = static_cast<long>(std::floor((end - start) / opt.interval_s + 1e-9)) + 1;
  out.obs.epochs.reserve(n_epochs);
  out.truth.reserve(n_epochs);

  struct Candidate {
    SatChannel* ch;
    RangeSolution rs;
    double range_err_orbit;  // true minus broadcast range along the line of sight
    double clock_err_m;
    AzEl azel;
    bool nlos = false;       // the direct ray is blocked: received by a reflection
    double nlos_excess_m = 0.0;
  };
  std::vector<Candidate> cands;

  for (long k = 0; k < n_epochs; ++k) {
    if (k > 0) rx_clock.Step(opt.interval_s);
    // the tracking model's receiver-wide draws: a fixed number per epoch, so
    // each stream's samples do not depend on the other sources
    bool duty_off = false;
    if (tk.enabled) {
      const double u_jump = clock_jump_rng.Uniform(), size = clock_jump_rng.Uniform(-1.0, 1.0);
      if (k > 0 && u_jump < tk.clock_jumps_per_hour * opt.interval_s / 3600.0) clock_jump_s += tk.clock_jump_max_s * size;
      duty_off = duty_rng.Uniform() < tk.duty_cycle_off_share;
    }
    const GpsTime T = start + k * opt.interval_s;  // receiver tag
    const double bias = f_clock * rx_clock.bias_s() + clock_jump_s;
    const double drift = f_clock * rx_clock.drift();
    const GpsTime t = T - bias;  // true reception time
    const double t_rel = t - start;
    const Eigen::Vector3d r_rx = antenna.PositionEcef(t);
    const Eigen::Vector3d v_rx = antenna.VelocityEcef(t);
    const double speed_mps = v_rx.norm();
    mp_arg.Advance(k == 0, t_rel, speed_mps, opt.interval_s);
    fade_arg.Advance(k == 0, t_rel, speed_mps, opt.interval_s);
    const double mp_arg_s = mp_arg.value, mp_arg_rate = mp_arg.rate, fade_arg_s = fade_arg.value;
    // the carrier loop's C/N0 deficit and extra hazard while moving scale with this (tracking "Motion")
    const double motion_factor = std::min(1.0, speed_mps / tk.motion_loss_speed_mps);
    const Geodetic geo = EcefToGeodetic(r_rx);
    const LocalFrame local(geo);
    const double doy = FractionalDayOfYear(t);
    const ZenithDelays zen = saast ? SaastamoinenZenithDelays(StandardAtmosphere(geo.h_m, opt.tropo_relative_humidity),
                                                              geo.lat_rad, geo.h_m)
                                   : Unb3mZenithDelays(geo.lat_rad, geo.h_m, doy);
    // GMF coefficients of the site and day (Saastamoinen truth); MJD of the GPS epoch 1980-01-06 is 44244
    const GmfCoefficients gmf = saast ? GmfAt(geo.lat_rad, geo.lon_rad, geo.h_m, 44244.0 + t.SecondsSinceEpoch() / 86400.0)
                                      : GmfCoefficients{};

    // candidates: above the mask and not occluded
    cands.clear();
    for (auto& [sat, ch] : channels) {
      const KeplerEphemeris* eph = SelectEph(ch, t);
      if (!eph) {
        ch.tracking = false;
        continue;
      }
      // quick elevation test before the light-time solution
      const SatState rough = EvaluateEphemeris(*eph, t - 0.075);
      const Eigen::Vector3d d_enu = local.C_ge() * (rough.r_ecef_m - r_rx);
      if (d_enu.z() < std::sin(mask_rad - 0.02) * d_enu.norm()) {
        ch.tracking = false;
        continue;
      }
      // broadcast residuals vary over hours: evaluate them once, at the approximate transmit time
      Eigen::Vector3d dr_orbit = Eigen::Vector3d::Zero(), dv_orbit = Eigen::Vector3d::Zero();
      double dclock_m = 0.0, dclock_rate_mps = 0.0;
      const double t_tx_rel = t_rel - 0.075;
      if (fo > 0.0) {
        Eigen::Vector3d er, ea, ec;
        RacAxes(rough, &er, &ea, &ec);
        dr_orbit = fo * (ch.orbit_r.Value(t_tx_rel) * er + ch.orbit_a.Value(t_tx_rel) * ea +
                         ch.orbit_c.Value(t_tx_rel) * ec);
        dv_orbit = fo * (ch.orbit_r.Rate(t_tx_rel) * er + ch.orbit_a.Rate(t_tx_rel) * ea +
                         ch.orbit_c.Rate(t_tx_rel) * ec);
      }
      if (fc > 0.0) {
        dclock_m = fc * ch.clock.Value(t_tx_rel);
        dclock_rate_mps = fc * ch.clock.Rate(t_tx_rel);
      }
      // the blend is an orbit error: off with the orbit model (an exact receiver keeps the broadcast orbit)
      const bool blend = opt.orbit_truth == OrbitTruth::kBlend && fo > 0.0;
      const double max_age_s = ch.sat.sys == System::kGalileo ? 10800.0 : 7201.0;
      auto truth_fn = [&, eph](const GpsTime& tx) {
        SatState s = blend ? BlendedBroadcastState(ch.blend_sets, tx, max_age_s) : EvaluateEphemeris(*eph, tx);
        s.r_ecef_m += dr_orbit;
        s.v_ecef_mps += dv_orbit;
        s.clock_s += dclock_m / c;
        s.clock_drift_sps += dclock_rate_mps / c;
        return s;
      };
      Candidate cd{&ch, SolveRange(truth_fn, r_rx, t), 0.0, dclock_m, {}};
      cd.azel = AzimuthElevationEnu(local.C_ge() * cd.rs.u_rx_to_sat);
      if (cd.azel.el_rad < mask_rad) {
        ch.tracking = false;
        continue;
      }
      if (occlusion && occlusion->IsBlocked(t, r_rx, cd.rs.u_rx_to_sat)) {
        // blocked: tracked only on a reflected path (NLOS), if the scene offers one
        if (!opt.nlos.enabled || !occlusion->NlosReflection(t, r_rx, cd.rs.u_rx_to_sat, &cd.nlos_excess_m)) {
          ch.tracking = false;
          continue;
        }
        cd.nlos = true;
      }
      // the orbit error seen along the line of sight (first order in its size)
      cd.range_err_orbit = cd.rs.u_rx_to_sat.dot(dr_orbit);
      if (blend) {
        // and the blend's difference from the set the receiver uses (the nearest)
        const SatState bc = EvaluateEphemeris(*eph, cd.rs.t_tx);
        const SatState tr = BlendedBroadcastState(ch.blend_sets, cd.rs.t_tx, max_age_s);
        cd.range_err_orbit += cd.rs.u_rx_to_sat.dot(RotateEarth(tr.r_ecef_m - bc.r_ecef_m, t - cd.rs.t_tx));
        cd.clock_err_m += c * (tr.clock_s - bc.clock_s);
      }
      cands.push_back(cd);
    }
    // scheduled dropouts keep the highest satellites
    for (const auto& d : opt.dropouts) {
      const double tt = T - start;
      if (tt >= d.start_s && tt < d.start_s + d.duration_s) {
        std::stable_sort(cands.begin(), cands.end(),
                         [](const Candidate& a, const Candidate& b) { return a.azel.el_rad > b.azel.el_rad; });
        for (size_t i = static_cast<size_t>(d.keep); i < cands.size(); ++i) cands[i].ch->tracking = false;
        if (cands.size() > static_cast<size_t>(d.keep)) cands.resize(d.keep);
      }
    }
    std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.ch->sat < b.ch->sat; });

    ObsEpoch epoch;
    epoch.t = T;
    EpochTruth truth;
    truth.t_rx_true = t;
    truth.clock_bias_s = bias;
    truth.clock_drift = drift;
    truth.clock_jump_s = clock_jump_s;
    truth.r_antenna_ecef = r_rx;
    // the antenna's attitude now and kRateStep_s on (wind-up, scatterers on the vehicle)
    Eigen::Matrix3d C_ea, C_ea_next;
    const bool have_attitude = (opt.phase_windup || body_multipath) && antenna.AttitudeEcef(t, &C_ea) &&
                               antenna.AttitudeEcef(t + kRateStep_s, &C_ea_next);
    for (Candidate& cd : cands) {
      SatChannel& ch = *cd.ch;
      const RangeSolution& rs = cd.rs;
      const double el = cd.azel.el_rad, az = cd.azel.az_rad;
      // line-of-sight rates for the atmosphere and multipath derivatives
      const Eigen::Vector3d v_rel = rs.sat.v_ecef_mps - v_rx;
      const Eigen::Vector3d u_dot = (v_rel - rs.u_rx_to_sat * rs.u_rx_to_sat.dot(v_rel)) / rs.range_m;
      const Eigen::Vector3d u_enu = local.C_ge() * rs.u_rx_to_sat;
      const Eigen::Vector3d ud_enu = local.C_ge() * u_dot;
      const double el_dot = ud_enu.z() / std::max(1e-6, std::cos(el));
      // the line of sight kRateStep_s on, for the rates by finite differences of the geometry
      const Eigen::Vector3d& u = rs.u_rx_to_sat;
      const Eigen::Vector3d u_next = (u + kRateStep_s * (v_rel - v_rel.dot(u) * u) / rs.range_m).normalized();
      const double hz2 = u_enu.x() * u_enu.x() + u_enu.y() * u_enu.y();
      const double az_dot = (u_enu.y() * ud_enu.x() - u_enu.x() * ud_enu.y()) / std::max(1e-12, hz2);

      // the slowly varying part of the phase range: troposphere, ionosphere, phase multipath,
      // with their rates (geometry terms by a central difference along the line-of-sight motion,
      // random processes analytically)
      constexpr double kH = 0.05;
      const double e_m = std::max(el - el_dot * kH, DegToRad(1.0)), e_p = std::max(el + el_dot * kH, DegToRad(1.0));
      const double e0 = std::max(el, DegToRad(1.0));
      double wet_res, wet_res_rate;
      tropo_wet.ValueAndRate(t_rel, &wet_res, &wet_res_rate);
      const MappingFactors m0 = saast ? GmfMapping(gmf, e0) : NiellMapping(e0, geo.lat_rad, geo.h_m, doy);
      const MappingFactors mm = saast ? GmfMapping(gmf, e_m) : NiellMapping(e_m, geo.lat_rad, geo.h_m, doy);
      const MappingFactors mpl = saast ? GmfMapping(gmf, e_p) : NiellMapping(e_p, geo.lat_rad, geo.h_m, doy);
      const double zw = zen.wet_m + wet_res;
      const double tropo = ft * (zen.hydrostatic_m * m0.hydrostatic + zw * m0.wet);
      const double tropo_rate =
          ft * ((zen.hydrostatic_m * (mpl.hydrostatic - mm.hydrostatic) + zw * (mpl.wet - mm.wet)) / (2 * kH) +
                wet_res_rate * m0.wet);
      double iono = 0.0, iono_rate = 0.0;
      if (fi > 0.0 && tec_truth) {
        // the TEC field through the thin shell, its rate by the same central difference
        const double ts = t.SecondsSinceEpoch();
        const double d0 = tec.SlantDelayL1M(geo, {az, el}, ts);
        const double dp = tec.SlantDelayL1M(geo, {az + az_dot * kH, el + el_dot * kH}, ts + kH);
        const double dm = tec.SlantDelayL1M(geo, {az - az_dot * kH, el - el_dot * kH}, ts - kH);
        iono = fi * d0;
        iono_rate = fi * (dp - dm) / (2 * kH);
      } else if (fi > 0.0) {
        const KlobucharParams& kp = nav.gps_iono.valid ? nav.gps_iono : kNoIono;
        const double k0 = KlobucharDelay(kp, geo, {az, el}, t.tow_s(), true).delay_s;
        const double kpl = KlobucharDelay(kp, geo, {az + az_dot * kH, el + el_dot * kH}, (t + kH).tow_s(), true).delay_s;
        const double kmn = KlobucharDelay(kp, geo, {az - az_dot * kH, el - el_dot * kH}, (t - kH).tow_s(), true).delay_s;
        double g, g_rate, sres, sres_rate;
        iono_common.ValueAndRate(t_rel, &g, &g_rate);
        ch.iono.ValueAndRate(t_rel, &sres, &sres_rate);
        const double factor = 1.0 + g + sres;
        iono = factor > 0.0 ? fi * c * k0 * factor : 0.0;
        iono_rate = factor > 0.0 ? fi * c * ((kpl - kmn) / (2 * kH) * factor + k0 * (g_rate + sres_rate)) : 0.0;
      }
      double mp_ph = 0.0, mp_rate = 0.0;
      if (fm > 0.0 && opt.mp_phase_alpha > 0.0) {
        const double fall = std::exp(-RadToDeg(el) / opt.mp_elevation_scale_deg);
        const double alpha = std::min(0.99, fm * opt.mp_phase_alpha * fall);
        const double alpha_rate = alpha < 0.99 ? -alpha * RadToDeg(1.0) / opt.mp_elevation_scale_deg * el_dot : 0.0;
        double wander, wander_rate;
        ch.mp_phase.ValueAndRate(mp_arg_s, &wander, &wander_rate);
        wander_rate *= mp_arg_rate;
        const double k_h = 4.0 * M_PI * opt.mp_reflector_height_m / lambda;
        const double psi = k_h * std::sin(el) + ch.mp_phase0 + 2.0 * M_PI * wander;
        const double psi_rate = k_h * std::cos(el) * el_dot + 2.0 * M_PI * wander_rate;
        const TwoRay ray = TwoRayPhase(alpha, psi, psi_rate, alpha_rate);
        mp_ph = ray.phase_m;
        mp_rate = ray.rate_mps;
      }
      double mp_code = sigma_scale_mp * std::exp(-RadToDeg(el) / opt.mp_elevation_scale_deg) * ch.mp_code.Value(mp_arg_s);
      // a wall's specular reflection: a second ray whose excess path delta
      // follows the geometry (and so the vehicle's motion); its rate by a
      // difference over 10 ms of the same geometry
      double delta = 0.0;
      if (!cd.nlos && fm > 0.0 && opt.mp_wall_alpha > 0.0 && occlusion &&
          occlusion->Reflection(t, r_rx, rs.u_rx_to_sat, &delta)) {
        double delta2 = delta;
        // the receiver and the line of sight kRateStep_s on
        if (!occlusion->Reflection(t + kRateStep_s, r_rx + kRateStep_s * v_rx, u_next, &delta2)) delta2 = delta;
        const double alpha = std::min(0.99, fm * opt.mp_wall_alpha);
        const TwoRay ray = TwoRayPhase(alpha, 2.0 * M_PI * delta / lambda + ch.mp_phase0 + 1.0,
                                       2.0 * M_PI * (delta2 - delta) / kRateStep_s / lambda);
        mp_ph += ray.phase_m;
        mp_rate += ray.rate_mps;
        // the DLL sees the delayed ray up to about half its correlator spacing
        const double half_spacing = 0.5 * opt.correlator_spacing_chips * kChipCa_m;
        mp_code += alpha * std::min(delta, half_spacing) * ray.cos_psi / (1.0 + alpha * ray.cos_psi);
      }

      // NLOS: the reflected path's excess length and its rate (a difference
      // over 10 ms of the same geometry, as for the wall multipath)
      double nlos_m = 0.0, nlos_rate = 0.0;
      if (cd.nlos) {
        nlos_m = cd.nlos_excess_m;
        double nlos2 = nlos_m;
        if (occlusion->NlosReflection(t + kRateStep_s, r_rx + kRateStep_s * v_rx, u_next, &nlos2))
          nlos_rate = (nlos2 - nlos_m) / kRateStep_s;
      }

      // phase wind-up: the receiver's attitude against a nominal satellite
      // antenna frame, continued in whole cycles; its rate by a difference over 10 ms
      double windup = 0.0, windup_rate = 0.0;
      if (opt.phase_windup && have_attitude) {
        Eigen::Vector3d xs, ys;
        NominalSatelliteDipoles(rs.sat.r_ecef_m, rs.sat.v_ecef_mps, &xs, &ys);
        windup = ContinueWindup(PhaseWindupCycles(-u, xs, ys, C_ea.col(0), C_ea.col(1)), ch.windup_cyc);
        const double windup2 =
            ContinueWindup(PhaseWindupCycles(-u_next, xs, ys, C_ea_next.col(0), C_ea_next.col(1)), windup);
        windup_rate = (windup2 - windup) / kRateStep_s;
        ch.windup_cyc = windup;
      }
      // multipath from scatterers on the vehicle, fixed in its frame; rate by a finite difference
      if (body_multipath && have_attitude) {
        const double alpha = std::min(0.99, fm * opt.mp_body_alpha);
        for (const Eigen::Vector3d& p_a : body_scatterers) {
          const double delta = p_a.norm() - u.dot(C_ea * p_a);
          const double delta_next = p_a.norm() - u_next.dot(C_ea_next * p_a);
          const TwoRay ray = TwoRayPhase(alpha, 2.0 * M_PI * delta / lambda,
                                         2.0 * M_PI * (delta_next - delta) / kRateStep_s / lambda);
          mp_ph += ray.phase_m;
          mp_rate += ray.rate_mps;
          // (each ray as if it were alone, as for the wall; delta is a few metres, far inside the
          // correlator's half spacing, so the code sees all of it)
          mp_code += alpha * delta * ray.cos_psi / (1.0 + alpha * ray.cos_psi);
        }
      }

      // signal strength and thermal noise
      // survey: the legacy shape, horizon + (zenith - horizon) sqrt(sin el).
      // Tracking model: linear in sin el, the first-order shape of a patch
      // antenna's gain pattern (a right-hand circularly polarised patch loses
      // about 10 to 15 dB from zenith to the horizon; e.g. the patch pattern
      // of Kaplan and Hegarty, "Understanding GPS/GNSS", 3rd ed., antenna
      // chapter), plus a fading process for shadowing by what the scene does
      // not model (trees, vehicles, diffraction at building edges). A line of
      // sight that the scene blocks is not tracked at all (as before).
      const double cn0_nominal =
          tk.enabled ? opt.cn0_zenith_dbhz - (opt.cn0_zenith_dbhz - opt.cn0_horizon_dbhz) * (1.0 - std::sin(el)) +
                           ch.fading.Value(fade_arg_s)
                     : opt.cn0_horizon_dbhz + (opt.cn0_zenith_dbhz - opt.cn0_horizon_dbhz) *
                                                  std::sqrt(std::max(0.0, std::sin(el)));
      const double cn0 = cn0_nominal - (cd.nlos ? opt.nlos.reflection_loss_db : 0.0) +
                         fn * opt.cn0_sigma_db * ch.noise.Normal();
      const double cn0_ratio = DbToRatio(cn0);
      const double T_int = opt.integration_time_s, d = opt.correlator_spacing_chips;
      const double sigma_code = kChipCa_m * std::sqrt(opt.dll_bandwidth_hz * d / (2.0 * cn0_ratio) *
                                                      (1.0 + 2.0 / (T_int * cn0_ratio * (2.0 - d))));
      const double sigma_phase = lambda / (2.0 * M_PI) *
                                 std::sqrt(opt.pll_bandwidth_hz / cn0_ratio * (1.0 + 1.0 / (2.0 * T_int * cn0_ratio)));
      const double sigma_dopp = 1.0 / (2.0 * M_PI * T_int) *
                                std::sqrt(4.0 * opt.fll_bandwidth_hz / cn0_ratio * (1.0 + 1.0 / (T_int * cn0_ratio)));
      const double n_code = fn * sigma_code * ch.noise.Normal();
      const double n_phase = fn * sigma_phase * ch.noise.Normal();
      const double n_dopp = fn * sigma_dopp * ch.noise.Normal();
      if (fn > 0.0 && cn0 < opt.min_cn0_dbhz) {
        ch.tracking = false;
        continue;
      }

      // NLOS: a switch between the direct and a reflected path, or from one
      // wall to another (the excess path jumps by more than 10 cm beyond its
      // rate), costs the carrier lock: the phase restarts as a new lock
      // (switch_keeps_lock: the phase steps by the change less its whole cycles, unflagged)
      bool lost_at_switch = false;  // lost at an NLOS switch: a new lock follows a phase only if one was reported
      if (opt.nlos.enabled && ch.tracking &&
          (cd.nlos != ch.nlos ||
           (cd.nlos && std::fabs(nlos_m - ch.nlos_excess_m - nlos_rate * opt.interval_s) > 0.1))) {
        if (opt.nlos.switch_keeps_lock) {
          const double step_m = nlos_m - ch.nlos_excess_m - (cd.nlos && ch.nlos ? nlos_rate * opt.interval_s : 0.0);
          ch.ambiguity_cyc -= static_cast<int64_t>(std::llround(step_m / lambda));
        } else {
          ch.tracking = false;
          lost_at_switch = true;
        }
      }
      ch.nlos = cd.nlos;
      ch.nlos_excess_m = nlos_m;
      // lock: a new lock draws a fresh ambiguity; a slip adds a whole number of cycles
      bool lli = false;
      const bool new_lock = !ch.tracking;
      if (!ch.tracking) {
        ch.tracking = true;
        ch.ambiguity_cyc = ch.ambiguity.UniformInt(-2000000, 2000000);
        lli = true;
      } else if (fs > 0.0) {
        const double rate = opt.slips_per_hour * fs * (cn0 < opt.weak_cn0_dbhz ? 10.0 : 1.0);
        if (ch.slips.Uniform() < rate * opt.interval_s / 3600.0) {
          int64_t jump = ch.slips.UniformInt(1, 20);
          if (ch.slips.Uniform() < 0.5) jump = -jump;
          ch.ambiguity_cyc += jump;
          lli = true;
        }
      }
      // the tracking model: phase lock, half cycles, undetected slips, ADR resets, duty cycling
      bool phase_valid = true, half_flag = false, undetected = false;
      double pull_in_mps = 0.0;
      if (tk.enabled) {
        // fixed draws per satellite-epoch and stream
        const double u_loss = ch.loss_of_lock.Uniform(), u_delay = ch.loss_of_lock.Uniform();
        const double u_jsign = ch.loss_of_lock.Uniform();
        const int64_t reacq_jump = JumpCycles(&ch.loss_of_lock, u_jsign, 1000);
        const double u_half_clear = ch.half_cycle.Uniform(), u_half_shift = ch.half_cycle.Uniform();
        const double u_us = ch.undetected_slips.Uniform(), u_us_sign = ch.undetected_slips.Uniform();
        const int64_t us_jump = JumpCycles(&ch.undetected_slips, u_us_sign, 20);
        const double u_adr = ch.adr_resets.Uniform(), u_adr_sign = ch.adr_resets.Uniform();
        const int64_t adr_jump = JumpCycles(&ch.adr_resets, u_adr_sign, 100000);
        const double n_pull = ch.pull_in.Normal();
        const double u_relock = ch.lli_reports.Uniform(), u_restart_lli = ch.lli_reports.Uniform();
        // a loss at this epoch: re-acquisition after the minimum + an exponential delay
        const double reacquire_after_loss_s =
            t_rel + tk.reacquire_min_s - (tk.reacquire_mean_s - tk.reacquire_min_s) * std::log(1.0 - u_delay);
        // the carrier loop's C/N0: the reported one less the motion deficit (fast fading)
        const double cn0_loop = cn0 - (tk.motion_loss_db > 0.0 ? tk.motion_loss_db * motion_factor : 0.0);
        const bool can_lock = tk.phase_min_cn0_dbhz <= 0.0 || cn0_loop >= tk.phase_min_cn0_dbhz;
        if (ch.phase_lock && !can_lock && !new_lock) {
          ch.phase_lock = false;  // below the receiver's threshold: lost at once
          ch.reacquire_at_s = reacquire_after_loss_s;
        }
        bool restart = false;        // a new phase arc starts at this epoch
        bool after_missing = false;  // and the phase was missing at the epoch before
        if (new_lock) {
          ch.phase_gap = false;
          if (can_lock) {
            ch.phase_lock = true;
            restart = true;
            after_missing = !(lost_at_switch && ch.phase_reported);
          } else {
            ch.phase_lock = false;  // locks at the first epoch it can
            ch.reacquire_at_s = t_rel;
          }
        } else if (ch.phase_lock) {
          const double hazard =
              tk.lock_loss_max_hz / (1.0 + std::exp((cn0_loop - tk.lock_loss_cn0_dbhz) / tk.lock_loss_width_db)) +
              tk.motion_lock_loss_hz * motion_factor;
          if (u_loss < 1.0 - std::exp(-hazard * opt.interval_s)) {
            if (u_relock < tk.relock_share) {
              ch.ambiguity_cyc += reacq_jump;  // lost and locked again within the interval
              restart = true;
            } else {
              ch.phase_lock = false;
              ch.reacquire_at_s = reacquire_after_loss_s;
            }
          }
        } else if (t_rel >= ch.reacquire_at_s - 1e-9 && can_lock) {
          ch.phase_lock = true;
          ch.ambiguity_cyc += reacq_jump;
          restart = true;
          after_missing = true;
        }
        if (ch.phase_lock && !restart && u_adr < tk.adr_reset_rate) {
          ch.ambiguity_cyc += adr_jump;
          restart = true;
        }
        if (ch.phase_lock && duty_off) {
          ch.phase_gap = true;
        } else if (ch.phase_lock && ch.phase_gap) {
          ch.phase_gap = false;
          if (!restart) ch.ambiguity_cyc += adr_jump;
          restart = true;
        }
        phase_valid = ch.phase_lock && !duty_off;
        if (phase_valid && !restart && u_us < tk.undetected_slip_rate) {
          ch.ambiguity_cyc += us_jump;
          undetected = true;
        }
        // the half-cycle ambiguity: pending from a restart until resolved
        if (restart) {
          lli = !after_missing || u_restart_lli < tk.restart_lli_share;
          ch.half_pending = tk.half_cycle;
          ch.half_offset_cyc = tk.half_cycle && u_half_shift < tk.half_cycle_shift_probability ? 0.5 : 0.0;
          ch.lock_t_s = t_rel;
        } else if (ch.half_pending && phase_valid && t_rel - ch.lock_t_s >= tk.half_cycle_min_s - 1e-9 &&
                   u_half_clear < tk.half_cycle_rate) {
          ch.half_pending = false;
          // the receiver subtracts the half cycle it found; a decoder that flags the change (RTKLIB) sets bit 0
          if (ch.half_offset_cyc != 0.0 && tk.half_cycle_shift_lli) lli = true;
          ch.half_offset_cyc = 0.0;
        }
        half_flag = ch.half_pending;
        if (!phase_valid) lli = false;
        ch.phase_reported = phase_valid;  // (read only with ch.tracking, i.e. when this epoch was observed)
        // the pull-in frequency error of a fresh lock, integrated into the phase
        if (tk.pull_in_sigma_mps > 0.0) {
          if (restart) {
            ch.pull_in_x = n_pull;
            ch.pull_in_phase_m = 0.0;
          } else {
            ch.pull_in_x = pull_in_rho * ch.pull_in_x + std::sqrt(1.0 - pull_in_rho * pull_in_rho) * n_pull;
          }
          pull_in_mps = tk.pull_in_sigma_mps * std::exp(-(t_rel - ch.lock_t_s) / tk.pull_in_settle_s) * ch.pull_in_x;
          // the phase integrates the error the Doppler carries: the trapezoid between epochs
          if (!restart) ch.pull_in_phase_m += 0.5 * (ch.pull_in_prev_mps + pull_in_mps) * opt.interval_s;
          ch.pull_in_prev_mps = pull_in_mps;
          if (!ch.phase_lock) pull_in_mps = 0.0;
        }
      }

      const double clock_term = c * (bias - rs.sat.clock_s);
      const double rho_dot = rs.RangeRate(v_rx);
      SatObs so;
      so.sat = ch.sat;
      SignalObs s;
      s.code = "1C";
      s.pseudorange_m = rs.range_m + clock_term + tropo + iono + mp_code + nlos_m + n_code;
      s.phase_cyc = (rs.range_m + clock_term + tropo - iono + mp_ph + nlos_m + n_phase) / lambda +
                    static_cast<double>(ch.ambiguity_cyc);
      if (opt.phase_windup) s.phase_cyc += windup;
      if (tk.enabled)
        s.phase_cyc = phase_valid ? s.phase_cyc + ch.half_offset_cyc + ch.pull_in_phase_m / lambda : kNaN;
      const double phase_rate = rho_dot + c * (drift - rs.sat.clock_drift_sps) + tropo_rate - iono_rate + mp_rate +
                                nlos_rate + pull_in_mps;
      s.doppler_hz = -phase_rate / lambda + n_dopp;
      if (opt.phase_windup) s.doppler_hz -= windup_rate;
      s.cn0_dbhz = cn0;
      s.phase_lli = (lli ? kLliSlip : 0) | (phase_valid && half_flag ? kLliHalfCycle : 0);
      so.signals.push_back(s);
      epoch.sats.push_back(std::move(so));

      SatTruth st;
      st.sat = ch.sat;
      st.range_m = rs.range_m;
      st.az_rad = az;
      st.el_rad = el;
      st.sat_clock_error_m = cd.clock_err_m;
      st.orbit_error_los_m = cd.range_err_orbit;
      st.tropo_m = tropo;
      st.iono_m = iono;
      st.mp_code_m = mp_code;
      st.mp_phase_m = mp_ph;
      st.noise_code_m = n_code;
      st.noise_phase_m = n_phase;
      st.ambiguity_cyc = ch.ambiguity_cyc;
      st.half_cycle_offset_cyc = phase_valid ? ch.half_offset_cyc : 0.0;
      st.slip = lli;
      st.phase_valid = phase_valid;
      st.undetected_slip = undetected;
      st.nlos = cd.nlos;
      st.nlos_excess_m = nlos_m;
      st.windup_cyc = windup;
      st.pull_in_phase_m = phase_valid ? ch.pull_in_phase_m : 0.0;
      st.cn0_dbhz = cn0;
      truth.sats.push_back(st);
    }
    out.obs.epochs.push_back(std::move(epoch));
    out.truth.push_back(std::move(truth));
  }
  return out;
}

}  // namespace gvo::gnss
