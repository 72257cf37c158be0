#include "sensors/gnss/emulator/receiver_profile.h"

namespace gvo::gnss {

const std::vector<std::string>& ReceiverProfileNames() {
  static const std::vector<std::string> kNames = {"survey", "ublox", "phone"};
  return kNames;
}

namespace {

// Atmosphere and orbit truth from models other than the estimator's.
void IndependentTruth(EmulatorOptions* o) {
  o->tropo_truth = TropoTruth::kSaastamoinenGmf;
  o->iono_truth = IonoTruth::kTecField;
  o->orbit_truth = OrbitTruth::kBlend;
}

void Ublox(EmulatorOptions* o) {
  // Calibrated on the UrbanNav M8T drive with gvo gnss-stats, on statistics
  // of the log, not on a drift figure (docs/scenario.md has the side-by-side
  // table, scenarios/field/urban_ublox.yaml the route that goes with it):
  // - C/N0: a patch antenna on a car roof among buildings (UrbanNav: median
  //   33 dB-Hz, p10 21 above 15 degrees). It holds while the car stands (1.1
  //   dB RMS from one second to the next, quantisation to whole dB-Hz
  //   included) and fades as it drives (4.5 dB), slowly overall (3.5 dB over
  //   1 s, 5.2 over 3 s, 7.2 over 10 s, 9.5 over 30 s): shadowing is a
  //   property of places, so the fading runs mostly in distance.
  // - the M8T tracks code down to about 15 dB-Hz but reports no phase below
  //   20 dB-Hz and 0.9 % at 20-25. Standing, it has phase on 79 / 100 / 99 /
  //   100 % at 25-30 / 30-35 / 35-40 / 40-45 dB-Hz, and restarts 1-5 % of its
  //   arcs per epoch; moving at 5 m/s or more, 7 / 44 / 74 / 88 %, with 22-35 %
  //   restarts at any C/N0. The loop's deficit while moving (7 dB) and a
  //   hazard at any C/N0 (0.04/s) stand for the fast fading the reported
  //   C/N0 averages out (EmulatorOptions, tracking "Motion").
  // - a fresh lock's phase is poor while the loop pulls in (the DDs of arcs
  //   2-5 epochs old: 36-43 % over 5 cm, median 31-42 mm, at any C/N0); a
  //   settled phase has a median of 5.4 mm.
  o->cn0_zenith_dbhz = 40.0;
  o->cn0_horizon_dbhz = 26.0;
  o->cn0_sigma_db = 0.7;
  o->pll_bandwidth_hz = 15.0;
  o->min_cn0_dbhz = 15.0;
  o->weak_cn0_dbhz = 25.0;
  // - its settled phase is quiet while the car stands (median 1 s DD 4.3 mm)
  //   and poor in turns (2-10 deg/s: 55 % over 5 cm; 10+: 65 %, against 16 %
  //   driving straight): multipath in distance travelled (periods 2-30 m)
  //   and scatterers on the car (the UrbanNav car's roof rack of sensors).
  //   0.7 gives 35 / 44 % in turns and 10 % straight over seeds 1-4 of
  //   urban_ublox; 0.9 would give 59 / 58 % and 23 %, but its code term
  //   (alpha delta cos psi / (1 + alpha cos psi), metres near a deep fade
  //   that the emulator does not take from C/N0) doubles the CMC noise,
  //   which is already 5x UrbanNav's, and the tail's cause in the real log
  //   is not known (docs/scenario.md)
  o->mp_phase_alpha = 0.9;
  o->mp_elevation_scale_deg = 45.0;
  o->mp_period_min_s = 2.0;
  o->mp_period_max_s = 30.0;
  o->mp_speed_ref_mps = 1.0;
  o->mp_wall_alpha = 0.3;
  o->mp_body_alpha = 0.7;
  o->mp_body_distance_m = 2.0;
  TrackingOptions& t = o->tracking;
  t.enabled = true;
  t.fading_sigma_db = 7.0;
  // periods 30-300 in the argument 0.05 t + distance / 2 m/s: 60-600 m of travel
  t.fading_period_min_s = 30.0;
  t.fading_period_max_s = 300.0;
  t.fading_speed_ref_mps = 2.0;
  t.fading_time_rate = 0.05;
  t.motion_loss_db = 7.0;
  t.motion_loss_speed_mps = 1.0;
  t.motion_lock_loss_hz = 0.04;
  // The fading and the motion deficit belong to the street, not to the receiver: they are
  // UrbanNav's, where the share of the satellites above the mask that the buildings block is
  // 0.42 on average on the moving epochs of urban_ublox (0.43 on all), and they scale with the
  // blocked share of the epoch (the campus drives: 0.14-0.23; open sky: none).
  t.clutter_ref_share = 0.42;
  t.lock_loss_max_hz = 0.7;
  t.lock_loss_cn0_dbhz = 23.0;
  t.lock_loss_width_db = 2.0;
  t.phase_min_cn0_dbhz = 25.0;
  t.reacquire_min_s = 1.0;
  t.reacquire_mean_s = 5.0;
  // - LLI as RTKLIB 2.4.3's convbin writes the M8T's UBX-RXM-RAWX (the
  //   UrbanNav file's header), read from the log (docs/scenario.md):
  //   - 159 of its 733 GPS arcs above 15 degrees begin with LLI bit 0 right
  //     after an epoch with phase. Over all elevations, 177 such: 117 re-locks
  //     within the second (bit 1 set after) and 60 half cycles removed at
  //     resolution (bit 1 set before, clear with bit 0 after: convbin flags
  //     any change of the RAWX "half cycle subtracted" bit as a slip).
  //   - convbin flags only 33 of the 574 other arc starts, after a missing
  //     phase (it compares the lock time with that of the last RAWX, which
  //     carried the code while the phase was missing), although the phase
  //     across a one-epoch gap without the flag is a new lock (16 DDs, all
  //     over 5 cm, median 1.4 m).
  //   - the half cycle is never resolved before 6 s after the lock (bit sync
  //     and a subframe preamble, every 6 s); after that at about 0.1-0.16 per
  //     epoch while the arc lasts, with 60 of the 138 resolutions removing a
  //     half cycle (0.43). Since the removals are flagged, no half-cycle
  //     jump is seen in the DDs (18 DDs across a change of bit 1, 17 % over
  //     5 cm, as the rest). The bit is on 49 % of the phase epochs.
  t.relock_share = 0.4;
  t.restart_lli_share = 0.06;
  t.pull_in_sigma_mps = 0.06;
  t.pull_in_tau_s = 1.25;  // the DDs' lag-1 correlation, 0.43 on UrbanNav
  t.pull_in_settle_s = 4.0;
  t.half_cycle = true;
  t.half_cycle_min_s = 7.0;
  t.half_cycle_rate = 0.25;
  t.half_cycle_shift_probability = 0.43;
  t.half_cycle_shift_lli = true;
  t.undetected_slip_rate = 5e-3;
  // NLOS reception off building faces; a right-hand circularly polarised
  // patch loses the reflection and most of the reversed (left-hand) wave.
  // The carrier loop holds on across a path switch (the phase steps).
  o->nlos.switch_keeps_lock = true;
  o->nlos.enabled = true;
  // 16 dB: a specular reflection off concrete or glass loses 3-6 dB and turns
  // the wave left-handed, which the right-hand patch rejects by 10-15 dB. The
  // share of DDs over 0.5 m (NLOS phase at metres per second of excess path
  // rate) is 0.9 % over seeds 1-4 against UrbanNav's 0.72 % (8 dB: 1.9 %).
  o->nlos.reflection_loss_db = 16.0;
  o->phase_windup = true;  // the vehicle's turns wind the patch antenna's phase
  // the truth differs from the estimator's models (atmosphere_truth.h) and the orbit is continuous
  IndependentTruth(o);
  // a TCXO kept within +-1 ms by 1 ms steps (u-blox); a frequency offset of
  // 0.3 ppm (the mean Doppler of the UrbanNav log bounds it at about 0.33 ppm)
  o->clock.SetClockClass(ClockClass::kTcxoJumps);
  o->clock.initial_bias_max_s = 1e-3;
  o->clock.initial_drift_sigma = 3e-7;
}

void Phone(EmulatorOptions* o) {
  // A phone in a car's cabin (a Pixel-class phone on the dashboard), calibrated with gvo
  // gnss-compare on the eight published statistics of a 33 min suburban phone drive
  // (shared/MEASURED.md; scenarios/data/phone_drive_measured_stats.json), simulated on
  // scenarios/field/suburban_phone.yaml (docs/profiles.md has the table):
  // - a linearly polarised antenna with little gain pattern: 38 dB-Hz at the zenith, 33 at the
  //   horizon, 2 dB of noise and 5 dB of fading (median 33, p10 24 dB-Hz);
  o->cn0_zenith_dbhz = 38.0;
  o->cn0_horizon_dbhz = 33.0;
  o->cn0_sigma_db = 2.0;
  o->pll_bandwidth_hz = 20.0;
  o->min_cn0_dbhz = 15.0;
  o->weak_cn0_dbhz = 25.0;
  // - the cabin: the metal roof blocks (30 dB), the glass costs 1 dB; the windshield opens to
  //   75 deg of elevation within 70 deg of the car's axis, the other windows to 40 deg (the
  //   roof "will cause significant blockage", coated glass up to 15 dB: Telit SL869T3-I product
  //   user guide, 1VV0301546 rev. 3, 2021, antenna placement). The opening is set by the DDs
  //   per epoch pair (2.9; 4.4 without the cabin): 5.3 GPS satellites above 15 deg per epoch.
  o->cabin.roof_loss_db = 30.0;
  o->cabin.glass_loss_db = 1.0;
  o->cabin.windshield_top_deg = 75.0;
  o->cabin.windshield_half_width_deg = 70.0;
  o->cabin.window_top_deg = 40.0;
  // - phase multipath of 0.5 at the horizon (DD median 9.5 mm; 0.9 gave 15 mm)
  o->mp_phase_alpha = 0.5;
  o->mp_elevation_scale_deg = 60.0;
  o->mp_period_min_s = 1.0;
  o->mp_period_max_s = 20.0;
  TrackingOptions& t = o->tracking;
  t.enabled = true;
  t.fading_sigma_db = 5.0;
  t.lock_loss_cn0_dbhz = 18.0;
  t.lock_loss_width_db = 2.0;
  t.reacquire_min_s = 1.0;
  t.reacquire_mean_s = 2.0;
  // - the accumulated delta range's half-cycle state is not in the RINEX (no LLI bit 1; a
  //   phone's LLI is its ADR resets): a span off by half a cycle is resolved unannounced. At
  //   0.1 per epoch and 40 % of the spans off, the DDs over 5 cm are 9.1 % (7.6 %; 2.1 % without)
  //   and their median 11.1 mm (9.5 mm)
  t.half_cycle = true;
  t.half_cycle_flag = false;
  t.half_cycle_min_s = 0.0;
  t.half_cycle_rate = 0.1;
  t.half_cycle_shift_probability = 0.4;
  t.undetected_slip_rate = 1e-3;
  t.adr_reset_rate = 0.22;
  t.duty_cycle_off_share = 0.25;
  t.clock_jumps_per_hour = 6.0;
  t.clock_jump_max_s = 1e-3;
  // NLOS reception; a linearly polarised phone antenna does not reject the
  // reversed polarisation, so only the reflection itself costs
  o->nlos.enabled = true;
  o->nlos.reflection_loss_db = 5.0;
  o->phase_windup = true;
  // the truth differs from the estimator's models; the clock stays the
  // free-running TCXO with the tracking model's discontinuities above
  IndependentTruth(o);
}

}  // namespace

bool ApplyReceiverProfile(const std::string& name, EmulatorOptions* o) {
  if (name == "survey") return true;  // the defaults
  if (name == "ublox") {
    Ublox(o);
    return true;
  }
  if (name == "phone") {
    Phone(o);
    return true;
  }
  return false;
}

}  // namespace gvo::gnss
