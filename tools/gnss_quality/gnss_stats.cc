#include "tools/gnss_quality/gnss_stats.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/gnss/constants.h"
#include "sensors/gnss/range_model.h"
#include "sensors/gnss/rinex.h"
#include "sensors/gnss/troposphere.h"
#include "sensors/gnss/wgs84.h"
#include "tools/io/csv.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/plot.h"

namespace gvo::tools {

namespace fs = std::filesystem;
using gnss::kNaN;

// ---------------------------------------------------------------- the statistics

namespace {

constexpr double kC = gnss::kSpeedOfLight_mps;

bool ValidPhase(const est::SatMeasurement& m) { return std::isfinite(m.phase_cyc) && m.phase_cyc != 0.0; }

// The receiver position and clock of one epoch.
struct EpochContext {
  double t_s = 0.0;                 // receiver tag, GPS seconds
  bool has_position = false;
  bool from_truth = false;          // position interpolated from the truth
  bool spp_valid = false;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  double clock_m = 0.0;             // c * receiver clock offset
  gnss::GpsTime t_true;             // tag minus clock
};

// One scored-system satellite of one epoch, seen from the epoch's position.
struct SatGeo {
  const est::SatMeasurement* m = nullptr;
  const gnss::KeplerEphemeris* eph = nullptr;
  bool ok = false;                  // ephemeris and position known
  gnss::RangeSolution range;
  double el_rad = 0.0;
  double tropo_m = 0.0;
  int raw_lli = 0;
};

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

double Tropo(const GnssStatsOptions& o, const Eigen::Vector3d& r, double el, const gnss::GpsTime& t) {
  if (!o.troposphere) return 0.0;
  const gnss::Geodetic g = gnss::EcefToGeodetic(r);
  return gnss::SlantTroposphereDelay(el, g.lat_rad, g.h_m, gnss::FractionalDayOfYear(t));
}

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

// The bin of x among increasing lower edges: the last edge at or below x (the first bin also
// takes what lies below it).
size_t EdgeBin(const std::vector<double>& lower_edges, double x) {
  size_t b = 0;
  while (b + 1 < lower_edges.size() && x >= lower_edges[b + 1]) ++b;
  return b;
}

// The antenna's motion over the epoch pair ending at an epoch, from the truth (truth mode).
struct PairMotion {
  bool truth = false;     // the truth covers both epochs and the pair has no gap
  bool moving = false;    // 0.5 m/s or more
  double speed_mps = 0.0;
  double turn_dps = kNaN; // against the previous pair, when both move
  Eigen::Vector3d disp = Eigen::Vector3d::Zero();
};
constexpr double kMovingMps = 0.5;

std::vector<PairMotion> TruthPairMotion(const std::vector<EpochContext>& ctx, double max_gap_s) {
  std::vector<PairMotion> m(ctx.size());
  for (size_t k = 1; k < ctx.size(); ++k) {
    const EpochContext& A = ctx[k - 1];
    const EpochContext& B = ctx[k];
    const double dt = B.t_s - A.t_s;
    if (dt > max_gap_s || !(A.from_truth && B.from_truth)) continue;
    PairMotion& p = m[k];
    p.truth = true;
    p.disp = B.r - A.r;
    p.speed_mps = p.disp.norm() / dt;
    p.moving = p.speed_mps >= kMovingMps;
    const PairMotion& q = m[k - 1];
    if (p.moving && q.truth && q.moving) {
      const double c = std::clamp(p.disp.dot(q.disp) / (p.disp.norm() * q.disp.norm()), -1.0, 1.0);
      p.turn_dps = gnss::RadToDeg(std::acos(c)) / dt;
    }
  }
  return m;
}

int BinOf(const std::vector<double>& edges_deg, double el_rad) {
  const double e = gnss::RadToDeg(el_rad);
  for (size_t i = 0; i + 1 < edges_deg.size(); ++i) {
    const bool last = i + 2 == edges_deg.size();
    if (e >= edges_deg[i] && (e < edges_deg[i + 1] || (last && e <= edges_deg[i + 1]))) return static_cast<int>(i);
  }
  return -1;
}

// The figures of one system.
// The phase change of one satellite from a to b minus its geometric range
// change, satellite clock and troposphere change, with the receiver at rb for
// b (the ephemeris of a for both): the single difference whose difference
// between two satellites cancels the receiver clock.
double SingleDifference(const SatGeo& a, const SatGeo& b, const EpochContext& B, const Eigen::Vector3d& rb,
                        const GnssStatsOptions& o, Eigen::Vector3d* u_b) {
  gnss::RangeSolution rsb;
  double tb;
  if (b.eph == a.eph && rb == B.r) {
    rsb = b.range;
    tb = b.tropo_m;
  } else {
    rsb = gnss::SolveRange(*a.eph, rb, B.t_true);
    const gnss::AzEl ae = gnss::AzimuthElevation(rb, rsb.sat.r_ecef_m);
    tb = Tropo(o, rb, ae.el_rad, B.t_true);
  }
  if (u_b) *u_b = rsb.u_rx_to_sat;
  return b.m->wavelength_m * (b.m->phase_cyc - a.m->phase_cyc) - (rsb.range_m - a.range.range_m) +
         kC * (rsb.sat.clock_s - a.range.sat.clock_s) - (tb - a.tropo_m);
}

SystemStats ScoreSystem(gnss::System sys, const std::vector<est::EpochMeasurements>& epochs,
                        const std::vector<EpochContext>& ctx, const std::vector<std::vector<SatGeo>>& geo,
                        const TruthSource* truth, const std::vector<PairMotion>& motion, const GnssStatsOptions& o,
                        double max_gap_s, bool have_raw) {
  SystemStats st;
  st.system = sys;
  const double mask = gnss::DegToRad(o.elevation_mask_deg);
  const size_t nbins = o.elevation_bins_deg.size() - 1;
  st.by_elevation.resize(nbins);
  std::vector<std::vector<double>> bin_cn0(nbins), bin_cmc(nbins);
  for (size_t i = 0; i < nbins; ++i) {
    st.by_elevation[i].lo_deg = o.elevation_bins_deg[i];
    st.by_elevation[i].hi_deg = o.elevation_bins_deg[i + 1];
  }
  std::map<std::string, int> codes;
  size_t epochs_with_sats = 0;
  const std::vector<double>& cn0_edges = o.dd_cn0_edges_dbhz;
  st.by_cn0.resize(cn0_edges.size());
  for (size_t i = 0; i < cn0_edges.size(); ++i) {
    st.by_cn0[i].lo = cn0_edges[i];
    st.by_cn0[i].hi = i + 1 < cn0_edges.size() ? cn0_edges[i + 1] : std::numeric_limits<double>::infinity();
  }

  // 1, 3, 4: population, phase, LLI, C/N0
  std::map<gnss::SatId, std::vector<std::pair<double, double>>> cn0_series;  // (t, C/N0) per satellite
  for (size_t k = 0; k < epochs.size(); ++k) {
    bool any = false;
    for (const SatGeo& g : geo[k]) {
      if (g.m->sat.sys != sys) continue;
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
      if (g.el_rad < mask) {
        ++st.sat_epochs_below_mask;
        continue;
      }
      any = true;
      ++st.sat_epochs;
      if (std::isfinite(g.m->cn0_dbhz) && g.m->cn0_dbhz > 0) {
        st.cn0_dbhz.push_back(g.m->cn0_dbhz);
        cn0_series[g.m->sat].push_back({ctx[k].t_s, g.m->cn0_dbhz});
        SystemStats::Cn0Bin& cb = st.by_cn0[EdgeBin(cn0_edges, g.m->cn0_dbhz)];
        ++cb.sat_epochs;
        if (phase) ++cb.phase_sat_epochs;
      }
      if (!phase) continue;
      ++st.phase_sat_epochs;
      if (g.m->lli) ++st.lli_slip;
      if (have_raw && (g.raw_lli & gnss::kLliHalfCycle)) ++st.lli_half_cycle;
    }
    if (any) ++epochs_with_sats;
  }
  for (const auto& [c, n] : codes) st.signal += (st.signal.empty() ? "" : ",") + c;
  st.phase_availability = st.sat_epochs ? double(st.phase_sat_epochs) / double(st.sat_epochs) : kNaN;
  st.satellites_per_epoch = epochs_with_sats ? double(st.sat_epochs) / double(epochs_with_sats) : kNaN;
  st.half_cycle_known = have_raw;
  st.lli_slip_rate = st.phase_sat_epochs ? double(st.lli_slip) / double(st.phase_sat_epochs) : kNaN;
  st.lli_half_cycle_rate =
      have_raw && st.phase_sat_epochs ? double(st.lli_half_cycle) / double(st.phase_sat_epochs) : kNaN;
  st.cn0 = Summarise(st.cn0_dbhz);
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
    st.cn0_change.push_back(c);
  }
  for (size_t i = 0; i < nbins; ++i) st.by_elevation[i].cn0_median_dbhz = Median(bin_cn0[i]);

