// Random error processes of the GNSS emulator.
//
// SmoothProcess: a zero-mean, band-limited Gaussian-like process built as a
// sum of sinusoids with random log-uniform periods and random phases (the
// "sum of sinusoids" method of Rice). Its value and its derivative exist at
// any time, so a Doppler computed as the derivative of the phase stays
// consistent with the phase. It is used for slowly varying errors: orbit and
// clock residuals, tropospheric and ionospheric residuals, multipath.
//
// ReceiverClock: the two-state (bias, drift) clock driven by white frequency
// noise h0 and random-walk frequency noise h_-2 (Brown and Hwang,
// "Introduction to Random Signals and Applied Kalman Filtering", 4th ed.,
// section 9.3), stepped with its exact discrete covariance. Its Allan
// variance is h0 / (2 tau) + (2 pi^2 / 3) h_-2 tau (the white and
// random-walk frequency terms of the power-law model: Barnes et al.,
// "Characterization of frequency stability", IEEE Trans. IM-20(2), 1971;
// IEEE Std 1139-2008; Van Dierendonck, McGraw and Brown, "Relationship
// between Allan variances and Kalman filter parameters", PTTI 1984).
//
// Clock classes (ClockClass): how the receiver keeps its clock.
// - tcxo: a free-running TCXO (the legacy default; bias and drift wander).
// - ocxo: a free-running oven-controlled crystal.
// - tcxo_steered: a TCXO whose frequency the receiver steers so that its bias
//   stays near zero (a critically damped second-order loop of time constant
//   steering_time_constant_s on the bias the receiver estimates; taken as
//   exact). It starts converged (bias and drift zero).
// - tcxo_jumps: a free-running TCXO that the receiver keeps within +-1 ms by
//   stepping it by exactly 1 ms when |bias| passes 1 ms (u-blox receivers do,
//   in code and phase alike; the emulator applies the bias to both).
#pragma once

#include <string>
#include <vector>

#include "sensors/common/rng.h"
#include "sensors/common/validation.h"

namespace gvo::gnss {

class SmoothProcess {
 public:
  SmoothProcess() = default;
  // RMS sigma, periods drawn log-uniformly in [period_min_s, period_max_s].
  SmoothProcess(Rng* rng, double sigma, double period_min_s, double period_max_s, int terms = 6);
  double Value(double t_s) const;
  double Rate(double t_s) const;
  // Both at once (one sincos per term).
  void ValueAndRate(double t_s, double* value, double* rate) const;
  bool empty() const { return amp_.empty(); }

 private:
  std::vector<double> amp_, omega_, phase_;
};

enum class ClockClass { kTcxo, kOcxo, kTcxoSteered, kTcxoJumps };

// tcxo, ocxo, tcxo_steered, tcxo_jumps (the order of ClockClass).
const std::vector<std::string>& ClockClassNames();
// The class of a name from ClockClassNames(); false for an unknown name.
bool ClockClassFromName(const std::string& name, ClockClass* c);

struct ClockOptions {
  // How the receiver keeps its clock (see above). Set the class with
  // SetClockClass, which also sets its h0 and h_-2.
  ClockClass clock_class = ClockClass::kTcxo;
  // Allan variance coefficients: white frequency h0 (s), random walk frequency h_-2 (1/s).
  // Defaults: a (low-quality) TCXO, Brown and Hwang, 4th ed., Table 9.1 (sec. 9.3):
  // h0 = 2e-19, h_-1 = 7e-21, h_-2 = 2e-20 (the two-state model has no flicker term h_-1).
  double h0 = 2e-19;
  double hm2 = 2e-20;
  // tcxo_steered: the steering loop's time constant, s.
  double steering_time_constant_s = 30.0;
  // Initial bias drawn uniformly in +-initial_bias_max_s and drift with this sigma.
  double initial_bias_max_s = 5e-4;
  double initial_drift_sigma = 1e-7;
  // Millisecond clock steering: when |bias| exceeds 1 ms - 1 us, the receiver
  // jumps its clock by exactly 1 ms (code and phase jump together).
  bool millisecond_jumps = false;
  // Sets the class and its oscillator's h0 and h_-2 (Brown and Hwang, 4th
  // ed., Table 9.1: TCXO h0 2e-19, h_-2 2e-20; OCXO h0 2e-25, h_-2 6e-25),
  // and millisecond_jumps for tcxo_jumps (false otherwise).
  void SetClockClass(ClockClass c);
  // The ranges, each key by its scenario name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

class ReceiverClock {
 public:
  ReceiverClock(const ClockOptions& opt, Rng rng);
  // Advances the clock by dt_s (> 0).
  void Step(double dt_s);
  double bias_s() const { return bias_s_; }
  double drift() const { return drift_; }
  int jumps() const { return jumps_; }

  // Overlapping Allan deviation of a phase (time error) series x sampled every
  // tau0_s, at tau = m tau0_s (IEEE Std 1139-2008, eq. for the overlapping
  // estimator from phase data). Returns 0 when x has fewer than 2 m + 1 samples.
  static double OverlappingAllanDeviation(const std::vector<double>& x_s, double tau0_s, int m);

 private:
  ClockOptions opt_;
  Rng rng_;
  double bias_s_ = 0.0;
  double drift_ = 0.0;
  int jumps_ = 0;
};

}  // namespace gvo::gnss
