#include "tools/gnss_quality/gnss_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/plot.h"
#include "tools/gnss_quality/gnss_stats_dd.h"
#include "tools/gnss_quality/gnss_stats_internal.h"
#include "tools/gnss_quality/gnss_stats_motion.h"
#include "tools/gnss_quality/gnss_stats_tracking.h"

namespace gvo::tools {

using namespace gnss_stats_internal;

namespace {

// c * receiver clock from the pseudoranges at a known position: the median of
// P - rho + c dts, iterated once for the reception time (robust to NLOS).
double ClockFromPseudoranges(const est::EpochMeasurements& m, const gnss::NavData& nav, const Eigen::Vector3d& r,
                             bool* ok) {
  double clk = 0.0;
  *ok = false;
  for (int it = 0; it < 2; ++it) {
    std::vector<double> v;
    const gnss::GpsTime t = m.t_rx - clk / kC;
    for (const auto& s : m.sats) {
      const gnss::KeplerEphemeris* eph = nav.Find(s.sat, m.t_rx);
      if (!eph) continue;
      const gnss::RangeSolution rs = gnss::SolveRange(*eph, r, t);
      v.push_back(s.pseudorange_m - rs.range_m + kC * rs.sat.clock_s);
    }
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    clk = Percentile(v, 50.0);
    *ok = true;
  }
  return clk;
}

void CheckInputs(const std::vector<est::EpochMeasurements>& epochs, const GnssStatsOptions& options,
                 const RawLli* raw_lli) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("gnss-stats options: " + why);
  if (raw_lli && raw_lli->size() != epochs.size())
    throw InputError("gnss-stats: the raw LLI flags are not parallel to the epochs");
  for (size_t k = 1; k < epochs.size(); ++k)
    if (!(epochs[k].t_rx > epochs[k - 1].t_rx))
      throw InputError("gnss-stats: epoch " + std::to_string(k + 1) + " (" + epochs[k].t_rx.ToString() +
                       "): epoch times must increase");
}

// receiver position and clock per epoch: the truth where it covers, else SPP
std::vector<EpochContext> EpochContexts(const std::vector<est::EpochMeasurements>& epochs, const gnss::NavData& nav,
                                        const TruthSource* truth, const GnssStatsOptions& options, GnssStats* out) {
  std::vector<EpochContext> ctx(epochs.size());
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  bool have_last = false;
  for (size_t k = 0; k < epochs.size(); ++k) {
    EpochContext& c = ctx[k];
    const est::EpochMeasurements& m = epochs[k];
    c.t_s = m.t_rx.SecondsSinceEpoch();
    c.t_true = m.t_rx;
    Eigen::Vector3d r;
    if (truth && truth->PositionAt(c.t_s, &r)) {
      bool ok = false;
      double clk = ClockFromPseudoranges(m, nav, r, &ok);
      // the truth at the true reception time, then the clock again
      if (ok && truth->PositionAt(c.t_s - clk / kC, &r)) clk = ClockFromPseudoranges(m, nav, r, &ok);
      if (ok) {
        c.has_position = c.from_truth = true;
        c.r = r;
        c.clock_m = clk;
        c.t_true = m.t_rx - clk / kC;
        ++out->epochs_with_truth;
        last = r;
        have_last = true;
        continue;
      }
    }
    const est::SppSolution sol = est::SolveSpp(m, nav, options.spp, have_last ? &last : nullptr);
    if (sol.valid) {
      c.spp_valid = c.has_position = true;
      c.r = sol.r_ecef_m;
      c.t_true = sol.ReceptionTime();
      c.clock_m = (m.t_rx - c.t_true) * kC;
      ++out->epochs_with_spp;
      last = c.r;
      have_last = true;
    }
  }
  return ctx;
}

// epochs without a position take the nearest one (for the elevations only)
void NearestPositions(const std::vector<est::EpochMeasurements>& epochs, const gnss::NavData& nav,
                      std::vector<EpochContext>* contexts) {
  std::vector<EpochContext>& ctx = *contexts;
  std::vector<long> prev(epochs.size(), -1), next(epochs.size(), -1);
  long p = -1;
  for (size_t k = 0; k < epochs.size(); ++k) {
    if (ctx[k].has_position) p = static_cast<long>(k);
    prev[k] = p;
  }
  p = -1;
  for (size_t k = epochs.size(); k-- > 0;) {
    if (ctx[k].has_position) p = static_cast<long>(k);
    next[k] = p;
  }
  for (size_t k = 0; k < epochs.size(); ++k) {
    if (ctx[k].has_position) continue;
    long j = prev[k];
    if (j < 0 || (next[k] >= 0 && next[k] - static_cast<long>(k) < static_cast<long>(k) - j)) j = next[k];
    if (j < 0) continue;
    bool ok = false;
    const double clk = ClockFromPseudoranges(epochs[k], nav, ctx[j].r, &ok);
    if (!ok) continue;
    ctx[k].has_position = true;
    ctx[k].r = ctx[j].r;
    ctx[k].clock_m = clk;
    ctx[k].t_true = epochs[k].t_rx - clk / kC;
  }
}

// geometry of every scored satellite
std::vector<std::vector<SatGeo>> SatelliteGeometry(const std::vector<est::EpochMeasurements>& epochs,
                                                   const gnss::NavData& nav, const std::vector<EpochContext>& ctx,
                                                   const GnssStatsOptions& options, const RawLli* raw_lli) {
  auto scored = [&](gnss::System s) {
    return std::find(options.systems.begin(), options.systems.end(), s) != options.systems.end();
  };
  std::vector<std::vector<SatGeo>> geo(epochs.size());
  for (size_t k = 0; k < epochs.size(); ++k) {
    const EpochContext& c = ctx[k];
    for (const auto& m : epochs[k].sats) {
      if (!scored(m.sat.sys)) continue;
      SatGeo g;
      g.m = &m;
      if (raw_lli) {
        auto it = (*raw_lli)[k].find(m.sat);
        if (it != (*raw_lli)[k].end()) g.raw_lli = it->second;
      }
      g.eph = nav.Find(m.sat, epochs[k].t_rx);
      if (g.eph && c.has_position) {
        g.range = gnss::SolveRange(*g.eph, c.r, c.t_true);
        g.el_rad = gnss::AzimuthElevation(c.r, g.range.sat.r_ecef_m).el_rad;
        g.tropo_m = Tropo(options, c.r, g.el_rad, c.t_true);
        g.ok = true;
      }
      geo[k].push_back(g);
    }
  }
  return geo;
}

// The figures of one system, one statistic family after the other.
SystemStats ScoreSystem(const SystemScope& s) {
  SystemStats st;
  st.system = s.sys;
  const Cn0Series cn0_series = ScorePopulation(s, &st);  // 1, 3, 4: population, phase, LLI, C/N0
  ScoreCn0Change(s, cn0_series, &st);
  ScoreArcsAndCmc(s, &st);                                // 2, 5: arcs and code minus carrier
  ScoreDoppler(s, &st);                                   // 6: Doppler residuals
  const ArcStates arcs = PhaseArcStates(s, &st);
  ScoreDoubleDifferences(s, arcs, &st);                   // 7: 1 s double differences
  if (s.truth != nullptr) {
    ScoreAcrossPhaseGap(s, &st);                          // 8: does the receiver keep the ambiguity?
    ScoreTrackingByMotion(s, &st);                        // 9: tracking by motion
  }
  return st;
}

void AddNotes(const TruthSource* truth, const RawLli* raw_lli, GnssStats* out) {
  if (truth) {
    out->notes.push_back("receiver positions from the truth (" + truth->description() +
                         ") where it covers the epoch (" + std::to_string(out->epochs_with_truth) + " of " +
                         std::to_string(out->epochs) +
                         " epochs), else SPP; the Doppler and DD figures use the truth epochs only");
  } else {
    out->notes.push_back(
        "no truth: positions from SPP; the DD residual is POST-FIT (a displacement fitted per epoch pair to the DDs "
        "themselves, >= 4 DDs), so smaller than against a truth; Doppler residuals after fitting velocity and drift");
  }
  if (!raw_lli) out->notes.push_back("raw LLI flags not given: the half-cycle rate is unknown");
  for (const auto& st : out->systems) {
    if (st.sat_epochs_total == 0)
      out->notes.push_back(std::string(SystemName(st.system)) + ": no observations in the log");
    else if (st.sat_epochs_no_geometry == st.sat_epochs_total)
      out->notes.push_back(std::string(SystemName(st.system)) +
                           ": no satellite has an ephemeris (or no position): nothing scored; give its navigation file");
  }
}

}  // namespace