  // 2, 5: arcs and code minus carrier
  size_t breaks[4];
  const std::vector<Arc> arcs = BuildArcs(geo, ctx, sys, mask, max_gap_s, false, breaks);
  st.arc_breaks_lli = breaks[static_cast<int>(Break::kLli)];
  st.arc_breaks_gap = breaks[static_cast<int>(Break::kGap)];
  st.arc_breaks_missing = breaks[static_cast<int>(Break::kMissing)];
  std::vector<double> lengths, cmc_arc;
  auto cmc = [](const SatGeo* g) { return g->m->pseudorange_m - g->m->wavelength_m * g->m->phase_cyc; };
  for (const Arc& a : arcs) {
    st.arc_lengths.push_back(static_cast<int>(a.members.size()));
    lengths.push_back(static_cast<double>(a.members.size()));
    for (size_t j = 1; j < a.members.size(); ++j)
      st.cmc_diff_values_m.push_back((cmc(a.members[j].geo) - cmc(a.members[j - 1].geo)) / std::sqrt(2.0));
    if (static_cast<int>(a.members.size()) >= o.cmc_min_arc_epochs) {
      double mean = 0;
      for (const auto& m : a.members) mean += cmc(m.geo);
      mean /= static_cast<double>(a.members.size());
      for (const auto& m : a.members) cmc_arc.push_back(cmc(m.geo) - mean);
    }
  }
  st.arcs = Summarise(lengths);
  st.cmc_diff_m = Summarise(st.cmc_diff_values_m);
  st.cmc_arc_m = Summarise(cmc_arc);
  size_t breaks0[4];
  if (have_raw) {
    std::vector<double> any;
    for (const Arc& a : BuildArcs(geo, ctx, sys, mask, max_gap_s, true, breaks0))
      any.push_back(static_cast<double>(a.members.size()));
    st.arcs_any_lli = Summarise(any);
  } else {
    st.arcs_any_lli = Summarise({});
  }
  for (const Arc& a : BuildArcs(geo, ctx, sys, 0.0, max_gap_s, false, breaks0))
    for (size_t j = 1; j < a.members.size(); ++j) {
      const int b = BinOf(o.elevation_bins_deg, a.members[j].geo->el_rad);
      if (b >= 0) bin_cmc[b].push_back((cmc(a.members[j].geo) - cmc(a.members[j - 1].geo)) / std::sqrt(2.0));
    }
  for (size_t i = 0; i < nbins; ++i) st.by_elevation[i].cmc_diff_m = Summarise(bin_cmc[i]);

