#include "tools/gnss_quality/gnss_stats_tracking.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "sensors/common/statistics.h"
#include "tools/eval/distribution.h"

namespace gvo::tools::gnss_stats_internal {

namespace {

struct ArcMember {
  size_t epoch;
  const SatGeo* geo;
};
struct Arc {
  std::vector<ArcMember> members;
};
enum class Break { kEnd, kLli, kGap, kMissing };

// Arcs of one system above mask_rad (see the header, figure 2).
std::vector<Arc> BuildArcs(const std::vector<std::vector<SatGeo>>& geo, const std::vector<EpochContext>& ctx,
                           gnss::System sys, double mask_rad, double max_gap_s, bool split_half_cycle,
                           size_t breaks[4]) {
  std::vector<Arc> done;
  std::map<gnss::SatId, Arc> open;
  for (int i = 0; i < 4; ++i) breaks[i] = 0;
  auto close = [&](std::map<gnss::SatId, Arc>::iterator it, Break why) {
    ++breaks[static_cast<int>(why)];
    done.push_back(std::move(it->second));
    return open.erase(it);
  };
  for (size_t k = 0; k < geo.size(); ++k) {
    const bool gap_ok = k > 0 && ctx[k].t_s - ctx[k - 1].t_s <= max_gap_s;
    for (const SatGeo& g : geo[k]) {
      if (g.m->sat.sys != sys) continue;
      if (!(g.ok && g.el_rad >= mask_rad && ValidPhase(*g.m))) continue;
      auto it = open.find(g.m->sat);
      if (it != open.end()) {
        const bool lli = g.m->lli || (split_half_cycle && (g.raw_lli & gnss::kLliHalfCycle));
        if (it->second.members.back().epoch + 1 == k && gap_ok && !lli) {
          it->second.members.push_back({k, &g});
          continue;
        }
        const Break why = it->second.members.back().epoch + 1 != k ? Break::kMissing
                          : !gap_ok                                ? Break::kGap
                                                                   : Break::kLli;
        close(it, why);
      }
      Arc a;
      a.members.push_back({k, &g});
      open.emplace(g.m->sat, std::move(a));
    }
    // arcs without this epoch are over
    for (auto it = open.begin(); it != open.end();) {
      if (it->second.members.back().epoch != k) {
        it = close(it, Break::kMissing);
      } else {
        ++it;
      }
    }
  }
  for (auto it = open.begin(); it != open.end();) it = close(it, Break::kEnd);
  return done;
}

int BinOf(const std::vector<double>& edges_deg, double el_rad) {
  const double e = gnss::RadToDeg(el_rad);
  for (size_t i = 0; i + 1 < edges_deg.size(); ++i) {
    const bool last = i + 2 == edges_deg.size();
    if (e >= edges_deg[i] && (e < edges_deg[i + 1] || (last && e <= edges_deg[i + 1]))) return static_cast<int>(i);
  }
  return -1;
}

// The bin edges of the tables by elevation and by C/N0.
void InitBins(const GnssStatsOptions& o, SystemStats* st) {
  const size_t nbins = o.elevation_bins_deg.size() - 1;
  st->by_elevation.resize(nbins);
  for (size_t i = 0; i < nbins; ++i) {
    st->by_elevation[i].lo_deg = o.elevation_bins_deg[i];
    st->by_elevation[i].hi_deg = o.elevation_bins_deg[i + 1];
  }
  const std::vector<double>& cn0_edges = o.dd_cn0_edges_dbhz;
  st->by_cn0.resize(cn0_edges.size());
  for (size_t i = 0; i < cn0_edges.size(); ++i) {
    st->by_cn0[i].lo = cn0_edges[i];
    st->by_cn0[i].hi = i + 1 < cn0_edges.size() ? cn0_edges[i + 1] : std::numeric_limits<double>::infinity();
  }
}

double Cmc(const SatGeo* g) { return g->m->pseudorange_m - g->m->wavelength_m * g->m->phase_cyc; }

double DopplerY(const SatGeo* g) {
  return -g->m->wavelength_m * g->m->doppler_hz + kC * g->range.sat.clock_drift_sps;
}

// With the truth velocity v: the residuals after the mean (the clock drift). False with fewer
// than 2 satellites.
bool TruthVelocityResiduals(const std::vector<const SatGeo*>& rows, const Eigen::Vector3d& v,
                            std::vector<double>* dop) {
  if (rows.size() < 2) return false;
  std::vector<double> r;
  double mean = 0;
  for (const SatGeo* g : rows) {
    r.push_back(DopplerY(g) - g->range.RangeRate(v));
    mean += r.back();
  }
  mean /= static_cast<double>(r.size());
  for (double x : r) dop->push_back(x - mean);
  return true;
}

// Without a truth: the residuals after fitting the velocity and the drift. False with fewer
// than 5 satellites or a failed fit.
bool FittedVelocityResiduals(const std::vector<const SatGeo*>& rows, std::vector<double>* dop) {
  if (rows.size() < 5) return false;
  // range rate = (a - u.v) / k: linear in v and the drift
  Eigen::MatrixXd H(rows.size(), 4);
  Eigen::VectorXd y(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const gnss::RangeSolution& rs = rows[i]->range;
    const Eigen::Vector3d& rsat = rs.sat.r_ecef_m;
    const Eigen::Vector3d& u = rs.u_rx_to_sat;
    const double a = u.dot(rs.sat.v_ecef_mps);
    const double b = gnss::kOmegaEarth_radps * (u.x() * rsat.y() - u.y() * rsat.x());
    const double kk = 1.0 + (a - b) / kC;
    H.row(i) << -u.transpose() / kk, 1.0;
    y[i] = DopplerY(rows[i]) - a / kk;
  }
  const Eigen::VectorXd x = H.colPivHouseholderQr().solve(y);
  if (!x.allFinite()) return false;
  const Eigen::VectorXd e = y - H * x;
  for (int i = 0; i < e.size(); ++i) dop->push_back(e[i]);
  return true;
}


}  // namespace

Cn0Series ScorePopulation(const SystemScope& s, SystemStats* out) {
  SystemStats& st = *out;
  const GnssStatsOptions& o = s.o;
  const size_t nbins = o.elevation_bins_deg.size() - 1;
  InitBins(o, &st);
  std::vector<std::vector<double>> bin_cn0(nbins);
  std::map<std::string, int> codes;
  size_t epochs_with_sats = 0;
  const std::vector<double>& cn0_edges = o.dd_cn0_edges_dbhz;
  Cn0Series cn0_series;  // (t, C/N0) per satellite
  for (size_t k = 0; k < s.epochs.size(); ++k) {
    bool any = false;
    for (const SatGeo& g : s.geo[k]) {
      if (g.m->sat.sys != s.sys) continue;
      ++st.sat_epochs_total;
      ++codes[g.m->code];
      if (!g.ok) {
        ++st.sat_epochs_no_geometry;
        continue;
      }
      const bool phase = ValidPhase(*g.m);
      if (g.el_rad >= 0.0) {
        const int b = BinOf(o.elevation_bins_deg, g.el_rad);
        if (b >= 0) {
          ++st.by_elevation[b].sat_epochs;
          if (phase) ++st.by_elevation[b].phase_sat_epochs;
          if (std::isfinite(g.m->cn0_dbhz) && g.m->cn0_dbhz > 0) bin_cn0[b].push_back(g.m->cn0_dbhz);
        }
      }
      if (g.el_rad < s.mask) {
        ++st.sat_epochs_below_mask;
        continue;
      }
      any = true;
      ++st.sat_epochs;
      if (std::isfinite(g.m->cn0_dbhz) && g.m->cn0_dbhz > 0) {
        st.cn0_dbhz.push_back(g.m->cn0_dbhz);
        cn0_series[g.m->sat].push_back({s.ctx[k].t_s, g.m->cn0_dbhz});
        SystemStats::Cn0Bin& cb = st.by_cn0[EdgeBin(cn0_edges, g.m->cn0_dbhz)];
        ++cb.sat_epochs;
        if (phase) ++cb.phase_sat_epochs;
      }
      if (!phase) continue;
      ++st.phase_sat_epochs;
      if (g.m->lli) ++st.lli_slip;
      if (s.have_raw && (g.raw_lli & gnss::kLliHalfCycle)) ++st.lli_half_cycle;
    }
    if (any) ++epochs_with_sats;
  }
  for (const auto& [c, n] : codes) st.signal += (st.signal.empty() ? "" : ",") + c;
  st.phase_availability = st.sat_epochs ? double(st.phase_sat_epochs) / double(st.sat_epochs) : kNaN;
  st.satellites_per_epoch = epochs_with_sats ? double(st.sat_epochs) / double(epochs_with_sats) : kNaN;
  st.half_cycle_known = s.have_raw;
  st.lli_slip_rate = st.phase_sat_epochs ? double(st.lli_slip) / double(st.phase_sat_epochs) : kNaN;
  st.lli_half_cycle_rate =
      s.have_raw && st.phase_sat_epochs ? double(st.lli_half_cycle) / double(st.phase_sat_epochs) : kNaN;
  st.cn0 = Summarise(st.cn0_dbhz);
  for (size_t i = 0; i < nbins; ++i) st.by_elevation[i].cn0_median_dbhz = Median(bin_cn0[i]);
  return cn0_series;
}

void ScoreCn0Change(const SystemScope& s, const Cn0Series& cn0_series, SystemStats* st) {
  const GnssStatsOptions& o = s.o;
  const double max_gap_s = s.max_gap_s;
  // C/N0 change over each lag: for each sat-epoch, the first later one of the satellite at t + lag
  const double tol_s = o.gap_factor > 0.0 && max_gap_s > 0.0 ? 0.25 * max_gap_s / o.gap_factor : 0.0;
  for (double lag : o.cn0_lags_s) {
    SystemStats::Cn0Change c;
    c.lag_s = lag;
    double ss = 0.0;
    for (const auto& [sat, v] : cn0_series) {
      size_t j = 0;
      for (size_t i = 0; i < v.size(); ++i) {
        j = std::max(j, i + 1);  // a later sat-epoch, never the same one
        while (j < v.size() && v[j].first < v[i].first + lag - tol_s) ++j;
        if (j < v.size() && v[j].first <= v[i].first + lag + tol_s) {
          const double d = v[j].second - v[i].second;
          ss += d * d;
          ++c.pairs;
        }
      }
    }
    c.rms_db = c.pairs ? std::sqrt(ss / double(c.pairs)) : kNaN;
    st->cn0_change.push_back(c);
  }
}

void ScoreArcsAndCmc(const SystemScope& s, SystemStats* out) {
  SystemStats& st = *out;
  const GnssStatsOptions& o = s.o;
  const size_t nbins = o.elevation_bins_deg.size() - 1;
  std::vector<std::vector<double>> bin_cmc(nbins);
  size_t breaks[4];
  const std::vector<Arc> arcs = BuildArcs(s.geo, s.ctx, s.sys, s.mask, s.max_gap_s, false, breaks);
  st.arc_breaks_lli = breaks[static_cast<int>(Break::kLli)];
  st.arc_breaks_gap = breaks[static_cast<int>(Break::kGap)];
  st.arc_breaks_missing = breaks[static_cast<int>(Break::kMissing)];
  std::vector<double> lengths, cmc_arc;
  for (const Arc& a : arcs) {
    st.arc_lengths.push_back(static_cast<int>(a.members.size()));
    lengths.push_back(static_cast<double>(a.members.size()));
    for (size_t j = 1; j < a.members.size(); ++j)
      st.cmc_diff_values_m.push_back((Cmc(a.members[j].geo) - Cmc(a.members[j - 1].geo)) / std::sqrt(2.0));
    if (static_cast<int>(a.members.size()) >= o.cmc_min_arc_epochs) {
      double mean = 0;
      for (const auto& m : a.members) mean += Cmc(m.geo);
      mean /= static_cast<double>(a.members.size());
      for (const auto& m : a.members) cmc_arc.push_back(Cmc(m.geo) - mean);
    }
  }
  st.arcs = Summarise(lengths);
  st.cmc_diff_m = Summarise(st.cmc_diff_values_m);
  st.cmc_arc_m = Summarise(cmc_arc);
  size_t breaks0[4];
  if (s.have_raw) {
    std::vector<double> any;
    for (const Arc& a : BuildArcs(s.geo, s.ctx, s.sys, s.mask, s.max_gap_s, true, breaks0))
      any.push_back(static_cast<double>(a.members.size()));
    st.arcs_any_lli = Summarise(any);
  } else {
    st.arcs_any_lli = Summarise({});
  }
  for (const Arc& a : BuildArcs(s.geo, s.ctx, s.sys, 0.0, s.max_gap_s, false, breaks0))
    for (size_t j = 1; j < a.members.size(); ++j) {
      const int b = BinOf(o.elevation_bins_deg, a.members[j].geo->el_rad);
      if (b >= 0) bin_cmc[b].push_back((Cmc(a.members[j].geo) - Cmc(a.members[j - 1].geo)) / std::sqrt(2.0));
    }
  for (size_t i = 0; i < nbins; ++i) st.by_elevation[i].cmc_diff_m = Summarise(bin_cmc[i]);
}

ArcStates PhaseArcStates(const SystemScope& s, SystemStats* out) {
  SystemStats& st = *out;
  ArcStates states(s.epochs.size());
  const std::map<gnss::SatId, ArcState> none;  // before the first epoch
  for (size_t k = 0; k < s.epochs.size(); ++k) {
    std::map<gnss::SatId, ArcState>& arc = states[k];
    const std::map<gnss::SatId, ArcState>& arc_prev = k > 0 ? states[k - 1] : none;
    const bool gap = k > 0 && s.ctx[k].t_s - s.ctx[k - 1].t_s > s.max_gap_s;
    for (const SatGeo& g : s.geo[k]) {
      if (g.m->sat.sys != s.sys || !g.ok || g.el_rad < s.mask || !ValidPhase(*g.m)) continue;
      const bool h = g.raw_lli & gnss::kLliHalfCycle;
      auto it = arc_prev.find(g.m->sat);
      const bool continues = k > 0 && !gap && !g.m->lli && it != arc_prev.end();
      arc[g.m->sat] = {continues ? it->second.age + 1 : 1, h};
      if (!continues) {
        ++st.arcs_started;
        if (h) ++st.arcs_started_half_cycle;
      } else if (it->second.half) {
        ++(h ? st.half_cycle_kept : st.half_cycle_cleared);
      }
    }
  }
  st.arcs_started_half_cycle_share =
      s.have_raw && st.arcs_started ? double(st.arcs_started_half_cycle) / double(st.arcs_started) : kNaN;
  const size_t pending = st.half_cycle_cleared + st.half_cycle_kept;
  st.half_cycle_clear_rate = s.have_raw && pending ? double(st.half_cycle_cleared) / double(pending) : kNaN;
  return states;
}

void ScoreDoppler(const SystemScope& s, SystemStats* st) {
  const bool with_truth = s.truth != nullptr;
  st->doppler_mode = with_truth ? "truth velocity, clock drift fitted" : "velocity and clock drift fitted";
  std::vector<double> dop;
  for (size_t k = 0; k < s.epochs.size(); ++k) {
    const EpochContext& c = s.ctx[k];
    if (!c.has_position) continue;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (with_truth && !(c.from_truth && s.truth->VelocityAt(c.t_true.SecondsSinceEpoch(), &v))) continue;
    std::vector<const SatGeo*> rows;
    for (const SatGeo& g : s.geo[k])
      if (g.m->sat.sys == s.sys && g.ok && g.el_rad >= s.mask && std::isfinite(g.m->doppler_hz) &&
          g.m->doppler_hz != 0)
        rows.push_back(&g);
    const bool fitted = with_truth ? TruthVelocityResiduals(rows, v, &dop) : FittedVelocityResiduals(rows, &dop);
    if (!fitted) continue;
    ++st->doppler_epochs;
  }
  st->doppler_residual_mps = Summarise(dop);
}

}  // namespace gvo::tools::gnss_stats_internal
