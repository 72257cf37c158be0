// Tracking and carrier-phase quality of a GNSS observation log (`gvo gnss-stats`).
//
// Scores any observation/navigation pair, simulated or recorded, per
// constellation, so that a receiver can be compared with an emulator profile
// (the calibration table of MEASURED.md). The core is a library function,
// ComputeGnssStats(), that takes the epochs in memory; the CLI reads RINEX
// and a truth, calls it and writes a report folder.
//
// Population. A "sat-epoch" is one satellite of a scored system in one epoch
// of est::SelectL1 (so it has a plausible pseudorange on the first signal the
// estimators use: GPS L1 C/A, Galileo E1, BeiDou B1I). It is scored when the
// satellite has a broadcast ephemeris and the receiver position is known at
// that epoch (truth, else this epoch's SPP, else the nearest epoch's SPP), and
// its elevation is at or above elevation_mask_deg. A phase is valid when it
// is finite and non-zero. The elevation-bin tables use every sat-epoch at or
// above 0 degrees, whatever the mask.
//
// Figures (per system; medians of an even count are the mean of the two
// middle values; percentiles interpolate linearly between order statistics;
// figures over no values are NaN, null in stats.json):
// 1. Phase availability: valid-phase sat-epochs / scored sat-epochs.
// 2. Phase arcs: runs of consecutive epochs of one satellite with a valid
//    phase above the mask. An arc ends when the satellite is missing, has no
//    valid phase or drops below the mask, when the time gap to the previous
//    epoch exceeds gap_factor x the median epoch interval, and before an epoch
//    whose LLI bit 0 (loss of lock) is set. Lengths in epochs. A second
//    figure also splits at LLI bit 1 (half-cycle ambiguity; needs the raw flags).
// 3. LLI rates over valid-phase sat-epochs: bit 0 (loss of lock) and bit 1
//    (half-cycle ambiguity). EpochMeasurements only carries bit 0; bit 1 needs
//    the raw flags (RawPhaseLli); without them its rate is NaN. With them,
//    also the share of arcs (as in 2) whose first epoch has bit 1 set, and
//    the rate at which a set bit 1 clears from one epoch of an arc to the
//    next (cleared / (cleared + still set)): how long a fresh lock's
//    half-cycle ambiguity stays pending.
// 4. C/N0 over scored sat-epochs with a C/N0: median and p10, and the median
//    per elevation bin; phase availability per C/N0 bin (dd_cn0_edges_dbhz);
//    the RMS change of one satellite's C/N0 over each lag of cn0_lags_s
//    (pairs of scored sat-epochs that far apart, within a quarter of the
//    median interval): how fast the signal fades.
// 5. Code minus carrier, CMC = P - lambda L, in each arc: (a) the first
//    difference between consecutive epochs divided by sqrt(2) (free of the
//    ambiguity and of a constant multipath bias: white code noise); (b) CMC
//    minus its arc mean, on arcs of at least cmc_min_arc_epochs (noise plus
//    slow multipath plus twice the ionosphere change over the arc). RMS and
//    median |.|, overall (mask applied) and per elevation bin (arcs built
//    with a 0 degree mask).
// 6. Doppler residual: per epoch, y = -lambda D + c dts_dot is fitted with the
//    range rate of the satellite geometry. With a truth position AND velocity
//    (central difference of the truth over +-0.5 s; 0 for a static point) only
//    the receiver clock drift is fitted (needs >= 2 satellites); otherwise
//    the velocity and the drift (needs >= 5). Post-fit residuals, m/s.
// 7. 1 s double-difference phase residual: for consecutive epochs a, b (gap
//    <= gap_factor x median), satellites above the mask at a and b with a
//    valid phase at both and no LLI bit 0 at b. Single difference per
//    satellite: lambda (L_b - L_a) - (rho_b - rho_a) + c (dts_b - dts_a)
//    - (T_b - T_a), with rho from the ephemeris valid at a (for both epochs),
//    solved for the light time at the true reception times (receiver time
//    tag minus the receiver clock, estimated from the pseudoranges), with
//    the Earth's rotation, and T the UNB3m + Niell slant delay (ionosphere
//    change not modelled). The satellite of highest elevation at a is the
//    reference; DD = SD - SD_ref. With a truth, rho uses the truth antenna
//    positions at a and b ("truth"; only epoch pairs where the truth covers
//    both). Without one, rho uses the SPP position at a and the displacement
//    a -> b is fitted by least squares to the DDs themselves (needs >= 4
//    DDs; "post-fit": the residuals are smaller than against a truth).
//    RMS, median |DD|, share of |DD| > dd_threshold_m, DDs per epoch pair
//    (mean over pairs with at least one DD).
//  - the same by the weakest C/N0 of the DD's four phases (bins of
//    dd_cn0_edges_dbhz; a DD with a missing C/N0 is not binned) and by the
//    younger of its two arcs at b (epochs since the arc began, b included:
//    2 = the first DD an arc can give; bins of dd_age_edges_epochs). Where
//    the tail sits: weak signals, fresh locks, or neither. With the raw
//    flags, also by LLI bit 1 over the four phases: not set at a or at b
//    (0), set on both epochs of a satellite and unchanged (1), changed
//    between a and b on either satellite (2: a half cycle may have been
//    added or taken away). With a truth, the settled DDs (both arcs at
//    least dd_settled_age_epochs old at b) also by the antenna's motion over
//    the pair, from the truth: standing (under 0.5 m/s, class 0), moving
//    and turning by under 2 deg/s against the previous pair (1), 2-10 deg/s
//    (2), 10 deg/s or more (3), moving with no previous pair to compare (4).
//  - slow DD error (truth mode only): over non-overlapping windows of
//    dd_slow_window consecutive epoch pairs of one satellite against one
//    reference (uninterrupted runs), the sum of the DDs over the window's time
//    span, m/s: the rate of the error that accumulates into a drift. The sum
//    telescopes to the change of a between-satellite difference, so phase
//    noise leaves only sigma_DD / window (sigma_DD: the DDs' own noise; 0.05
//    mm/s at 2.7 mm and 60 s). RMS over the windows, and their count. Needs
//    long arcs under one reference: a static or open-sky log.
//
// Pitfalls:
// - the epochs must be in increasing time (InputError otherwise).
// - an arc's first epoch often carries LLI bit 0 (the receiver flags a new
//   lock); it starts a new arc like any other flag, so isolated flagged epochs
//   give arcs of one epoch.
// - the truth must be the ANTENNA. A UrbanNav truth is the INS reference
//   point: its unknown lever arm shows up as DD residuals in turns.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/observables.h"
#include "estimator/spp.h"
#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/observation.h"
#include "tools/eval/evaluate.h"