  // 6: Doppler residuals
  const bool with_truth = truth != nullptr;
  st.doppler_mode = with_truth ? "truth velocity, clock drift fitted" : "velocity and clock drift fitted";
  std::vector<double> dop;
  for (size_t k = 0; k < epochs.size(); ++k) {
    const EpochContext& c = ctx[k];
    if (!c.has_position) continue;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (with_truth && !(c.from_truth && truth->VelocityAt(c.t_true.SecondsSinceEpoch(), &v))) continue;
    std::vector<const SatGeo*> rows;
    for (const SatGeo& g : geo[k])
      if (g.m->sat.sys == sys && g.ok && g.el_rad >= mask && std::isfinite(g.m->doppler_hz) && g.m->doppler_hz != 0)
        rows.push_back(&g);
    auto y_of = [](const SatGeo* g) {
      return -g->m->wavelength_m * g->m->doppler_hz + kC * g->range.sat.clock_drift_sps;
    };
    if (with_truth) {
      if (rows.size() < 2) continue;
      std::vector<double> r;
      double mean = 0;
      for (const SatGeo* g : rows) {
        r.push_back(y_of(g) - g->range.RangeRate(v));
        mean += r.back();
      }
      mean /= static_cast<double>(r.size());
      for (double x : r) dop.push_back(x - mean);
    } else {
      if (rows.size() < 5) continue;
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
        y[i] = y_of(rows[i]) - a / kk;
      }
      const Eigen::VectorXd x = H.colPivHouseholderQr().solve(y);
      if (!x.allFinite()) continue;
      const Eigen::VectorXd e = y - H * x;
      for (int i = 0; i < e.size(); ++i) dop.push_back(e[i]);
    }
    ++st.doppler_epochs;
  }
  st.doppler_residual_mps = Summarise(dop);