GnssStats ComputeGnssStats(const std::vector<est::EpochMeasurements>& epochs, const gnss::NavData& nav,
                           const TruthSource* truth, const GnssStatsOptions& options, const RawLli* raw_lli) {
  CheckInputs(epochs, options, raw_lli);
  GnssStats out;
  out.options = options;
  out.epochs = epochs.size();
  out.has_truth = truth != nullptr;
  if (truth) out.truth_description = truth->description();
  {
    std::vector<double> dt;
    for (size_t k = 1; k < epochs.size(); ++k) dt.push_back(epochs[k].t_rx - epochs[k - 1].t_rx);
    out.median_interval_s = Median(dt);
  }
  const double max_gap_s = std::isfinite(out.median_interval_s) ? options.gap_factor * out.median_interval_s : 0.0;

  std::vector<EpochContext> ctx = EpochContexts(epochs, nav, truth, options, &out);
  NearestPositions(epochs, nav, &ctx);
  for (const auto& c : ctx)
    if (c.has_position) ++out.epochs_with_position;
  const std::vector<std::vector<SatGeo>> geo = SatelliteGeometry(epochs, nav, ctx, options, raw_lli);

  const std::vector<PairMotion> motion = truth ? TruthPairMotion(ctx, max_gap_s) : std::vector<PairMotion>(ctx.size());
  const double mask = gnss::DegToRad(options.elevation_mask_deg);
  for (gnss::System s : options.systems)
    out.systems.push_back(
        ScoreSystem({s, epochs, ctx, geo, truth, motion, options, max_gap_s, raw_lli != nullptr, mask}));

  // the route from the truth: speed and turn rate over consecutive epoch pairs
  if (truth) out.truth_motion = SummariseRoute(motion);
  AddNotes(truth, raw_lli, &out);
  return out;
}


