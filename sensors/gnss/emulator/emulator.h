// The GNSS emulator: a single-frequency (GPS L1 C/A, Galileo E1) receiver.
//
// For each epoch on the receiver's clock it finds the satellites above the
// mask that the world does not block, solves the true range (true orbit and
// clock = broadcast + slowly varying residuals), adds the error models and
// returns code, carrier phase, Doppler, C/N0 and loss-of-lock flags.
//
// Error models (each with `enabled` and a `scale`; see EmulatorOptions):
// receiver clock (h0/h-2 process, optional 1 ms jumps), satellite orbit and
// clock residuals, troposphere (UNB3m + Niell + a zenith wet residual),
// ionosphere (Klobuchar x (1 + residual): code delayed, phase advanced),
// multipath (elevation dependent; code: band-limited process; phase: a
// reflected ray of relative amplitude alpha, bounded by a quarter cycle),
// thermal noise from C/N0 (DLL, PLL and FLL jitter formulas of Kaplan and
// Hegarty, "Understanding GPS/GNSS", 3rd ed., ch. 8), cycle slips, an
// elevation mask, sky occlusion and scheduled dropouts.
//
// Signs (RINEX 3.03): phase grows with range; Doppler is positive for an
// approaching satellite: D = -d(phase range)/dt / lambda.
//
// Determinism: every random stream is its own Rng, seeded by DeriveSeed from
// StreamSeeds (per satellite streams add the satellite index). Changing one
// stream's seed changes only that stream's samples.
//
// Emulate is a driver over the stages in sensors/gnss/emulator/: channels (per-satellite
// state, seeding), satellite truth, propagation, multipath, signal and tracking, each with its
// own header and test (docs/architecture.md, "The emulator in stages").
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sensors/common/validation.h"
#include "sensors/gnss/emulator/atmosphere_truth.h"
#include "sensors/gnss/emulator/error_process.h"
#include "sensors/gnss/emulator/occlusion.h"
#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/observation.h"

