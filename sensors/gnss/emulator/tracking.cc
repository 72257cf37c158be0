#include "sensors/gnss/emulator/tracking.h"

#include <cmath>

#include "sensors/gnss/constants.h"

namespace gvo::gnss::emulator {

namespace {

// NLOS: a switch between the direct and a reflected path, or from one wall to another (the
// excess path jumps by more than 10 cm beyond its rate), costs the carrier lock: the phase
// restarts as a new lock (switch_keeps_lock: the phase steps by the change less its whole
// cycles, unflagged). Returns whether the lock was lost at a switch.
bool NlosSwitch(const EmulatorOptions& opt, bool nlos, double nlos_m, double nlos_rate, TrackingState* st) {
  bool lost_at_switch = false;
  if (opt.nlos.enabled && st->tracking &&
      (nlos != st->nlos || (nlos && std::fabs(nlos_m - st->nlos_excess_m - nlos_rate * opt.interval_s) > 0.1))) {
    if (opt.nlos.switch_keeps_lock) {
      const double step_m = nlos_m - st->nlos_excess_m - (nlos && st->nlos ? nlos_rate * opt.interval_s : 0.0);
      st->ambiguity_cyc -= static_cast<int64_t>(std::llround(step_m / kLambdaL1_m));
    } else {
      st->tracking = false;
      lost_at_switch = true;
    }
  }
  st->nlos = nlos;
  st->nlos_excess_m = nlos_m;
  return lost_at_switch;
}

// The code lock: a new lock draws a fresh ambiguity; a slip adds a whole number of cycles.
// Returns LLI bit 0.
bool LockOrSlip(const EmulatorOptions& opt, double cn0, TrackingState* st) {
  if (!st->tracking) {
    st->tracking = true;
    st->ambiguity_cyc = st->ambiguity.UniformInt(-2000000, 2000000);
    return true;
  }
  const double fs = opt.cycle_slips.Factor();
  if (!(fs > 0.0)) return false;
  const double rate = opt.slips_per_hour * fs * (cn0 < opt.weak_cn0_dbhz ? 10.0 : 1.0);
  if (!(st->slips.Uniform() < rate * opt.interval_s / 3600.0)) return false;
  int64_t jump = st->slips.UniformInt(1, 20);
  if (st->slips.Uniform() < 0.5) jump = -jump;
  st->ambiguity_cyc += jump;
  return true;
}

// The tracking model's fixed draws per satellite-epoch and stream.
struct Draws {
  double u_loss, u_delay;
  int64_t reacq_jump;
  double u_half_clear, u_half_shift;
  double u_us;
  int64_t us_jump;
  double u_adr;
  int64_t adr_jump;
  double n_pull;
  double u_relock, u_restart_lli;
};

Draws Draw(TrackingState* st) {
  Draws d;
  d.u_loss = st->loss_of_lock.Uniform();
  d.u_delay = st->loss_of_lock.Uniform();
  const double u_jsign = st->loss_of_lock.Uniform();
  d.reacq_jump = JumpCycles(&st->loss_of_lock, u_jsign, 1000);
  d.u_half_clear = st->half_cycle.Uniform();
  d.u_half_shift = st->half_cycle.Uniform();
  d.u_us = st->undetected_slips.Uniform();
  const double u_us_sign = st->undetected_slips.Uniform();
  d.us_jump = JumpCycles(&st->undetected_slips, u_us_sign, 20);
  d.u_adr = st->adr_resets.Uniform();
  const double u_adr_sign = st->adr_resets.Uniform();
  d.adr_jump = JumpCycles(&st->adr_resets, u_adr_sign, 100000);
  d.n_pull = st->pull_in.Normal();
  d.u_relock = st->lli_reports.Uniform();
  d.u_restart_lli = st->lli_reports.Uniform();
  return d;
}

// Where the phase arc stands after the lock decisions of one epoch.
struct Arc {
  bool restart = false;        // a new phase arc starts at this epoch
  bool after_missing = false;  // and the phase was missing at the epoch before
};

// The phase lock: the threshold, the hazard, re-acquisition, re-locks, ADR resets and duty
// cycling; then the undetected slips (result->phase_valid, result->undetected).
Arc PhaseLock(const EmulatorOptions& opt, const ReceiverEpoch& ep, const Draws& d, double cn0, bool new_lock,
              bool lost_at_switch, TrackingState* st, TrackingResult* result) {
  const TrackingOptions& tk = opt.tracking;
  const double t_rel = ep.t_rel;
  // a loss at this epoch: re-acquisition after the minimum + an exponential delay
  const double reacquire_after_loss_s =
      t_rel + tk.reacquire_min_s - (tk.reacquire_mean_s - tk.reacquire_min_s) * std::log(1.0 - d.u_delay);
  // the carrier loop's C/N0: the reported one less the motion deficit (fast fading)
  const double cn0_loop = cn0 - (tk.motion_loss_db > 0.0 ? tk.motion_loss_db * ep.motion_factor * ep.clutter : 0.0);
  const bool can_lock = tk.phase_min_cn0_dbhz <= 0.0 || cn0_loop >= tk.phase_min_cn0_dbhz;
  if (st->phase_lock && !can_lock && !new_lock) {
    st->phase_lock = false;  // below the receiver's threshold: lost at once
    st->reacquire_at_s = reacquire_after_loss_s;
  }
  Arc arc;
  if (new_lock) {
    st->phase_gap = false;
    if (can_lock) {
      st->phase_lock = true;
      arc.restart = true;
      arc.after_missing = !(lost_at_switch && st->phase_reported);
    } else {
      st->phase_lock = false;  // locks at the first epoch it can
      st->reacquire_at_s = t_rel;
    }
  } else if (st->phase_lock) {
    const double hazard =
        tk.lock_loss_max_hz / (1.0 + std::exp((cn0_loop - tk.lock_loss_cn0_dbhz) / tk.lock_loss_width_db)) +
        tk.motion_lock_loss_hz * ep.motion_factor * ep.clutter;
    if (d.u_loss < 1.0 - std::exp(-hazard * opt.interval_s)) {
      if (d.u_relock < tk.relock_share) {
        st->ambiguity_cyc += d.reacq_jump;  // lost and locked again within the interval
        arc.restart = true;
      } else {
        st->phase_lock = false;
        st->reacquire_at_s = reacquire_after_loss_s;
      }
    }
  } else if (t_rel >= st->reacquire_at_s - 1e-9 && can_lock) {
    st->phase_lock = true;
    st->ambiguity_cyc += d.reacq_jump;
    arc.restart = true;
    arc.after_missing = true;
  }
  if (st->phase_lock && !arc.restart && d.u_adr < tk.adr_reset_rate) {
    st->ambiguity_cyc += d.adr_jump;
    arc.restart = true;
  }
  if (st->phase_lock && ep.duty_off) {
    st->phase_gap = true;
  } else if (st->phase_lock && st->phase_gap) {
    st->phase_gap = false;
    if (!arc.restart) st->ambiguity_cyc += d.adr_jump;
    arc.restart = true;
  }
  result->phase_valid = st->phase_lock && !ep.duty_off;
  if (result->phase_valid && !arc.restart && d.u_us < tk.undetected_slip_rate) {
    st->ambiguity_cyc += d.us_jump;
    result->undetected = true;
  }
  return arc;
}

// Which restarts carry LLI bit 0, and the half-cycle ambiguity: pending from a restart until
// resolved.
void HalfCycle(const TrackingOptions& tk, double t_rel, const Draws& d, const Arc& arc, TrackingState* st,
               TrackingResult* result) {
  if (arc.restart) {
    result->lli = !arc.after_missing || d.u_restart_lli < tk.restart_lli_share;
    st->half_pending = tk.half_cycle;
    st->half_offset_cyc = tk.half_cycle && d.u_half_shift < tk.half_cycle_shift_probability ? 0.5 : 0.0;
    st->lock_t_s = t_rel;
  } else if (st->half_pending && result->phase_valid && t_rel - st->lock_t_s >= tk.half_cycle_min_s - 1e-9 &&
             d.u_half_clear < tk.half_cycle_rate) {
    st->half_pending = false;
    // the receiver subtracts the half cycle it found; a decoder that flags the change (RTKLIB) sets bit 0
    if (st->half_offset_cyc != 0.0 && tk.half_cycle_shift_lli) result->lli = true;
    st->half_offset_cyc = 0.0;
  }
  result->half_flag = st->half_pending && tk.half_cycle_flag;
}

// The pull-in frequency error of a fresh lock, integrated into the phase.
double PullIn(const EmulatorOptions& opt, double t_rel, const Draws& d, bool restart, TrackingState* st) {
  const TrackingOptions& tk = opt.tracking;
  const double pull_in_rho = std::exp(-opt.interval_s / tk.pull_in_tau_s);  // its correlation per epoch
  if (restart) {
    st->pull_in_x = d.n_pull;
    st->pull_in_phase_m = 0.0;
  } else {
    st->pull_in_x = pull_in_rho * st->pull_in_x + std::sqrt(1.0 - pull_in_rho * pull_in_rho) * d.n_pull;
  }
  double pull_in_mps = tk.pull_in_sigma_mps * std::exp(-(t_rel - st->lock_t_s) / tk.pull_in_settle_s) * st->pull_in_x;
  // the phase integrates the error the Doppler carries: the trapezoid between epochs
  if (!restart) st->pull_in_phase_m += 0.5 * (st->pull_in_prev_mps + pull_in_mps) * opt.interval_s;
  st->pull_in_prev_mps = pull_in_mps;
  if (!st->phase_lock) pull_in_mps = 0.0;
  return pull_in_mps;
}

}  // namespace

int64_t JumpCycles(Rng* rng, double u_sign, int64_t max_cycles) {
  const int64_t j = rng->UniformInt(1, max_cycles);
  return u_sign < 0.5 ? -j : j;
}

bool ReceiverEvents::Draw(const EmulatorOptions& opt, long k) {
  const TrackingOptions& tk = opt.tracking;
  if (!tk.enabled) return false;
  const double u_jump = clock_jumps.Uniform(), size = clock_jumps.Uniform(-1.0, 1.0);
  if (k > 0 && u_jump < tk.clock_jumps_per_hour * opt.interval_s / 3600.0) clock_jump_s += tk.clock_jump_max_s * size;
  return duty_cycle.Uniform() < tk.duty_cycle_off_share;
}

TrackingResult Track(const EmulatorOptions& opt, const ReceiverEpoch& ep, double cn0_dbhz, bool nlos, double nlos_m,
                     double nlos_rate_mps, TrackingState* st) {
  const bool lost_at_switch = NlosSwitch(opt, nlos, nlos_m, nlos_rate_mps, st);
  const bool new_lock = !st->tracking;
  TrackingResult result;
  result.lli = LockOrSlip(opt, cn0_dbhz, st);
  const TrackingOptions& tk = opt.tracking;
  if (!tk.enabled) return result;
  const Draws d = Draw(st);
  const Arc arc = PhaseLock(opt, ep, d, cn0_dbhz, new_lock, lost_at_switch, st, &result);
  HalfCycle(tk, ep.t_rel, d, arc, st, &result);
  if (!result.phase_valid) result.lli = false;
  st->phase_reported = result.phase_valid;  // (read only with st->tracking, i.e. when this epoch was observed)
  if (tk.pull_in_sigma_mps > 0.0) result.pull_in_mps = PullIn(opt, ep.t_rel, d, arc.restart, st);
  return result;
}

}  // namespace gvo::gnss::emulator