// ---------------------------------------------------------------- outputs

namespace {

nlohmann::json Num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json DistJson(const Distribution& d) {
  return {{"count", d.count},   {"mean", Num(d.mean)},         {"rms", Num(d.rms)},  {"median", Num(d.median)},
          {"median_abs", Num(d.median_abs)}, {"p10", Num(d.p10)}, {"p90", Num(d.p90)}, {"min", Num(d.min)},
          {"max", Num(d.max)}};
}

nlohmann::json DdBinsJson(const std::vector<DdBin>& bins) {
  nlohmann::json a = nlohmann::json::array();
  for (const DdBin& b : bins)
    a.push_back({{"lo", b.lo},
                 {"hi", Num(b.hi)},
                 {"count", b.count},
                 {"share_over_threshold", Num(b.share_over_threshold)},
                 {"median_abs_m", Num(b.median_abs_m)}});
  return a;
}

std::string Fmt(const char* f, double x) {
  if (!std::isfinite(x)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}
std::string Pct(double share) { return Fmt("%.1f %%", 100.0 * share); }
std::string Mm(double m) { return Fmt("%.1f mm", 1000.0 * m); }

// Bars of a histogram as closed outlines (NaN between bars).
plot::Series Bars(const std::vector<double>& values, double lo, double hi, double width, size_t* outside) {
  const size_t n = static_cast<size_t>(std::ceil((hi - lo) / width - 1e-9));
  std::vector<double> count(n, 0.0);
  *outside = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (v < lo || v >= hi) {
      ++*outside;
      continue;
    }
    count[std::min(n - 1, static_cast<size_t>((v - lo) / width))] += 1.0;
  }
  plot::Series s;
  s.color = plot::PaletteColor(0);
  for (size_t i = 0; i < n; ++i) {
    if (count[i] == 0) continue;
    const double x0 = lo + width * static_cast<double>(i), x1 = x0 + width;
    for (auto [x, y] : {std::pair{x0, 0.0}, {x0, count[i]}, {x1, count[i]}, {x1, 0.0}}) {
      s.xs.push_back(x);
      s.ys.push_back(y);
    }
    s.xs.push_back(kNaN);
    s.ys.push_back(kNaN);
  }
  if (s.xs.empty()) {  // an empty histogram still gets axes
    s.xs = {lo, hi};
    s.ys = {0.0, 0.0};
  }
  return s;
}

std::string Histogram(const std::string& title, const std::string& xlabel, const std::vector<double>& values, double lo,
                      double hi, double width) {
  size_t outside = 0;
  plot::Series s = Bars(values, lo, hi, width, &outside);
  std::string t = title + " (" + std::to_string(values.size()) + " values";
  if (outside) t += ", " + std::to_string(outside) + " outside the axis";
  t += ")";
  plot::PlotOptions po;
  po.width = 900;
  po.height = 550;
  po.y_from_zero = true;
  return plot::RenderLinePlotPng(t, xlabel, "count", {s}, po);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> RenderGnssStatsPlots(const GnssStats& s) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& st : s.systems) {
    if (st.sat_epochs == 0) continue;
    const std::string k = SysKey(st.system), name = SystemName(st.system);
    out.emplace_back("cn0_" + k + ".png", Histogram(name + " C/N0", "C/N0 (dB-Hz)", st.cn0_dbhz, 10.0, 60.0, 1.0));
    std::vector<double> log_len;
    for (int n : st.arc_lengths) log_len.push_back(std::log10(static_cast<double>(n)));
    out.emplace_back("arcs_" + k + ".png", Histogram(name + " phase arc lengths", "arc length, log10(epochs)",
                                                     log_len, 0.0, 4.0, 0.1));
    std::vector<double> dd_mm;
    for (double x : st.dd_values_m) dd_mm.push_back(1000.0 * x);
    out.emplace_back("dd_" + k + ".png", Histogram(name + " 1 s DD phase residual (" + st.dd_mode + ")",
                                                   "residual (mm)", dd_mm, -100.0, 100.0, 2.0));
    std::vector<double> cmc_cm;
    for (double x : st.cmc_diff_values_m) cmc_cm.push_back(100.0 * x);
    out.emplace_back("cmc_" + k + ".png", Histogram(name + " code minus carrier, first difference / sqrt 2",
                                                    "CMC (cm)", cmc_cm, -300.0, 300.0, 5.0));
  }
  return out;
}