namespace gvo::gnss {

// An error model switch: the model's effect is multiplied by Factor().
struct ErrorSwitch {
  bool enabled = true;
  double scale = 1.0;
  double Factor() const { return enabled ? scale : 0.0; }
};

// A scheduled dropout: from start_s (seconds after the first epoch) for
// duration_s, keep only the `keep` highest satellites (0 = none).
struct Dropout {
  double start_s = 0.0;
  double duration_s = 15.0;
  int keep = 0;
};

// The names of the random streams, in the order the emulator documents them.
extern const char* const kStreamNames[9];
// The streams of the tracking model (TrackingOptions), one per noise source.
// They are kept apart from kStreamNames so that a run without the tracking
// model (the survey profile) lists and draws exactly what it did before.
extern const char* const kTrackingStreamNames[9];
// The streams of the independent atmosphere truth (EmulatorOptions::iono_truth
// kTecField: the travelling disturbances' waves), drawn and listed only when used.
extern const char* const kTruthStreamNames[1];

// Where the emulator's true atmosphere and orbits come from (atmosphere_truth.h).
// The first of each is the legacy model (the survey profile).
// - Troposphere: the estimator's UNB3m + Niell, or Saastamoinen zenith delays
//   from a standard-atmosphere site with a relative humidity, mapped by the
//   GMF; either plus the zenith wet residual process.
// - Ionosphere: the broadcast Klobuchar model times (1 + residuals), or the
//   TEC field of TecField through a thin shell (the residual fractions are
//   then unused).
// - Orbit and satellite clock with a navigation file: the nearest broadcast
//   set (which jumps where the receiver changes set), or a blend of the two
//   sets around t (BlendedBroadcastState, ephemeris.h), continuous in
//   position, velocity and clock; either plus the residual processes.
enum class TropoTruth { kUnb3mNiell, kSaastamoinenGmf };
enum class IonoTruth { kKlobuchar, kTecField };
enum class OrbitTruth { kNearestSet, kBlend };
// Names in scenario files, in enum order.
const std::vector<std::string>& TropoTruthNames();  // unb3m_niell, saastamoinen_gmf
const std::vector<std::string>& IonoTruthNames();   // klobuchar, tec_field
const std::vector<std::string>& OrbitTruthNames();  // nearest_set, blend

// The phase tracking model of the receiver profiles (receiver_profile.h).
// Off (enabled = false, the survey profile): the legacy model, where the
// phase is present whenever the code is. On:
// - C/N0 = cn0_zenith - (cn0_zenith - cn0_horizon) (1 - sin el) + fading
//   (a smooth process in dB for shadowing by unmodelled obstacles) + the
//   C/N0 noise of EmulatorOptions. With fading_speed_ref_mps > 0 the fading
//   runs in fading_time_rate t + (distance travelled) / fading_speed_ref_mps
//   instead of t: a car's signals fade as it drives past obstacles and hold
//   while it stands (UrbanNav's M8T: C/N0 changes by 1.1 dB RMS from one
//   second to the next standing, 4.5 dB moving; gvo gnss-stats).
// - Motion: the carrier loop tracks the instantaneous signal, which fades
//   deeply at the carrier's wavelength scale as the antenna moves through
//   the multipath field (small-scale fading: a 19 cm pattern crossed at tens
//   of hertz), while the reported C/N0 is an average. So the lock decisions
//   (the loss hazard and phase_min_cn0_dbhz) see the C/N0 less
//   motion_loss_db x min(1, speed / motion_loss_speed_mps). UrbanNav's M8T
//   reports phase on 79 / 100 / 99 / 100 % of its sat-epochs at 25-30 /
//   30-35 / 35-40 / 40-45 dB-Hz standing, and on 7 / 44 / 74 / 88 % moving
//   at 5 m/s or more (9 / 50 / 86 / 98 % between 0.5 and 5 m/s). Moving, it
//   also restarts its arcs at any C/N0 (22 % of its phase sat-epochs at
//   40-45 dB-Hz start an arc, against 1.4 % standing): motion_lock_loss_hz
//   adds a hazard at any C/N0, x the same speed factor.
// - Phase lock is lost at a hazard that rises as C/N0 falls,
//   lock_loss_max_hz / (1 + exp((C/N0 - lock_loss_cn0_dbhz) / lock_loss_width_db)),
//   so the probability per epoch is 1 - exp(-hazard dt). The phase is then
//   missing until re-acquisition after reacquire_min_s + an exponential
//   delay of mean reacquire_mean_s - reacquire_min_s. On re-acquisition the
//   LLI bit 0 is set and the ambiguity jumps by a random integer. Code and
//   Doppler stay available while the phase is lost. A share relock_share of
//   the hazard's losses re-lock within the interval instead: the phase is
//   there at the next epoch with LLI bit 0 and a new ambiguity. Only a share
//   restart_lli_share of the restarts after a missing phase (a new lock, a
//   re-acquisition; not the phone's ADR resets and duty-cycle returns, which
//   are always flagged) carry LLI bit 0; the others start silently with a new
//   ambiguity (the u-blox M8T on UrbanNav flags 6 % of them, and its phase
//   across a one-epoch gap without the flag is off by 1.4 m in the median,
//   gvo gnss-stats): only the gap tells that the arc is new. With phase_min_cn0_dbhz
//   > 0, the lock is also lost at once at an epoch whose C/N0 is below that,
//   and a phase locks (first or again) only at an epoch at or above it: a
//   receiver reports no carrier phase on signals it cannot hold (the u-blox
//   M8T: none below 20 dB-Hz and 0.9 % at 20-25 on UrbanNav, gvo gnss-stats).
// - Pull-in (pull_in_sigma_mps > 0): after every phase (re)start the carrier
//   loop still has a frequency error while it settles (an FLL-assisted PLL
//   pulling in; Kaplan and Hegarty, Understanding GPS, 2nd ed., 2006,
//   section 5.6). The error is sigma exp(-age / pull_in_settle_s) x a
//   first-order Gauss-Markov process of unit variance and correlation time
//   pull_in_tau_s, age = time since the restart; the phase carries its
//   integral (from 0 at the restart, by the trapezoid between epochs) and
//   the Doppler the error itself. The
//   figures of the ublox profile are fitted to the M8T's DDs by arc age on
//   UrbanNav (docs/scenario.md).
// - Half-cycle ambiguity (half_cycle): from every (re-)acquisition the LLI
//   bit 1 is set until the ambiguity is resolved, with probability
//   half_cycle_rate per later epoch (so for 1 / half_cycle_rate epochs on
//   average). With probability half_cycle_shift_probability the flagged
//   epochs carry a phase offset of exactly half a cycle, which is removed
//   when the flag clears. The ambiguity is not resolved before
//   half_cycle_min_s after the restart (the receiver needs bit sync and a
//   subframe preamble, every 6 s, to know the data bit's polarity). With
//   half_cycle_shift_lli the epoch where a half cycle is removed carries
//   LLI bit 0, as RTKLIB's u-blox decoder (convbin) flags any change of the
//   "half cycle subtracted" bit of UBX-RXM-RAWX's trkStat as a slip.
// - Undetected slips: an integer jump with no LLI, undetected_slip_rate per
//   satellite-epoch in lock.
// - Phone receivers: the accumulated delta range resets (LLI bit 0, a new
//   ambiguity) with probability adr_reset_rate per satellite-epoch;
//   duty cycling removes the phase of every satellite on a share
//   duty_cycle_off_share of the epochs (the next phase carries LLI bit 0 and
//   a new ambiguity); the receiver clock jumps by a uniform amount in
//   +-clock_jump_max_s at clock_jumps_per_hour, in code and phase alike.
struct TrackingOptions {
  bool enabled = false;
  double fading_sigma_db = 0.0;       // RMS of the C/N0 fading process, dB
  double fading_period_min_s = 2.0;   // its band, s
  double fading_period_max_s = 60.0;
  // the fading's argument: time (0), or fading_time_rate x time + distance / fading_speed_ref_mps,
  // so that its periods are in metres of travel (shadowing is a property of places) plus a
  // slower change while standing (the lines of sight move across the obstacles)
  double fading_speed_ref_mps = 0.0;
  double fading_time_rate = 1.0;
  // the carrier loop's C/N0 deficit while moving: the lock-loss hazard and the phase threshold
  // see C/N0 - motion_loss_db x min(1, speed / motion_loss_speed_mps)
  double motion_loss_db = 0.0;
  double motion_loss_speed_mps = 1.0;
  // and a hazard of losing the lock while moving at any C/N0, x min(1, speed / motion_loss_speed_mps), 1/s
  double motion_lock_loss_hz = 0.0;
  // The world's part in the fading and the motion deficit (the fast fading of the direct ray
  // against what the buildings scatter): with a reference share r > 0, fading_sigma_db,
  // motion_loss_db and motion_lock_loss_hz are those of an epoch at which the share r of the
  // satellites above the mask is blocked (NLOS included), and they scale with the epoch's
  // blocked share b as b / r (open sky: none). 0: off, the full size at every epoch; else at
  // least 0.05 (the scale is at most 1 / r).
  double clutter_ref_share = 0.0;
  double lock_loss_max_hz = 1.0;      // hazard of losing phase lock at very low C/N0, 1/s
  double lock_loss_cn0_dbhz = 22.0;   // C/N0 at half that hazard
  double lock_loss_width_db = 2.0;    // logistic width, dB
  double reacquire_min_s = 1.0;       // phase re-acquisition delay: minimum
  double reacquire_mean_s = 3.0;      // and mean (>= minimum), s
  double phase_min_cn0_dbhz = 0.0;    // no phase lock below this C/N0 (0: any), dB-Hz
  double pull_in_sigma_mps = 0.0;     // a fresh lock's carrier frequency error, RMS at lock, m/s (0: off)
  double pull_in_tau_s = 1.25;        // its correlation time, s
  double pull_in_settle_s = 6.0;      // e-folding time of its envelope after the lock, s
  bool half_cycle = false;            // model the half-cycle ambiguity (LLI bit 1)
  double relock_share = 0.0;          // share of hazard losses re-locked within the interval, [0, 1]
  double restart_lli_share = 1.0;     // share of restarts after a missing phase flagged with LLI bit 0, [0, 1]
  double half_cycle_rate = 0.25;      // per epoch probability that it is resolved, (0, 1]
  double half_cycle_min_s = 0.0;      // and not before this time after the restart, s
  double half_cycle_shift_probability = 0.5;  // share of flagged spans off by half a cycle
  bool half_cycle_shift_lli = false;  // the removal of that half cycle sets LLI bit 0
  bool half_cycle_flag = true;        // LLI bit 1 set while the half cycle is pending (false: a
                                      // receiver, or a log converter, that does not report it)
  double undetected_slip_rate = 0.0;  // per satellite-epoch in lock
  double adr_reset_rate = 0.0;        // per satellite-epoch in lock
  double duty_cycle_off_share = 0.0;  // share of epochs with no phase at all, [0, 1)
  double clock_jumps_per_hour = 0.0;  // receiver clock discontinuities
  double clock_jump_max_s = 1e-3;     // their size: uniform in +-this, s
  // The ranges, each key by its scenario name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

// Non-line-of-sight (NLOS) reception: a satellite whose direct ray the scene
// blocks, but whose signal reaches the antenna by a specular reflection off a
// building face (SkyOcclusion::NlosReflection), is tracked on the reflected
// path alone. Code, phase and Doppler all carry the reflected path's excess
// length and its rate of change (the code in full: there is no direct signal
// for the correlator to hold on to), and C/N0 is lower by
// reflection_loss_db. A switch between the direct and a reflected path (or
// from one wall to another) costs the carrier lock: the phase restarts with
// LLI bit 0 and a new ambiguity, as after any new lock. With
// switch_keeps_lock the carrier loop holds on instead: the phase steps by the
// path change less the whole cycles the loop cannot see, a step in [-lambda/2,
// lambda/2] with no LLI (an unflagged jump; the code steps in full). See Groves, "Principles of GNSS, Inertial, and
// Multisensor Integrated Navigation Systems", 2nd ed., 2013, sec. 10.4, and
// Groves et al., "How does non-line-of-sight reception differ from multipath
// interference?", Inside GNSS, Nov/Dec 2013: an NLOS signal is attenuated by
// the reflection and, as the reflection reverses the circular polarisation,
// by the antenna's weaker gain for left-hand polarisation (Jiang and Groves,
// GPS Solutions 18(1), 2014, use that polarisation difference to detect NLOS).
struct NlosOptions {
  bool enabled = false;             // off: a blocked line of sight is not tracked (survey)
  double reflection_loss_db = 8.0;  // C/N0 loss of the reflected signal against a direct one, dB
  bool switch_keeps_lock = false;   // a path switch steps the phase (no LLI) instead of restarting it
  // The ranges, each key by its scenario name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

// A receiver inside the vehicle (a phone on the dashboard of a car), a property of the
// installation: a line of sight through the roof loses roof_loss_db; one through the glass, the
// windshield (within windshield_half_width_deg of the vehicle's forward axis, below
// windshield_top_deg of elevation in the vehicle's frame) or a side or rear window (below
// window_top_deg), loses glass_loss_db. Needs the antenna's attitude: a trajectory without one
// (a StaticAntenna) has no cabin. An NLOS ray is judged by its satellite's direction. Off:
// roof_loss_db and glass_loss_db 0 (as DisableAllErrors leaves it).
struct CabinOptions {
  double roof_loss_db = 0.0;
  double glass_loss_db = 0.0;
  double windshield_half_width_deg = 50.0;
  double windshield_top_deg = 45.0;
  double window_top_deg = 25.0;
  bool enabled() const { return roof_loss_db > 0.0 || glass_loss_db > 0.0; }
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

struct StreamSeeds {
  uint64_t base = 1;                          // the scenario seed
  std::map<std::string, uint64_t> overrides;  // per-stream seeds (stream name -> seed)
  uint64_t Seed(const std::string& stream) const;
};

struct EmulatorOptions {
  double interval_s = 1.0;          // epoch spacing on the receiver clock
  double elevation_mask_deg = 10.0;
  bool use_gps = true;
  bool use_galileo = true;

