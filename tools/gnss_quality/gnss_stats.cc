#include "tools/gnss_quality/gnss_stats.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sensors/common/statistics.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/dataset/dataset.h"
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
    clk = QuantileSorted(v, 0.5);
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
        g.phase = est::tdcp::MakePhaseSat(m, g.eph, g.range.t_tx, gnss::EvaluateEphemeris(*g.eph, g.range.t_tx));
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
  est::tdcp::PhaseModel phase_model;
  phase_model.troposphere = options.troposphere;
  phase_model.ionosphere = options.ionosphere;
  phase_model.elevation_mask_rad = mask;
  for (gnss::System s : options.systems)
    out.systems.push_back(ScoreSystem({s, epochs, ctx, geo, truth, motion, options, max_gap_s, raw_lli != nullptr,
                                       mask, phase_model, nav.gps_iono}));

  // the route from the truth: speed and turn rate over consecutive epoch pairs
  if (truth) out.truth_motion = SummariseRoute(motion);
  AddNotes(truth, raw_lli, &out);
  return out;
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