std::string GnssStatsJson(const GnssStats& s, const GnssStatsInputs& in) {
  nlohmann::json j;
  j["tool"] = "gvo gnss-stats";
  j["inputs"] = {{"obs", in.obs}, {"nav", in.nav}, {"truth", in.truth.empty() ? nlohmann::json(nullptr) : nlohmann::json(in.truth)}};
  if (in.lever_arm_given) j["inputs"]["lever_arm_r_rv_inv_m"] = {in.lever_arm.x(), in.lever_arm.y(), in.lever_arm.z()};
  const GnssStatsOptions& o = s.options;
  std::vector<std::string> sys;
  for (auto x : o.systems) sys.push_back(SysKey(x));
  j["options"] = {{"systems", sys},
                  {"elevation_mask_deg", o.elevation_mask_deg},
                  {"gap_factor", o.gap_factor},
                  {"cmc_min_arc_epochs", o.cmc_min_arc_epochs},
                  {"dd_threshold_m", o.dd_threshold_m},
                  {"dd_gross_m", o.dd_gross_m},
                  {"dd_slow_window", o.dd_slow_window},
                  {"dd_cn0_edges_dbhz", o.dd_cn0_edges_dbhz},
                  {"dd_age_edges_epochs", o.dd_age_edges_epochs},
                  {"cn0_lags_s", o.cn0_lags_s},
                  {"dd_settled_age_epochs", o.dd_settled_age_epochs},
                  {"troposphere", o.troposphere},
                  {"elevation_bins_deg", o.elevation_bins_deg}};
  j["epochs"] = s.epochs;
  j["median_interval_s"] = Num(s.median_interval_s);
  j["has_truth"] = s.has_truth;
  j["truth"] = s.truth_description;
  j["epochs_with_truth"] = s.epochs_with_truth;
  j["epochs_with_spp"] = s.epochs_with_spp;
  j["epochs_with_position"] = s.epochs_with_position;
  if (s.has_truth)
    j["truth_motion"] = {{"epoch_pairs", s.truth_motion.pairs},
                         {"standing_share", Num(s.truth_motion.standing_share)},
                         {"speed_mps", DistJson(s.truth_motion.speed_mps)},
                         {"turn_dps", DistJson(s.truth_motion.turn_dps)},
                         {"turn_over_10_dps_share", Num(s.truth_motion.turn_over_10_share)},
                         {"turn_over_20_dps_share", Num(s.truth_motion.turn_over_20_share)}};
  for (const auto& st : s.systems) {
    nlohmann::json y;
    y["system"] = SystemName(st.system);
    y["signal"] = st.signal;
    y["sat_epochs_total"] = st.sat_epochs_total;
    y["sat_epochs_no_geometry"] = st.sat_epochs_no_geometry;
    y["sat_epochs_below_mask"] = st.sat_epochs_below_mask;
    y["sat_epochs"] = st.sat_epochs;
    y["satellites_per_epoch"] = Num(st.satellites_per_epoch);
    y["phase_sat_epochs"] = st.phase_sat_epochs;
    y["phase_availability"] = Num(st.phase_availability);
    y["arcs"] = DistJson(st.arcs);
    y["arcs"]["breaks"] = {{"lli", st.arc_breaks_lli}, {"gap", st.arc_breaks_gap}, {"missing", st.arc_breaks_missing}};
    y["arcs_split_at_any_lli"] = DistJson(st.arcs_any_lli);
    y["lli"] = {{"slip_bit0", st.lli_slip},
                {"slip_rate", Num(st.lli_slip_rate)},
                {"half_cycle_known", st.half_cycle_known},
                {"half_cycle_bit1", st.half_cycle_known ? nlohmann::json(st.lli_half_cycle) : nlohmann::json(nullptr)},
                {"half_cycle_rate", Num(st.lli_half_cycle_rate)},
                {"arcs_started", st.arcs_started},
                {"arcs_started_half_cycle_share", Num(st.arcs_started_half_cycle_share)},
                {"half_cycle_cleared", st.half_cycle_cleared},
                {"half_cycle_kept", st.half_cycle_kept},
                {"half_cycle_clear_rate", Num(st.half_cycle_clear_rate)}};
    y["cn0_dbhz"] = DistJson(st.cn0);
    y["cmc_diff_m"] = DistJson(st.cmc_diff_m);
    y["cmc_arc_mean_removed_m"] = DistJson(st.cmc_arc_m);
    nlohmann::json bins = nlohmann::json::array();
    for (const auto& b : st.by_elevation)
      bins.push_back({{"lo_deg", b.lo_deg},
                      {"hi_deg", b.hi_deg},
                      {"sat_epochs", b.sat_epochs},
                      {"phase_sat_epochs", b.phase_sat_epochs},
                      {"phase_availability", Num(b.sat_epochs ? double(b.phase_sat_epochs) / double(b.sat_epochs) : kNaN)},
                      {"cn0_median_dbhz", Num(b.cn0_median_dbhz)},
                      {"cmc_diff_m", DistJson(b.cmc_diff_m)}});
    y["by_elevation"] = bins;
    nlohmann::json cbins = nlohmann::json::array();
    for (const auto& b : st.by_cn0)
      cbins.push_back({{"lo_dbhz", b.lo},
                       {"hi_dbhz", Num(b.hi)},
                       {"sat_epochs", b.sat_epochs},
                       {"phase_sat_epochs", b.phase_sat_epochs},
                       {"phase_availability",
                        Num(b.sat_epochs ? double(b.phase_sat_epochs) / double(b.sat_epochs) : kNaN)}});
    y["by_cn0"] = cbins;
    nlohmann::json ch = nlohmann::json::array();
    for (const auto& c : st.cn0_change) ch.push_back({{"lag_s", c.lag_s}, {"pairs", c.pairs}, {"rms_db", Num(c.rms_db)}});
    y["cn0_change"] = ch;
    y["doppler"] = {{"mode", st.doppler_mode},
                    {"epochs", st.doppler_epochs},
                    {"residual_mps", DistJson(st.doppler_residual_mps)}};
    y["dd"] = {{"mode", st.dd_mode},
               {"epoch_pairs_considered", st.dd_pairs_considered},
               {"epoch_pairs", st.dd_pairs},
               {"dd_per_epoch_pair", Num(st.dd_per_pair)},
               {"residual_m", DistJson(st.dd_m)},
               {"share_over_threshold", Num(st.dd_share_over_threshold)},
               {"share_over_gross", Num(st.dd_share_gross)},
               {"core_rms_m", Num(st.dd_core_rms_m)},
               {"p99_abs_m", Num(st.dd_p99_abs_m)},
               {"by_weakest_cn0_dbhz", DdBinsJson(st.dd_by_cn0)},
               {"by_arc_age_epochs", DdBinsJson(st.dd_by_age)},
               {"by_half_cycle_flag", DdBinsJson(st.dd_by_half_cycle)},
               {"settled_by_motion", DdBinsJson(st.dd_by_motion)},
               {"settled_age_epochs", s.options.dd_settled_age_epochs},
               {"slow_window_epochs", s.options.dd_slow_window},
               {"slow_rate_mps", DistJson(st.dd_slow)}};
    nlohmann::json tm = nlohmann::json::array();
    for (size_t c = 0; c < st.tracking_by_motion.size(); ++c) {
      const SystemStats::MotionTracking& mt = st.tracking_by_motion[c];
      tm.push_back({{"motion", c == 0 ? "standing" : "moving"},
                    {"sat_epochs", mt.sat_epochs},
                    {"phase_share", Num(mt.phase_share)},
                    {"arc_starts", mt.arc_starts},
                    {"arc_start_rate", Num(mt.arc_start_rate)},
                    {"cn0_change_1_epoch_rms_db", Num(mt.cn0_change_rms_db)}});
    }
    y["tracking_by_motion"] = tm;
    y["across_phase_gap"] = {{"residual_m", DistJson(st.gap_dd_m)},
                             {"share_over_threshold", Num(st.gap_dd_share_over_threshold)},
                             {"whole_cycle_share", Num(st.gap_dd_whole_cycle_share)},
                             {"continuous_residual_m", DistJson(st.gap_cont_dd_m)},
                             {"continuous_share_over_threshold", Num(st.gap_cont_dd_share_over_threshold)}};
    j["systems"][SysKey(st.system)] = y;
  }
  j["notes"] = s.notes;
  return j.dump(2) + "\n";
}