  ErrorSwitch receiver_clock;
  ClockOptions clock;

  ErrorSwitch orbit;
  double orbit_radial_sigma_m = 0.3;  // broadcast orbit residual, radial / along / cross
  double orbit_along_sigma_m = 1.0;
  double orbit_cross_sigma_m = 0.6;

  ErrorSwitch satellite_clock;
  double sat_clock_sigma_m = 0.5;     // broadcast clock residual (1.7 ns)

  ErrorSwitch troposphere;
  double tropo_wet_residual_sigma_m = 0.02;  // zenith wet delay not in UNB3m
  TropoTruth tropo_truth = TropoTruth::kUnb3mNiell;  // the true model (ublox, phone: saastamoinen_gmf)
  double tropo_relative_humidity = 0.7;     // site humidity of the Saastamoinen truth, [0, 1]

  ErrorSwitch ionosphere;
  double iono_residual_fraction = 0.3;  // Klobuchar is wrong by ~30 % RMS (common part)
  double iono_residual_sat_fraction = 0.1;  // line-of-sight part
  IonoTruth iono_truth = IonoTruth::kKlobuchar;  // the true model (ublox, phone: tec_field)
  TecFieldOptions tec_field;                     // its parameters when tec_field
  OrbitTruth orbit_truth = OrbitTruth::kNearestSet;  // the true orbit's sets (ublox, phone: blend)

