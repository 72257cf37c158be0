#include "tools/gnss_quality/gnss_stats_markdown.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "sensors/common/statistics.h"
#include "tools/eval/distribution.h"
#include "tools/gnss_quality/gnss_stats_internal.h"

namespace gvo::tools {

namespace {

using gnss_stats_internal::kNaN;

std::string Fmt(const char* f, double x) {
  if (!std::isfinite(x)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}
std::string Pct(double share) { return Fmt("%.1f %%", 100.0 * share); }
std::string Mm(double m) { return Fmt("%.1f mm", 1000.0 * m); }

void Header(std::ostream& md, const GnssStats& s, const GnssStatsInputs& in) {
  md << "# GNSS tracking and phase quality\n\n";
  md << "- observations: `" << in.obs << "`\n- navigation: `" << in.nav << "`\n";
  md << "- truth: " << (in.truth.empty() ? std::string("none") : "`" + in.truth + "` (" + s.truth_description + ")")
     << "\n";
  md << "- " << s.epochs << " epochs, median interval " << Fmt("%.3f", s.median_interval_s) << " s; "
     << s.epochs_with_truth << " with truth, " << s.epochs_with_spp << " with SPP only\n";
  md << "- elevation mask " << Fmt("%.1f", s.options.elevation_mask_deg) << " deg; arcs break at gaps > "
     << Fmt("%.2f", s.options.gap_factor) << " x the median interval and at LLI bit 0\n\n";
}

// the route, with a truth
void Route(std::ostream& md, const GnssStats& s) {
  const TruthMotion& tm = s.truth_motion;
  md << "The route (from the truth, " << tm.pairs << " epoch pairs): standing " << Pct(tm.standing_share)
     << "; speed while moving median " << Fmt("%.1f", tm.speed_mps.median) << " m/s (p90 "
     << Fmt("%.1f", tm.speed_mps.p90) << "); turn rate between consecutive moving pairs median "
     << Fmt("%.1f", tm.turn_dps.median) << " deg/s, p90 " << Fmt("%.1f", tm.turn_dps.p90) << ", largest "
     << Fmt("%.1f", tm.turn_dps.max) << "; " << Pct(tm.turn_over_10_share) << " at 10 deg/s or more, "
     << Pct(tm.turn_over_20_share) << " at 20 or more.\n\n";
}

void Summary(std::ostream& md, const GnssStats& s) {
  md << "## Summary\n\n";
  md << "| system | signal | phase present | mean phase arc | C/N0 median (p10) | DD residual RMS / median / share > "
     << Fmt("%.0f", s.options.dd_threshold_m * 100) << " cm | DDs per epoch pair |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (const auto& st : s.systems)
    md << "| " << SystemName(st.system) << " | " << st.signal << " | " << Pct(st.phase_availability) << " | "
       << Fmt("%.1f", st.arcs.mean) << " epochs | " << Fmt("%.0f", st.cn0.median) << " (" << Fmt("%.0f", st.cn0.p10)
       << ") dB-Hz | " << Mm(st.dd_m.rms) << " / " << Mm(st.dd_m.median_abs) << " / "
       << Pct(st.dd_share_over_threshold) << " (" << st.dd_mode << ") | " << Fmt("%.1f", st.dd_per_pair) << " |\n";
}

void Population(std::ostream& md, const GnssStats& s) {
  md << "\n## Population, arcs and LLI\n\n";
  md << "| system | sat-epochs (scored / below mask / no ephemeris or position / all) | satellites per epoch | arcs | "
        "arc mean / median / p90 | arcs broken by LLI / gap / missing | arc mean, split at any LLI bit | LLI bit 0 | "
        "LLI bit 1 (half cycle) |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& st : s.systems)
    md << "| " << SystemName(st.system) << " | " << st.sat_epochs << " / " << st.sat_epochs_below_mask << " / "
       << st.sat_epochs_no_geometry << " / " << st.sat_epochs_total << " | " << Fmt("%.1f", st.satellites_per_epoch)
       << " | " << st.arcs.count << " | " << Fmt("%.1f", st.arcs.mean) << " / " << Fmt("%.1f", st.arcs.median)
       << " / " << Fmt("%.1f", st.arcs.p90) << " | " << st.arc_breaks_lli << " / " << st.arc_breaks_gap << " / "
       << st.arc_breaks_missing << " | " << Fmt("%.1f", st.arcs_any_lli.mean) << " | " << Pct(st.lli_slip_rate) << " | "
       << (st.half_cycle_known ? Pct(st.lli_half_cycle_rate) : std::string("unknown")) << " |\n";
}

void CmcAndDoppler(std::ostream& md, const GnssStats& s) {
  md << "\n## Code minus carrier and Doppler\n\n";
  md << "| system | CMC first difference / sqrt 2: RMS / median abs | CMC minus arc mean (arcs >= "
     << s.options.cmc_min_arc_epochs << " epochs): RMS / median abs | Doppler residual RMS / median abs | Doppler "
     << "epochs (mode) |\n|---|---|---|---|---|\n";
  for (const auto& st : s.systems)
    md << "| " << SystemName(st.system) << " | " << Fmt("%.3f", st.cmc_diff_m.rms) << " / "
       << Fmt("%.3f", st.cmc_diff_m.median_abs) << " m | " << Fmt("%.3f", st.cmc_arc_m.rms) << " / "
       << Fmt("%.3f", st.cmc_arc_m.median_abs) << " m | " << Fmt("%.3f", st.doppler_residual_mps.rms) << " / "
       << Fmt("%.3f", st.doppler_residual_mps.median_abs) << " m/s | " << st.doppler_epochs << " ("
       << st.doppler_mode << ") |\n";
}

void ByElevation(std::ostream& md, const GnssStats& s) {
  for (const auto& st : s.systems) {
    md << "\n## " << SystemName(st.system) << " by elevation (all sat-epochs at or above 0 deg)\n\n";
    md << "| elevation | sat-epochs | phase present | C/N0 median | CMC first difference RMS / median abs |\n";
    md << "|---|---|---|---|---|\n";
    for (const auto& b : st.by_elevation)
      md << "| " << Fmt("%.0f", b.lo_deg) << "-" << Fmt("%.0f", b.hi_deg) << " deg | " << b.sat_epochs << " | "
         << Pct(b.sat_epochs ? double(b.phase_sat_epochs) / double(b.sat_epochs) : kNaN) << " | "
         << Fmt("%.1f", b.cn0_median_dbhz) << " dB-Hz | " << Fmt("%.3f", b.cmc_diff_m.rms) << " / "
         << Fmt("%.3f", b.cmc_diff_m.median_abs) << " m |\n";
  }
}

// phase by C/N0, the C/N0 change and the half cycles
void ByCn0(std::ostream& md, const GnssStats& s) {
  md << "\n## Phase present by C/N0 (scored sat-epochs)\n\n| system | C/N0 | sat-epochs | phase present |\n"
     << "|---|---|---|---|\n";
  for (const auto& st : s.systems)
    for (const auto& b : st.by_cn0)
      md << "| " << SystemName(st.system) << " | "
         << (std::isfinite(b.hi) ? Fmt("%g", b.lo) + "-" + Fmt("%g", b.hi) : ">= " + Fmt("%g", b.lo)) << " dB-Hz | "
         << b.sat_epochs << " | " << Pct(b.sat_epochs ? double(b.phase_sat_epochs) / double(b.sat_epochs) : kNaN)
         << " |\n";
  md << "\nC/N0 change of one satellite over a lag (RMS, scored sat-epochs): how fast the signal fades.\n\n"
     << "| system | lag | pairs | RMS change |\n|---|---|---|---|\n";
  for (const auto& st : s.systems)
    for (const auto& c : st.cn0_change)
      md << "| " << SystemName(st.system) << " | " << Fmt("%g", c.lag_s) << " s | " << c.pairs << " | "
         << Fmt("%.2f", c.rms_db) << " dB |\n";
  if (!s.systems.empty() && s.systems[0].half_cycle_known) {
    md << "\nHalf cycles: the share of arcs whose first epoch has LLI bit 1 set, and the rate at which a set bit "
          "clears from one epoch of an arc to the next.\n\n| system | arcs | begin with bit 1 | clear rate per "
          "epoch (cleared / still set) |\n|---|---|---|---|\n";
    for (const auto& st : s.systems)
      md << "| " << SystemName(st.system) << " | " << st.arcs_started << " | "
         << Pct(st.arcs_started_half_cycle_share) << " | " << Fmt("%.3f", st.half_cycle_clear_rate) << " ("
         << st.half_cycle_cleared << " / " << st.half_cycle_kept << ") |\n";
  }
}

void DoubleDifferences(std::ostream& md, const GnssStats& s) {
  md << "\n## 1 s double differences\n\n";
  md << "| system | mode | epoch pairs considered / with DDs | DDs | RMS | median abs | p90 / p99 abs | share > threshold "
        "| share > " << Fmt("%.2f", s.options.dd_gross_m) << " m (gross) | RMS of the others |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& st : s.systems) {
    std::vector<double> a;
    for (double x : st.dd_values_m) a.push_back(std::fabs(x));
    std::sort(a.begin(), a.end());
    md << "| " << SystemName(st.system) << " | " << st.dd_mode << " | " << st.dd_pairs_considered << " / "
       << st.dd_pairs << " | " << st.dd_m.count << " | " << Mm(st.dd_m.rms) << " | " << Mm(st.dd_m.median_abs)
       << " | " << Mm(QuantileSorted(a, 0.9)) << " / " << Mm(st.dd_p99_abs_m) << " | "
       << Pct(st.dd_share_over_threshold) << " | " << Pct(st.dd_share_gross) << " | " << Mm(st.dd_core_rms_m)
       << " |\n";
  }
}

// kind 0: C/N0 bins, 1: arc age bins, 2: half-cycle flag classes, 3: motion classes
void DdBinTable(std::ostream& md, const GnssStats& s, const std::string& title, int kind) {
  static const char* const kHalf[3] = {"bit 1 not set", "bit 1 set, unchanged", "bit 1 changed"};
  static const char* const kMotion[5] = {"standing", "moving, turning < 2 deg/s", "turning 2-10 deg/s",
                                         "turning >= 10 deg/s", "moving, turn unknown"};
  md << "\n" << title << "\n\n| system | bin | DDs | share > threshold | median abs |\n|---|---|---|---|---|\n";
  for (const auto& st : s.systems)
    for (const DdBin& b : kind == 0   ? st.dd_by_cn0
                          : kind == 1 ? st.dd_by_age
                          : kind == 2 ? st.dd_by_half_cycle
                                      : st.dd_by_motion) {
      const bool last = !std::isfinite(b.hi);
      std::string range;
      if (kind == 0) range = (last ? ">= " + Fmt("%g", b.lo) : Fmt("%g", b.lo) + "-" + Fmt("%g", b.hi)) + " dB-Hz";
      if (kind == 1)
        range = (last ? ">= " + Fmt("%g", b.lo)
                      : b.hi == b.lo + 1 ? Fmt("%g", b.lo) : Fmt("%g", b.lo) + "-" + Fmt("%g", b.hi - 1)) +
                " epochs";
      if (kind == 2) range = kHalf[std::clamp(static_cast<int>(b.lo), 0, 2)];
      if (kind == 3) range = kMotion[std::clamp(static_cast<int>(b.lo), 0, 4)];
      md << "| " << SystemName(st.system) << " | " << range << " | " << b.count << " | "
         << Pct(b.share_over_threshold) << " | " << Mm(b.median_abs_m) << " |\n";
    }
}

void DdBins(std::ostream& md, const GnssStats& s) {
  DdBinTable(md, s, "By the weakest C/N0 of the DD's four phases (a bin holds [lo, hi)):", 0);
  DdBinTable(md, s, "By the younger arc's age at the second epoch (epochs since the arc began, that epoch included):", 1);
  if (s.systems.empty() || !s.systems[0].dd_by_half_cycle.empty())
    DdBinTable(md, s, "By LLI bit 1 (half cycle) on the DD's four phases:", 2);
  if (s.has_truth)
    DdBinTable(md, s,
               "Settled DDs (both arcs " + std::to_string(s.options.dd_settled_age_epochs) +
                   " epochs old or more) by the antenna's motion over the pair, from the truth:",
               3);
}

// with a truth
void SlowError(std::ostream& md, const GnssStats& s) {
  md << "\nSlow error: over windows of " << s.options.dd_slow_window
     << " consecutive epoch pairs of one satellite against one reference, the sum of the DDs over the window's "
        "time span: the rate of what accumulates into a drift (the phase noise nearly cancels from it).\n\n";
  md << "| system | windows | RMS | median abs |\n|---|---|---|---|\n";
  for (const auto& st : s.systems)
    md << "| " << SystemName(st.system) << " | " << st.dd_slow.count << " | " << Fmt("%.2f", 1e3 * st.dd_slow.rms)
       << " mm/s | " << Fmt("%.2f", 1e3 * st.dd_slow.median_abs) << " mm/s |\n";
}

// with a truth
void TrackingByMotion(std::ostream& md, const GnssStats& s) {
  md << "\nTracking by the antenna's motion over the epoch pair ending at the epoch (standing: under 0.5 m/s): "
        "phase present, the share of phase sat-epochs that start an arc (no phase the epoch before, or LLI bit 0), "
        "and the C/N0 change from the epoch before.\n\n";
  md << "| system | motion | sat-epochs | phase present | arc starts | C/N0 change RMS |\n|---|---|---|---|---|---|\n";
  for (const auto& st : s.systems)
    for (size_t c = 0; c < st.tracking_by_motion.size(); ++c) {
      const SystemStats::MotionTracking& mt = st.tracking_by_motion[c];
      md << "| " << SystemName(st.system) << " | " << (c == 0 ? "standing" : "moving") << " | " << mt.sat_epochs
         << " | " << Pct(mt.phase_share) << " | " << Pct(mt.arc_start_rate) << " | "
         << Fmt("%.2f dB", mt.cn0_change_rms_db) << " |\n";
    }
}

// with a truth
void AcrossPhaseGap(std::ostream& md, const GnssStats& s) {
  md << "\nAcross a one-epoch phase gap: the 2 s DDs of satellites whose phase is missing at the middle epoch "
        "and returns without LLI bit 0, against a reference tracked at all three epochs, beside the 2 s DDs of "
        "satellites tracked throughout. A receiver that keeps the ambiguity across the gap shows the same "
        "residuals; one that re-locks silently shows whole-cycle (or random) steps.\n\n";
  md << "| system | DDs across a gap | share > threshold | within threshold of a non-zero whole cycle | "
        "median abs | DDs tracked throughout | share > threshold | median abs |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& st : s.systems)
    md << "| " << SystemName(st.system) << " | " << st.gap_dd_m.count << " | " << Pct(st.gap_dd_share_over_threshold)
       << " | " << Pct(st.gap_dd_whole_cycle_share) << " | " << Mm(st.gap_dd_m.median_abs) << " | "
       << st.gap_cont_dd_m.count << " | " << Pct(st.gap_cont_dd_share_over_threshold) << " | "
       << Mm(st.gap_cont_dd_m.median_abs) << " |\n";
}

void PlotsAndNotes(std::ostream& md, const GnssStats& s, const std::vector<std::string>& plots) {
  if (!plots.empty()) {
    md << "\n## Histograms\n\n";
    for (const auto& p : plots) md << "![" << p << "](" << p << ")\n";
  }
  if (!s.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const auto& n : s.notes) md << "- " << n << "\n";
  }
}

}  // namespace

std::string GnssStatsMarkdown(const GnssStats& s, const GnssStatsInputs& in, const std::vector<std::string>& plots) {
  std::ostringstream md;
  Header(md, s, in);
  if (s.has_truth) Route(md, s);
  Summary(md, s);
  Population(md, s);
  CmcAndDoppler(md, s);
  ByElevation(md, s);
  ByCn0(md, s);
  DoubleDifferences(md, s);
  DdBins(md, s);
  if (s.has_truth) {
    SlowError(md, s);
    TrackingByMotion(md, s);
    AcrossPhaseGap(md, s);
  }
  PlotsAndNotes(md, s, plots);
  return md.str();
}

}  // namespace gvo::tools
