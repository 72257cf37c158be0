// Stage "tracking" of the emulator (emulator.h): whether a satellite's code and phase are
// tracked from one epoch to the next, and what that does to the phase's ambiguity and flags.
// - The code lock: a new lock (the satellite was not tracked at the epoch before) draws a
//   fresh ambiguity with LLI bit 0; in lock, cycle slips (slips_per_hour, 10x below
//   weak_cn0_dbhz) add 1 to 20 cycles with LLI bit 0.
// - NLOS switches (NlosOptions): a switch between the direct and a reflected path, or from
//   one wall to another, restarts the lock, or with switch_keeps_lock steps the ambiguity by
//   the path change's whole cycles.
// - The tracking model (TrackingOptions, whose comment is the contract): the phase lock's
//   hazard, re-acquisition and re-locks, the phase threshold, ADR resets, duty cycling,
//   undetected slips, which restarts carry LLI, the half-cycle ambiguity and the pull-in
//   frequency error of a fresh lock; and the receiver-wide clock jumps and duty cycle.
// Every stream draws a fixed number of samples per satellite-epoch (or epoch), so each
// stream's samples do not depend on the other sources.
#pragma once

#include <cstdint>

#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/emulator/epoch.h"

namespace gvo::gnss::emulator {

// One satellite's tracking state (seeded by channels.h).
struct TrackingState {
  Rng slips, ambiguity;          // cycle slips; the ambiguity of a new lock
  bool tracking = false;         // tracked (code, Doppler) at the last epoch
  int64_t ambiguity_cyc = 0;
  bool nlos = false;             // NLOS at the last tracked epoch, and its excess path
  double nlos_excess_m = 0.0;
  // the tracking model (TrackingOptions; unused when it is off)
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
};

// The tracking model's receiver-wide events (seeded by channels.h).
struct ReceiverEvents {
  Rng duty_cycle, clock_jumps;
  double clock_jump_s = 0.0;  // the sum of the clock jumps so far, s
  // The draws of epoch k (a fixed number per epoch): adds a clock jump (not at k = 0) and
  // returns whether duty cycling removes the phase at this epoch. Without the tracking model:
  // no draws, false.
  bool Draw(const EmulatorOptions& opt, long k);
};

// What the tracking stage gives one satellite-epoch.
struct TrackingResult {
  bool lli = false;            // LLI bit 0: a slip or a new lock
  bool phase_valid = true;     // a phase is reported
  bool half_flag = false;      // LLI bit 1: the half-cycle ambiguity is unresolved
  bool undetected = false;     // an integer jump with no LLI at this epoch
  double pull_in_mps = 0.0;    // the pull-in frequency error in the Doppler's range rate, m/s
};

// Tracks a satellite that is received at ep with C/N0 cn0_dbhz, nlos and the NLOS excess path
// nlos_m (rate nlos_rate_mps). Updates *st; st->ambiguity_cyc, half_offset_cyc and
// pull_in_phase_m are then this epoch's.
TrackingResult Track(const EmulatorOptions& opt, const ReceiverEpoch& ep, double cn0_dbhz, bool nlos, double nlos_m,
                     double nlos_rate_mps, TrackingState* st);

// A non-zero random integer number of cycles in [-max_cycles, max_cycles] (an ambiguity jump):
// the size from rng, negative when u_sign < 0.5.
int64_t JumpCycles(Rng* rng, double u_sign, int64_t max_cycles);

}  // namespace gvo::gnss::emulator