  // 7: 1 s double differences
  st.dd_mode = with_truth ? "truth" : "post-fit";
  size_t dd_total = 0;
  // (reference, satellite) -> (epoch pair index, DD) in order, for the slow error
  std::map<std::pair<gnss::SatId, gnss::SatId>, std::vector<std::pair<size_t, double>>> by_pair;
  // the key of each DD of dd_values_m: weakest C/N0 (NaN if one is missing) and younger arc age
  std::vector<double> dd_cn0, dd_age, dd_half, dd_motion;
  // each satellite's phase arc at the epoch (arcs as in 2): its age in epochs, this one included,
  // and whether bit 1 is set
  struct ArcState {
    int age = 0;
    bool half = false;
  };
  std::map<gnss::SatId, ArcState> arc, arc_prev;
  auto update_arcs = [&](size_t k) {
    arc_prev.swap(arc);
    arc.clear();
    const bool gap = k > 0 && ctx[k].t_s - ctx[k - 1].t_s > max_gap_s;
    for (const SatGeo& g : geo[k]) {
      if (g.m->sat.sys != sys || !g.ok || g.el_rad < mask || !ValidPhase(*g.m)) continue;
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
  };
  if (!epochs.empty()) update_arcs(0);
  for (size_t k = 1; k < epochs.size(); ++k) {
    update_arcs(k);
    const EpochContext& A = ctx[k - 1];
    const EpochContext& B = ctx[k];
    if (B.t_s - A.t_s > max_gap_s || !A.has_position || !B.has_position) continue;
    if (with_truth && !(A.from_truth && B.from_truth)) continue;
    ++st.dd_pairs_considered;
    std::map<gnss::SatId, const SatGeo*> at_a;
    for (const SatGeo& g : geo[k - 1])
      if (g.m->sat.sys == sys && g.ok && g.el_rad >= mask && ValidPhase(*g.m)) at_a[g.m->sat] = &g;
    struct Pair {
      const SatGeo* a;
      const SatGeo* b;
    };
    std::vector<Pair> pairs;
    for (const SatGeo& g : geo[k]) {
      if (g.m->sat.sys != sys || !g.ok || g.el_rad < mask || !ValidPhase(*g.m) || g.m->lli) continue;
      auto it = at_a.find(g.m->sat);
      if (it != at_a.end()) pairs.push_back({it->second, &g});
    }
    if (pairs.size() < 2) continue;
    // the reference: highest elevation at a
    std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
      if (x.a->el_rad != y.a->el_rad) return x.a->el_rad > y.a->el_rad;
      return x.a->m->sat < y.a->m->sat;
    });
    auto single = [&](const Pair& p, const Eigen::Vector3d& rb, Eigen::Vector3d* u_b) {
      return SingleDifference(*p.a, *p.b, B, rb, o, u_b);
    };
    const size_t n = pairs.size() - 1;
    std::vector<double> dd(n);
    auto weakest = [](const Pair& p) {
      const double a = p.a->m->cn0_dbhz, b = p.b->m->cn0_dbhz;
      return std::isfinite(a) && a > 0.0 && std::isfinite(b) && b > 0.0 ? std::min(a, b) : kNaN;
    };
    if (with_truth) {
      const double ref = single(pairs[0], B.r, nullptr);
      for (size_t i = 0; i < n; ++i) {
        dd[i] = single(pairs[i + 1], B.r, nullptr) - ref;
        by_pair[{pairs[0].a->m->sat, pairs[i + 1].a->m->sat}].push_back({k, dd[i]});
      }
    } else {
      if (n < 4) continue;
      // fit the displacement a -> b to the DDs (Gauss-Newton, converges in 2-3 steps)
      Eigen::Vector3d dx = Eigen::Vector3d::Zero();
      bool ok = true;
      for (int it = 0; it < 4; ++it) {
        const Eigen::Vector3d rb = A.r + dx;
        Eigen::Vector3d u_ref, u;
        const double ref = single(pairs[0], rb, &u_ref);
        Eigen::MatrixXd H(n, 3);
        Eigen::VectorXd y(n);
        for (size_t i = 0; i < n; ++i) {
          y[i] = single(pairs[i + 1], rb, &u) - ref;
          // d(rho_i - rho_ref)/d rb = -(u_i - u_ref), so d y_i / d rb = u_i - u_ref
          H.row(i) = (u - u_ref).transpose();
          dd[i] = y[i];
        }
        const Eigen::Vector3d step = H.colPivHouseholderQr().solve(y);
        if (!step.allFinite()) {
          ok = false;
          break;
        }
        dx -= step;
        if (step.norm() < 1e-6) break;
      }
      if (!ok) continue;
      // residuals at the final displacement
      const Eigen::Vector3d rb = A.r + dx;
      const double ref = single(pairs[0], rb, nullptr);
      for (size_t i = 0; i < n; ++i) dd[i] = single(pairs[i + 1], rb, nullptr) - ref;
    }
    ++st.dd_pairs;
    dd_total += n;
    st.dd_values_m.insert(st.dd_values_m.end(), dd.begin(), dd.end());
    // the antenna's motion over the pair (truth mode): 0 standing, 1 straight, 2 and 3 turning, 4 unknown
    double motion_class = kNaN;
    if (with_truth) {
      const PairMotion& pm = motion[k];
      motion_class = !pm.moving               ? 0.0
                     : std::isnan(pm.turn_dps) ? 4.0
                     : pm.turn_dps < 2.0       ? 1.0
                     : pm.turn_dps < 10.0      ? 2.0
                                               : 3.0;
    }
    const double ref_cn0 = weakest(pairs[0]);
    const int ref_age = arc.at(pairs[0].b->m->sat).age;
    for (size_t i = 0; i < n; ++i) {
      const double c = weakest(pairs[i + 1]);
      dd_cn0.push_back(std::isnan(c) || std::isnan(ref_cn0) ? kNaN : std::min(c, ref_cn0));
      dd_age.push_back(double(std::min(ref_age, arc.at(pairs[i + 1].b->m->sat).age)));
      int half_class = 0;  // 0 not set, 1 set and unchanged, 2 changed
      for (const Pair* p : {&pairs[0], &pairs[i + 1]}) {
        const bool ha = p->a->raw_lli & gnss::kLliHalfCycle, hb = p->b->raw_lli & gnss::kLliHalfCycle;
        half_class = std::max(half_class, ha != hb ? 2 : (ha ? 1 : 0));
      }
      dd_half.push_back(double(half_class));
      dd_motion.push_back(dd_age.back() >= o.dd_settled_age_epochs ? motion_class : kNaN);
    }
  }
  auto binned = [&](const std::vector<double>& key, const std::vector<double>& edges) {
    std::vector<DdBin> bins(edges.size());
    std::vector<std::vector<double>> abs_dd(edges.size());
    for (size_t i = 0; i < edges.size(); ++i) {
      bins[i].lo = edges[i];
      bins[i].hi = i + 1 < edges.size() ? edges[i + 1] : std::numeric_limits<double>::infinity();
    }
    for (size_t j = 0; j < key.size(); ++j)
      if (!std::isnan(key[j])) abs_dd[EdgeBin(edges, key[j])].push_back(std::fabs(st.dd_values_m[j]));
    for (size_t i = 0; i < edges.size(); ++i) {
      bins[i].count = abs_dd[i].size();
      size_t over_i = 0;
      for (double x : abs_dd[i])
        if (x > o.dd_threshold_m) ++over_i;
      bins[i].share_over_threshold = bins[i].count ? double(over_i) / double(bins[i].count) : kNaN;
      bins[i].median_abs_m = Median(abs_dd[i]);
    }
    return bins;
  };
  st.dd_by_cn0 = binned(dd_cn0, o.dd_cn0_edges_dbhz);
  st.dd_by_age = binned(dd_age, o.dd_age_edges_epochs);
  if (have_raw) st.dd_by_half_cycle = binned(dd_half, {0.0, 1.0, 2.0});
  if (with_truth) st.dd_by_motion = binned(dd_motion, {0.0, 1.0, 2.0, 3.0, 4.0});
  st.arcs_started_half_cycle_share =
      have_raw && st.arcs_started ? double(st.arcs_started_half_cycle) / double(st.arcs_started) : kNaN;
  const size_t pending = st.half_cycle_cleared + st.half_cycle_kept;
  st.half_cycle_clear_rate = have_raw && pending ? double(st.half_cycle_cleared) / double(pending) : kNaN;
  st.dd_per_pair = st.dd_pairs ? double(dd_total) / double(st.dd_pairs) : kNaN;
  st.dd_m = Summarise(st.dd_values_m);
  size_t over = 0;
  for (double x : st.dd_values_m)
    if (std::fabs(x) > o.dd_threshold_m) ++over;
  st.dd_share_over_threshold = st.dd_values_m.empty() ? kNaN : double(over) / double(st.dd_values_m.size());
  {
    std::vector<double> abs_dd;
    double core_sq = 0.0;
    size_t gross = 0;
    for (double x : st.dd_values_m) {
      abs_dd.push_back(std::fabs(x));
      if (abs_dd.back() > o.dd_gross_m) ++gross; else core_sq += x * x;
    }
    const size_t n_dd = abs_dd.size();
    st.dd_share_gross = n_dd ? double(gross) / double(n_dd) : kNaN;
    st.dd_core_rms_m = n_dd > gross ? std::sqrt(core_sq / double(n_dd - gross)) : kNaN;
    std::sort(abs_dd.begin(), abs_dd.end());
    st.dd_p99_abs_m = n_dd ? Percentile(abs_dd, 99.0) : kNaN;
  }
  // slow error: over windows of consecutive epoch pairs under one reference, the sum of the
  // DDs (the change of the between-satellite difference) over the window's time span
  const size_t w = static_cast<size_t>(o.dd_slow_window);
  for (const auto& [key, v] : by_pair) {
    size_t start = 0;
    for (size_t i = 1; i <= v.size(); ++i) {
      const bool broken = i == v.size() || v[i].first != v[i - 1].first + 1;
      if (!broken && i - start < w) continue;
      if (i - start == w) {
        double sum = 0.0;
        for (size_t j = start; j < i; ++j) sum += v[j].second;
        const double span_s = ctx[v[i - 1].first].t_s - ctx[v[start].first - 1].t_s;
        if (span_s > 0.0) st.dd_slow_mps.push_back(sum / span_s);
      }
      start = i;
    }
  }
  st.dd_slow = Summarise(st.dd_slow_mps);

  // 8: across a one-epoch phase gap (truth mode): does the receiver keep the ambiguity?
  // Over k-2 -> k, the DDs of satellites with phase at k-2 and k, none at k-1 and no LLI bit 0
  // at k, against a reference with phase at all three and no LLI bit 0 at k-1 and k; the DDs
  // over the same span of satellites tracked so at all three epochs are the noise to compare with.
  if (with_truth) {
    std::vector<double> gap_dd, cont_dd;
    size_t whole_cycles = 0;
    // scored: with an ephemeris and a position, above the mask; else any phase at all (the middle
    // epoch: a phase there, scored or not, is no gap)
    auto phase_at = [&](size_t k, bool scored) {
      std::map<gnss::SatId, const SatGeo*> m;
      for (const SatGeo& g : geo[k])
        if (g.m->sat.sys == sys && (!scored || (g.ok && g.el_rad >= mask)) && ValidPhase(*g.m)) m[g.m->sat] = &g;
      return m;
    };
    for (size_t k = 2; k < epochs.size(); ++k) {
      const EpochContext& A = ctx[k - 2];
      const EpochContext& B = ctx[k];
      if (ctx[k - 1].t_s - A.t_s > max_gap_s || B.t_s - ctx[k - 1].t_s > max_gap_s) continue;
      if (!A.from_truth || !B.from_truth) continue;
      const auto pa = phase_at(k - 2, true), pm = phase_at(k - 1, false), pb = phase_at(k, true);
      const SatGeo* ref_a = nullptr;
      const SatGeo* ref_b = nullptr;
      std::vector<std::pair<const SatGeo*, const SatGeo*>> gap, cont;
      for (const auto& [sat, gb] : pb) {
        auto ia = pa.find(sat);
        if (ia == pa.end() || gb->m->lli) continue;
        auto im = pm.find(sat);
        if (im == pm.end()) {
          gap.push_back({ia->second, gb});
        } else if (!im->second->m->lli && im->second->ok && im->second->el_rad >= mask) {
          cont.push_back({ia->second, gb});
          if (!ref_a || ia->second->el_rad > ref_a->el_rad) {
            ref_a = ia->second;
            ref_b = gb;
          }
        }
      }
      if (!ref_a || gap.empty()) continue;
      const double ref = SingleDifference(*ref_a, *ref_b, B, B.r, o, nullptr);
      for (const auto& [ga, gb] : gap) {
        const double d = SingleDifference(*ga, *gb, B, B.r, o, nullptr) - ref;
        gap_dd.push_back(d);
        const double lambda = gb->m->wavelength_m;
        const double n = std::round(d / lambda);
        if (n != 0.0 && std::fabs(d - n * lambda) <= o.dd_threshold_m) ++whole_cycles;
      }
      for (const auto& [ca, cb] : cont)
        if (ca != ref_a) cont_dd.push_back(SingleDifference(*ca, *cb, B, B.r, o, nullptr) - ref);
    }
    auto over = [&](const std::vector<double>& v) {
      size_t n = 0;
      for (double x : v)
        if (std::fabs(x) > o.dd_threshold_m) ++n;
      return v.empty() ? kNaN : double(n) / double(v.size());
    };
    st.gap_dd_m = Summarise(gap_dd);
    st.gap_dd_share_over_threshold = over(gap_dd);
    st.gap_dd_whole_cycle_share = gap_dd.empty() ? kNaN : double(whole_cycles) / double(gap_dd.size());
    st.gap_cont_dd_m = Summarise(cont_dd);
    st.gap_cont_dd_share_over_threshold = over(cont_dd);

    // 9: tracking by motion
    st.tracking_by_motion.resize(2);
    std::vector<double> cn0_ss(2, 0.0);
    for (size_t k = 1; k < epochs.size(); ++k) {
      if (!motion[k].truth) continue;
      const int cls = motion[k].moving ? 1 : 0;
      SystemStats::MotionTracking& mt = st.tracking_by_motion[cls];
      std::map<gnss::SatId, const SatGeo*> before;
      for (const SatGeo& g : geo[k - 1])
        if (g.m->sat.sys == sys && g.ok && g.el_rad >= mask) before[g.m->sat] = &g;
      for (const SatGeo& g : geo[k]) {
        if (g.m->sat.sys != sys || !g.ok || g.el_rad < mask) continue;
        ++mt.sat_epochs;
        auto it = before.find(g.m->sat);
        const SatGeo* b = it == before.end() ? nullptr : it->second;
        if (ValidPhase(*g.m)) {
          ++mt.phase_sat_epochs;
          if (!b || !ValidPhase(*b->m) || g.m->lli) ++mt.arc_starts;
        }
        const double c1 = g.m->cn0_dbhz, c0 = b ? b->m->cn0_dbhz : kNaN;
        if (std::isfinite(c0) && c0 > 0.0 && std::isfinite(c1) && c1 > 0.0) {
          cn0_ss[cls] += (c1 - c0) * (c1 - c0);
          ++mt.cn0_pairs;
        }
      }
    }
    for (int c = 0; c < 2; ++c) {
      SystemStats::MotionTracking& mt = st.tracking_by_motion[c];
      mt.phase_share = mt.sat_epochs ? double(mt.phase_sat_epochs) / double(mt.sat_epochs) : kNaN;
      mt.arc_start_rate = mt.phase_sat_epochs ? double(mt.arc_starts) / double(mt.phase_sat_epochs) : kNaN;
      mt.cn0_change_rms_db = mt.cn0_pairs ? std::sqrt(cn0_ss[c] / double(mt.cn0_pairs)) : kNaN;
    }
  }
  return st;
}

}  // namespace

