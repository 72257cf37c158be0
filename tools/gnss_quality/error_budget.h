// The TDCP error budget of the emulator: the size of each error model's
// effect on the between-epoch, between-satellite double difference of L1
// carrier phase, the observable of TDCP odometry.
//
// For consecutive epochs a, b, a satellite k and the reference r of its system (the TDCP
// estimator's observable and reference rule, est::tdcp::ObservableBuilder and ReferenceOf:
// the highest elevation at b), the residual is
//   DD = [lambda (L_b - L_a) - (rho_b - rho_a) + c (dts_b - dts_a)]_k - [...]_r
// with rho and dts from a's *broadcast* ephemeris at the true antenna positions and true
// reception times: what an estimator with perfect position knowledge would see. A second
// figure subtracts the estimator's models of the effects that the emulator put in first: the
// troposphere (UNB3m + Niell) and the ionosphere (Klobuchar, its day term jump-free).
// Satellites with a loss-of-lock flag at b are left out, as an estimator would (cycle slips
// therefore show only through undetected slips, of which the emulator makes none).
#pragma once

#include <string>
#include <vector>

#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace gvo::tools {

struct DdStats {
  std::string source;   // the error model on ("none" = every error off, "all" = all on)
  long count = 0;       // double differences
  double rms_m = 0.0;
  double max_abs_m = 0.0;
  // the same after subtracting the estimator's troposphere and ionosphere models where the
  // simulation has the effect
  double modelled_rms_m = 0.0;
  double modelled_max_abs_m = 0.0;
};

// Double-difference residual statistics of one simulation.
DdStats DoubleDifferenceStats(const Simulation& sim, const std::string& label);

// Runs the scenario with every error off, then with each error model on by
// itself, then with all of them on (the scenario's own scales and settings).
std::vector<DdStats> TdcpErrorBudget(const Scenario& scenario);

// A Markdown table of the budget.
std::string FormatErrorBudget(const std::vector<DdStats>& budget);

}  // namespace gvo::tools