std::string GnssStatsMarkdown(const GnssStats& s, const GnssStatsInputs& in, const std::vector<std::string>& plots) {
  std::ostringstream md;
  md << "# GNSS tracking and phase quality\n\n";
  md << "- observations: `" << in.obs << "`\n- navigation: `" << in.nav << "`\n";
  md << "- truth: " << (in.truth.empty() ? std::string("none") : "`" + in.truth + "` (" + s.truth_description + ")")
     << "\n";
  md << "- " << s.epochs << " epochs, median interval " << Fmt("%.3f", s.median_interval_s) << " s; "
     << s.epochs_with_truth << " with truth, " << s.epochs_with_spp << " with SPP only\n";
  md << "- elevation mask " << Fmt("%.1f", s.options.elevation_mask_deg) << " deg; arcs break at gaps > "
     << Fmt("%.2f", s.options.gap_factor) << " x the median interval and at LLI bit 0\n\n";

  if (s.has_truth) {
    const TruthMotion& tm = s.truth_motion;
    md << "The route (from the truth, " << tm.pairs << " epoch pairs): standing " << Pct(tm.standing_share)
       << "; speed while moving median " << Fmt("%.1f", tm.speed_mps.median) << " m/s (p90 "
       << Fmt("%.1f", tm.speed_mps.p90) << "); turn rate between consecutive moving pairs median "
       << Fmt("%.1f", tm.turn_dps.median) << " deg/s, p90 " << Fmt("%.1f", tm.turn_dps.p90) << ", largest "
       << Fmt("%.1f", tm.turn_dps.max) << "; " << Pct(tm.turn_over_10_share) << " at 10 deg/s or more, "
       << Pct(tm.turn_over_20_share) << " at 20 or more.\n\n";
  }
  md << "## Summary\n\n";
  md << "| system | signal | phase present | mean phase arc | C/N0 median (p10) | DD residual RMS / median / share > "
     << Fmt("%.0f", s.options.dd_threshold_m * 100) << " cm | DDs per epoch pair |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (const auto& st : s.systems)
    md << "| " << SystemName(st.system) << " | " << st.signal << " | " << Pct(st.phase_availability) << " | "
       << Fmt("%.1f", st.arcs.mean) << " epochs | " << Fmt("%.0f", st.cn0.median) << " (" << Fmt("%.0f", st.cn0.p10)
       << ") dB-Hz | " << Mm(st.dd_m.rms) << " / " << Mm(st.dd_m.median_abs) << " / "
       << Pct(st.dd_share_over_threshold) << " (" << st.dd_mode << ") | " << Fmt("%.1f", st.dd_per_pair) << " |\n";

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
       << " | " << Mm(Percentile(a, 90.0)) << " / " << Mm(st.dd_p99_abs_m) << " | "
       << Pct(st.dd_share_over_threshold) << " | " << Pct(st.dd_share_gross) << " | " << Mm(st.dd_core_rms_m)
       << " |\n";
  }
  // kind 0: C/N0 bins, 1: arc age bins, 2: half-cycle flag classes, 3: motion classes
  auto bin_table = [&](const std::string& title, int kind) {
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
  };
  bin_table("By the weakest C/N0 of the DD's four phases (a bin holds [lo, hi)):", 0);
  bin_table("By the younger arc's age at the second epoch (epochs since the arc began, that epoch included):", 1);
  if (s.systems.empty() || !s.systems[0].dd_by_half_cycle.empty())
    bin_table("By LLI bit 1 (half cycle) on the DD's four phases:", 2);
  if (s.has_truth)
    bin_table("Settled DDs (both arcs " + std::to_string(s.options.dd_settled_age_epochs) +
                  " epochs old or more) by the antenna's motion over the pair, from the truth:",
              3);
  if (s.has_truth) {
    md << "\nSlow error: over windows of " << s.options.dd_slow_window
       << " consecutive epoch pairs of one satellite against one reference, the sum of the DDs over the window's "
          "time span: the rate of what accumulates into a drift (the phase noise nearly cancels from it).\n\n";
    md << "| system | windows | RMS | median abs |\n|---|---|---|---|\n";
    for (const auto& st : s.systems)
      md << "| " << SystemName(st.system) << " | " << st.dd_slow.count << " | " << Fmt("%.2f", 1e3 * st.dd_slow.rms)
         << " mm/s | " << Fmt("%.2f", 1e3 * st.dd_slow.median_abs) << " mm/s |\n";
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

  if (!plots.empty()) {
    md << "\n## Histograms\n\n";
    for (const auto& p : plots) md << "![" << p << "](" << p << ")\n";
  }
  if (!s.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const auto& n : s.notes) md << "- " << n << "\n";
  }
  return md.str();
}

void WriteGnssStats(const std::string& out_dir, const GnssStats& s, const GnssStatsInputs& in) {
  const auto plots = RenderGnssStatsPlots(s);
  std::vector<std::string> names;
  for (const auto& p : plots) names.push_back(p.first);
  const std::string json = GnssStatsJson(s, in);
  const std::string md = GnssStatsMarkdown(s, in, names);
  DatasetStaging stage(out_dir, {"stats.json"});
  for (const auto& [name, bytes] : plots) WriteFileAtomically(stage.PathOf(name), bytes);
  WriteFileAtomically(stage.PathOf("stats.md"), md);
  WriteFileAtomically(stage.PathOf("stats.json"), json);
  stage.Commit();
}

}  // namespace gvo::tools