namespace gvo::tools {

// Where the antenna was: a static point, or a trajectory interpolated linearly.
class TruthSource {
 public:
  TruthSource() = default;
  static TruthSource Static(const Eigen::Vector3d& r_ecef_m, const std::string& description);
  // antenna: ECEF, times strictly increasing (InputError otherwise). Samples
  // further apart than max_gap_s are not interpolated across.
  static TruthSource Trajectory(std::vector<TimedPoint> antenna, double max_gap_s, const std::string& description);
  // A loaded truth (evaluate.h): static point or trajectory of antenna positions.
  static TruthSource FromTruth(const Truth& truth, double max_gap_s);

  bool is_static() const { return static_; }
  const std::string& description() const { return description_; }
  const std::vector<TimedPoint>& samples() const { return samples_; }
  // Antenna position at t_s (GPS seconds since 1980-01-06); false outside the
  // coverage or inside a gap.
  bool PositionAt(double t_s, Eigen::Vector3d* r_ecef_m) const;
  // Central difference over +-0.5 s (zero for a static point); false when
  // either end is not covered.
  bool VelocityAt(double t_s, Eigen::Vector3d* v_ecef_mps) const;

 private:
  bool static_ = false;
  std::vector<TimedPoint> samples_;
  double max_gap_s_ = 2.5;
  std::string description_;
};

// The LLI digits of the phase of each satellite of SelectL1's output, on the
// signal SelectL1 picked: one map per EpochMeasurements (parallel vectors).
using RawLli = std::vector<std::map<gnss::SatId, int>>;
RawLli RawPhaseLli(const gnss::ObsData& obs, const std::vector<est::EpochMeasurements>& epochs);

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
  // Model the troposphere change (UNB3m + Niell) in the DD.
  bool troposphere = true;
  // Edges of the elevation bins of the tables (degrees, increasing, 0 to 90).
  std::vector<double> elevation_bins_deg = {0.0, 15.0, 30.0, 45.0, 60.0, 90.0};
  // The SPP used for positions and the receiver clock where there is no truth.
  est::SppOptions spp;
  // True if usable; otherwise says why.
  bool IsValid(std::string* why) const;
};

// Summary of a set of values. NaN figures when count == 0.
struct Distribution {
  size_t count = 0;
  double mean = 0, rms = 0, median = 0, median_abs = 0, p10 = 0, p90 = 0, min = 0, max = 0;
};
Distribution Summarise(std::vector<double> values);
// Linear-interpolation percentile (0..100) of sorted values; NaN when empty.
double Percentile(const std::vector<double>& sorted, double pct);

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

// Scores the epochs (see the top of this file). truth may be null; raw_lli,
// when given, must be parallel to epochs (RawPhaseLli). Throws InputError on
// invalid options, non-increasing epoch times or a raw_lli of the wrong size.
// "GPS", "Galileo", "BeiDou" ("?" for another system).
const char* SystemName(gnss::System s);

GnssStats ComputeGnssStats(const std::vector<est::EpochMeasurements>& epochs, const gnss::NavData& nav,
                           const TruthSource* truth, const GnssStatsOptions& options,
                           const RawLli* raw_lli = nullptr);

// The inputs as the report names them.
struct GnssStatsInputs {
  std::string obs, nav, truth;
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();
  bool lever_arm_given = false;
};
// stats.json and stats.md texts, and the PNG histograms {file name, bytes}.
std::string GnssStatsJson(const GnssStats& s, const GnssStatsInputs& in);
std::string GnssStatsMarkdown(const GnssStats& s, const GnssStatsInputs& in,
                              const std::vector<std::string>& plots);
std::vector<std::pair<std::string, std::string>> RenderGnssStatsPlots(const GnssStats& s);
// Renders everything in memory, then writes the folder (staged, renamed into
// place; an existing folder is replaced only if it holds stats.json or is empty).
void WriteGnssStats(const std::string& out_dir, const GnssStats& s, const GnssStatsInputs& in);

extern const char* const kGnssStatsUsage;

}  // namespace gvo::tools