  ErrorSwitch multipath;
  double mp_code_sigma_m = 0.6;       // code multipath RMS at 0 deg elevation
  double mp_phase_alpha = 0.4;        // reflected/direct amplitude at 0 deg elevation (< 1)
  double mp_elevation_scale_deg = 20; // both fall off as exp(-el / scale)
  double mp_reflector_height_m = 1.5; // ground reflector below the antenna
  // A wall that the scene reports (SkyOcclusion::Reflection) adds a second
  // reflected ray of this amplitude (reflected/direct) to phase and code.
  double mp_wall_alpha = 0.0;  // 0: off (opt-in; see docs/scenario.md)
  // Scatterers on the vehicle (a roof rack, sensors, the roof's edges) that
  // turn with the antenna (AntennaTrajectory::AttitudeEcef): four points
  // about mp_body_distance_m from the antenna (x 1, 0.8, 1.25 and 0.9) at
  // irregular azimuths of the vehicle frame (0, 100, 190, 280 degrees) and
  // 0.2 m below it, each adding a ray of excess path |p| - u . p (p its
  // offset, u the line of sight) with amplitude mp_body_alpha to phase,
  // Doppler and code. Static while the vehicle holds its heading, so it
  // cancels in time differences then; in a turn the phase of every
  // satellite moves by its own amount (Groves 2013, sec. 9.3.4: multipath
  // from the host vehicle). 0: off.
  double mp_body_alpha = 0.0;
  double mp_body_distance_m = 1.0;
  double mp_period_min_s = 20.0;      // band of the multipath processes
  double mp_period_max_s = 300.0;
  // 0: the multipath processes (code, and the phase's wander) run in time.
  // > 0: they run in distance travelled, one period-second per
  // mp_speed_ref_mps metres: frozen while the antenna stands still (the
  // scene does not change), faster as it moves faster (multipath is a
  // function of the antenna's place among the reflectors; UrbanNav's settled
  // 1 s DDs: median 4.3 mm stopped, 21 mm moving straight, gvo gnss-stats).
  double mp_speed_ref_mps = 0.0;

