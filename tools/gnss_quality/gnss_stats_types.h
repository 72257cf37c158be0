// The options and the figures of `gvo gnss-stats`, per system and for the log (their
// definitions: the top of tools/gnss_quality/gnss_stats.h).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "estimator/gnss/spp.h"
#include "sensors/common/validation.h"
#include "sensors/gnss/observation.h"
#include "tools/eval/distribution.h"

namespace gvo::tools {

struct GnssStatsOptions {
  // Systems scored, each on its own (G, E, C).
  std::vector<gnss::System> systems = {gnss::System::kGps};
  // Sat-epochs below this elevation are not scored (degrees).
  double elevation_mask_deg = 15.0;
  // An arc (and an epoch pair) breaks at a time gap > gap_factor x the median epoch interval.
  double gap_factor = 1.5;
  // Arcs shorter than this are left out of the mean-removed CMC (epochs).
  int cmc_min_arc_epochs = 10;
  // The "share > 5 cm" threshold of the DD residuals (metres).
  double dd_threshold_m = 0.05;
  // Gross DD errors: the share of |DD| over this and the RMS of the others, so that a few
  // metre-level DDs (NLOS phase, undetected slips) do not hide the core's RMS (metres).
  double dd_gross_m = 0.5;
  // The window of the slow DD error (epoch pairs).
  int dd_slow_window = 60;
  // Lower edges of the DD bins by the weakest C/N0 (dB-Hz, increasing; the
  // first bin also takes everything below, the last everything above).
  std::vector<double> dd_cn0_edges_dbhz = {0.0, 20.0, 25.0, 30.0, 35.0, 40.0};
  // Lower edges of the DD bins by the younger arc's age (epochs, increasing, from 2).
  std::vector<double> dd_age_edges_epochs = {2.0, 3.0, 4.0, 6.0, 11.0};
  // The arc age from which a DD counts as settled in the motion breakdown (epochs).
  int dd_settled_age_epochs = 6;
  // Lags of the C/N0 change statistic (s, positive).
  std::vector<double> cn0_lags_s = {1.0, 3.0, 10.0, 30.0};
  // Model the troposphere change (UNB3m + Niell) and the ionosphere's (Klobuchar with the
  // navigation data's GPS coefficients, its day term jump-free) in the DD, as the TDCP
  // estimator does by default (est::tdcp::ObservableBuilder).
  bool troposphere = true;
  bool ionosphere = true;
  // Edges of the elevation bins of the tables (degrees, increasing, 0 to 90).
  std::vector<double> elevation_bins_deg = {0.0, 15.0, 30.0, 45.0, 60.0, 90.0};
  // The SPP used for positions and the receiver clock where there is no truth.
  est::SppOptions spp;
  // The ranges, each key by name (sensors/common/validation.h); IsValid: true if usable,
  // otherwise says why.
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

struct ElevationBin {
  double lo_deg = 0, hi_deg = 0;  // [lo, hi), the last bin includes hi
  size_t sat_epochs = 0;          // with a pseudorange
  size_t phase_sat_epochs = 0;    // of those with a valid phase
  double cn0_median_dbhz = 0;
  Distribution cmc_diff_m;        // CMC first difference / sqrt(2)
};

// The DDs whose key (weakest C/N0, arc age) is in [lo, hi).
struct DdBin {
  double lo = 0, hi = 0;           // hi = +inf for the last bin
  size_t count = 0;
  double share_over_threshold = 0; // NaN when count == 0
  double median_abs_m = 0;
};

struct SystemStats {
  gnss::System system = gnss::System::kGps;
  std::string signal;              // e.g. "1C" (the codes seen, comma-separated)
  // population
  size_t sat_epochs_total = 0;     // with a pseudorange
  size_t sat_epochs_no_geometry = 0;  // no ephemeris or no receiver position: not scored
  size_t sat_epochs_below_mask = 0;
  size_t sat_epochs = 0;           // scored
  size_t phase_sat_epochs = 0;     // scored with a valid phase
  double phase_availability = 0;   // phase_sat_epochs / sat_epochs
  double satellites_per_epoch = 0; // scored sat-epochs per epoch with any
  // 2. arcs
  std::vector<int> arc_lengths;    // epochs, in the order the arcs end
  Distribution arcs;               // of arc_lengths
  size_t arc_breaks_lli = 0, arc_breaks_gap = 0, arc_breaks_missing = 0;
  Distribution arcs_any_lli;       // arcs split at LLI bit 1 (half cycle) too; count 0 without raw LLI
  // 3. LLI
  size_t lli_slip = 0, lli_half_cycle = 0;
  bool half_cycle_known = false;   // raw LLI digits given
  double lli_slip_rate = 0, lli_half_cycle_rate = 0;
  size_t arcs_started = 0, arcs_started_half_cycle = 0;  // with the raw flags
  size_t half_cycle_cleared = 0, half_cycle_kept = 0;    // epoch to epoch within an arc
  double arcs_started_half_cycle_share = 0, half_cycle_clear_rate = 0;  // NaN without the raw flags
  // 4. C/N0
  std::vector<double> cn0_dbhz;    // every scored value
  Distribution cn0;
  std::vector<ElevationBin> by_elevation;
  struct Cn0Bin {
    double lo = 0, hi = 0;  // [lo, hi), hi = +inf for the last
    size_t sat_epochs = 0, phase_sat_epochs = 0;
  };
  std::vector<Cn0Bin> by_cn0;  // scored sat-epochs with a C/N0, bins of dd_cn0_edges_dbhz
  struct Cn0Change {
    double lag_s = 0;
    size_t pairs = 0;
    double rms_db = 0;  // NaN without pairs
  };
  std::vector<Cn0Change> cn0_change;  // one per cn0_lags_s
  // 5. code minus carrier
  std::vector<double> cmc_diff_values_m;
  Distribution cmc_diff_m;         // first difference / sqrt(2)
  Distribution cmc_arc_m;          // minus the arc mean
  // 6. Doppler
  std::string doppler_mode;        // "truth velocity, clock drift fitted" or "velocity and clock drift fitted"
  size_t doppler_epochs = 0;       // epochs fitted
  Distribution doppler_residual_mps;
  // 7. DD
  std::string dd_mode;             // "truth" or "post-fit"
  size_t dd_pairs_considered = 0;  // consecutive epoch pairs with positions (truth mode: truth at both)
  size_t dd_pairs = 0;             // of those with at least one DD
  double dd_per_pair = 0;
  std::vector<double> dd_values_m;
  Distribution dd_m;
  double dd_share_over_threshold = 0;
  double dd_share_gross = 0, dd_core_rms_m = 0, dd_p99_abs_m = 0;  // NaN without DDs
  std::vector<DdBin> dd_by_cn0, dd_by_age;
  std::vector<DdBin> dd_by_half_cycle;  // lo = 0, 1, 2 as above; empty without raw flags
  std::vector<DdBin> dd_by_motion;      // settled DDs, lo = 0..4 as above; empty without a truth
  std::vector<double> dd_slow_mps;  // window rates (truth mode)
  Distribution dd_slow;
  // 8. across a one-epoch phase gap (truth mode): 2 s DDs of satellites missing at the middle
  // epoch and back without LLI bit 0, and of satellites tracked throughout (the same reference)
  Distribution gap_dd_m, gap_cont_dd_m;
  double gap_dd_share_over_threshold = 0, gap_dd_whole_cycle_share = 0;  // NaN when empty
  double gap_cont_dd_share_over_threshold = 0;
  // 9. tracking by the antenna's motion over the epoch pair ending at the epoch (truth mode):
  // 0 standing, 1 moving (0.5 m/s or more); scored sat-epochs, phase present, phase arcs
  // starting there (no phase at the epoch before, or LLI bit 0), and the C/N0 change from
  // the epoch before
  struct MotionTracking {
    size_t sat_epochs = 0, phase_sat_epochs = 0, arc_starts = 0, cn0_pairs = 0;
    double phase_share = 0, arc_start_rate = 0, cn0_change_rms_db = 0;  // NaN when empty
  };
  std::vector<MotionTracking> tracking_by_motion;  // 2 with a truth, else empty
};

// The route, from the truth: over consecutive epoch pairs (gap <= gap_factor
// x the median interval) that the truth covers, the antenna's speed and, for
// two consecutive moving pairs (0.5 m/s or more each), the turn rate: the
// angle between their displacements over the second pair's interval. How a
// simulated drive compares with a real one, beside the receiver (a looser
// yaw prior pays on sharp corners).
struct TruthMotion {
  size_t pairs = 0;              // epoch pairs with the truth at both ends
  double standing_share = 0;     // of those, under 0.5 m/s (NaN without pairs)
  Distribution speed_mps;        // moving pairs
  Distribution turn_dps;         // consecutive moving pairs
  double turn_over_10_share = 0, turn_over_20_share = 0;  // of turn_dps (NaN when empty)
};

struct GnssStats {
  GnssStatsOptions options;
  size_t epochs = 0;
  double median_interval_s = 0;
  bool has_truth = false;
  std::string truth_description;
  size_t epochs_with_truth = 0;    // truth covers the reception time
  size_t epochs_with_spp = 0;      // valid SPP solution
  size_t epochs_with_position = 0; // any receiver position (truth, SPP, nearest SPP)
  std::vector<SystemStats> systems;
  TruthMotion truth_motion;        // with a truth only (pairs 0 otherwise)
  std::vector<std::string> notes;
};

// "GPS", "Galileo", "BeiDou" ("?" for another system).
const char* SystemName(gnss::System s);

}  // namespace gvo::tools