GnssStats ComputeGnssStats(const std::vector<est::EpochMeasurements>& epochs, const gnss::NavData& nav,
                           const TruthSource* truth, const GnssStatsOptions& options, const RawLli* raw_lli) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("gnss-stats options: " + why);
  if (raw_lli && raw_lli->size() != epochs.size())
    throw InputError("gnss-stats: the raw LLI flags are not parallel to the epochs");
  for (size_t k = 1; k < epochs.size(); ++k)
    if (!(epochs[k].t_rx > epochs[k - 1].t_rx))
      throw InputError("gnss-stats: epoch " + std::to_string(k + 1) + " (" + epochs[k].t_rx.ToString() +
                       "): epoch times must increase");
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

  // receiver position and clock per epoch: the truth where it covers, else SPP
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
        ++out.epochs_with_truth;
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
      ++out.epochs_with_spp;
      last = c.r;
      have_last = true;
    }
  }
  // epochs without a position take the nearest one (for the elevations only)
  {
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
  for (const auto& c : ctx)
    if (c.has_position) ++out.epochs_with_position;

  // geometry of every scored satellite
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

  const std::vector<PairMotion> motion = truth ? TruthPairMotion(ctx, max_gap_s) : std::vector<PairMotion>(ctx.size());
  for (gnss::System s : options.systems)
    out.systems.push_back(ScoreSystem(s, epochs, ctx, geo, truth, motion, options, max_gap_s, raw_lli != nullptr));

  // the route from the truth: speed and turn rate over consecutive epoch pairs
  if (truth) {
    TruthMotion& tm = out.truth_motion;
    std::vector<double> speeds, turns;
    size_t standing = 0;
    for (const PairMotion& pm : motion) {
      if (!pm.truth) continue;
      ++tm.pairs;
      if (!pm.moving) {
        ++standing;
        continue;
      }
      speeds.push_back(pm.speed_mps);
      if (!std::isnan(pm.turn_dps)) turns.push_back(pm.turn_dps);
    }
    tm.standing_share = tm.pairs ? double(standing) / double(tm.pairs) : kNaN;
    size_t over10 = 0, over20 = 0;
    for (double x : turns) {
      over10 += x >= 10.0 ? 1 : 0;
      over20 += x >= 20.0 ? 1 : 0;
    }
    tm.turn_over_10_share = turns.empty() ? kNaN : double(over10) / double(turns.size());
    tm.turn_over_20_share = turns.empty() ? kNaN : double(over20) / double(turns.size());
    tm.speed_mps = Summarise(std::move(speeds));
    tm.turn_dps = Summarise(std::move(turns));
  }

  // notes
  if (truth) {
    out.notes.push_back("receiver positions from the truth (" + truth->description() + ") where it covers the epoch (" +
                        std::to_string(out.epochs_with_truth) + " of " + std::to_string(out.epochs) +
                        " epochs), else SPP; the Doppler and DD figures use the truth epochs only");
  } else {
    out.notes.push_back(
        "no truth: positions from SPP; the DD residual is POST-FIT (a displacement fitted per epoch pair to the DDs "
        "themselves, >= 4 DDs), so smaller than against a truth; Doppler residuals after fitting velocity and drift");
  }
  if (!raw_lli) out.notes.push_back("raw LLI flags not given: the half-cycle rate is unknown");
  for (const auto& st : out.systems) {
    if (st.sat_epochs_total == 0)
      out.notes.push_back(std::string(SystemName(st.system)) + ": no observations in the log");
    else if (st.sat_epochs_no_geometry == st.sat_epochs_total)
      out.notes.push_back(std::string(SystemName(st.system)) +
                          ": no satellite has an ephemeris (or no position): nothing scored; give its navigation file");
  }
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

std::string SysKey(gnss::System s) { return std::string(1, static_cast<char>(s)); }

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

// ---------------------------------------------------------------- the command

}  // namespace gvo::tools
