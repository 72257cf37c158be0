// Tracking and carrier-phase quality of a GNSS observation log (`gvo gnss-stats`).
//
// Scores any observation/navigation pair, simulated or recorded, per
// constellation, so that a receiver can be compared with an emulator profile
// (the calibration table of MEASURED.md). The core is a library function,
// ComputeGnssStats(), that takes the epochs in memory; the CLI reads RINEX
// and a truth, calls it and writes a report folder.
//
// This header is the public entry: it includes the inputs (gnss_stats_inputs.h), the options
// and the figures (gnss_stats_types.h, gnss_stats_distribution.h) and the
// report texts (gnss_stats_json.h, gnss_stats_markdown.h, gnss_stats_plots.h); it declares
// ComputeGnssStats and WriteGnssStats. The statistic families are internal modules beside it:
// gnss_stats_tracking (figures 1 to 6), gnss_stats_dd (7 and the DDs across a phase gap) and
// gnss_stats_motion (the route and the tracking by motion), sharing gnss_stats_internal.h.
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
//    valid phase at both and no LLI bit 0 at b. The single difference per
//    satellite is the TDCP estimator's observable (est::tdcp::ObservableBuilder):
//    lambda (L_b - L_a) - (rho_b - rho_a) + c (dts_b - dts_a) - (T_b - T_a)
//    + (I_b - I_a), with rho and dts from the ephemeris valid at a (for both
//    epochs), the satellites at their geometric transmit times for the true
//    reception times (receiver time tag minus the receiver clock, estimated
//    from the pseudoranges) rotated into the ECEF frame of reception, T the
//    UNB3m + Niell slant delay and I the Klobuchar phase advance (jump-free
//    day term; the options `troposphere` and `ionosphere`). The reference is
//    the estimator's (est::tdcp::ReferenceOf: the highest elevation at b);
//    DD = SD - SD_ref. With a truth, rho uses the truth antenna
//    positions at a and b ("truth"; only epoch pairs where the truth covers
//    both). Without one, rho uses the SPP position at a and the antenna at b
//    is fitted by least squares to the DDs themselves (needs >= 4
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

#include <string>
#include <vector>

#include "estimator/gnss/observables.h"
#include "sensors/gnss/ephemeris.h"
#include "tools/eval/distribution.h"
#include "tools/gnss_quality/gnss_stats_inputs.h"
#include "tools/gnss_quality/gnss_stats_json.h"
#include "tools/gnss_quality/gnss_stats_markdown.h"
#include "tools/gnss_quality/gnss_stats_plots.h"
#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools {

// Scores the epochs (see the top of this file). truth may be null; raw_lli,
// when given, must be parallel to epochs (RawPhaseLli). Throws InputError on
// invalid options, non-increasing epoch times or a raw_lli of the wrong size.
GnssStats ComputeGnssStats(const std::vector<est::EpochMeasurements>& epochs, const gnss::NavData& nav,
                           const TruthSource* truth, const GnssStatsOptions& options,
                           const RawLli* raw_lli = nullptr);

// Renders everything in memory, then writes the folder (staged, renamed into
// place; an existing folder is replaced only if it holds stats.json or is empty).
void WriteGnssStats(const std::string& out_dir, const GnssStats& s, const GnssStatsInputs& in);

// The usage text of `gvo gnss-stats` (defined in tools/cli/gnss_stats_command.cc).
extern const char* const kGnssStatsUsage;

}  // namespace gvo::tools