  ErrorSwitch noise;                  // thermal noise on code, phase, Doppler and C/N0
  double cn0_zenith_dbhz = 48.0;
  double cn0_horizon_dbhz = 35.0;
  double cn0_sigma_db = 1.0;
  double dll_bandwidth_hz = 0.5;
  double correlator_spacing_chips = 0.5;
  double pll_bandwidth_hz = 10.0;
  double fll_bandwidth_hz = 2.0;
  double integration_time_s = 0.02;

  ErrorSwitch cycle_slips;
  double slips_per_hour = 0.5;        // per tracked satellite at good C/N0
  double weak_cn0_dbhz = 33.0;        // below this the slip rate is 10x
  double min_cn0_dbhz = 25.0;         // below this the receiver loses the signal

  TrackingOptions tracking;           // the profiles' phase tracking model (off: survey)
  NlosOptions nlos;                   // NLOS reception of blocked lines of sight (off: survey)
  CabinOptions cabin;                 // a receiver inside the vehicle (off: survey, ublox)
  // Carrier phase wind-up (phase_windup.h, Wu et al. 1993) from the antenna's
  // attitude (AntennaTrajectory::AttitudeEcef) and a nominal satellite
  // antenna frame, in the phase and, as its rate, in the Doppler. Off: survey.
  bool phase_windup = false;

  std::vector<Dropout> dropouts;
  StreamSeeds seeds;

  // Turns every error off (orbits and clocks exact, no atmosphere, no noise).
  void DisableAllErrors();
  // The ranges, each key by its scenario name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

// What the emulator knew for one satellite at one epoch (for tests and the
// error budget; never handed to an estimator).
struct SatTruth {
  SatId sat;
  double range_m = 0.0;        // true geometric range (light time, Sagnac)
  double az_rad = 0.0, el_rad = 0.0;
  double sat_clock_error_m = 0.0;
  double orbit_error_los_m = 0.0;  // true - broadcast range along the line of sight
  double tropo_m = 0.0;
  double iono_m = 0.0;         // L1 code delay (phase advance has the opposite sign)
  double mp_code_m = 0.0, mp_phase_m = 0.0;
  double noise_code_m = 0.0, noise_phase_m = 0.0;
  int64_t ambiguity_cyc = 0;
  double half_cycle_offset_cyc = 0.0;  // 0.5 while an unresolved half-cycle offset is in the phase
  bool slip = false;                   // LLI bit 0 set
  bool phase_valid = true;             // a phase was reported (tracking model: in lock)
  bool undetected_slip = false;        // an integer jump with no LLI at this epoch
  bool nlos = false;                   // received by a reflection only (NlosOptions)
  double nlos_excess_m = 0.0;          // its excess path, in code and phase alike
  double windup_cyc = 0.0;             // the phase wind-up in the phase (continued over the arc), cycles
  double pull_in_phase_m = 0.0;        // the integrated pull-in frequency error in the phase (0 at a restart)
  double cn0_dbhz = 0.0;
};

struct EpochTruth {
  GpsTime t_rx_true;           // true reception time (receiver tag minus clock bias)
  double clock_bias_s = 0.0, clock_drift = 0.0;  // bias includes clock_jump_s
  double clock_jump_s = 0.0;   // the sum of the tracking model's clock jumps so far
  Eigen::Vector3d r_antenna_ecef = Eigen::Vector3d::Zero();
  std::vector<SatTruth> sats;
};

struct EmulatorOutput {
  ObsData obs;
  std::vector<EpochTruth> truth;  // one per epoch, parallel to obs.epochs
};

// Emulates epochs from `start` to `end` (receiver time tags, inclusive).
// `broadcast` is the navigation data the receiver decodes (and that is
// written to nav.rnx); occlusion may be null.
EmulatorOutput Emulate(const EmulatorOptions& opt, const NavData& broadcast,
                       const AntennaTrajectory& antenna, const SkyOcclusion* occlusion,
                       const GpsTime& start, const GpsTime& end);

}  // namespace gvo::gnss
