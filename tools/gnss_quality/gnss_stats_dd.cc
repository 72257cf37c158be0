#include "tools/gnss_quality/gnss_stats_dd.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "sensors/common/statistics.h"
#include "tools/eval/distribution.h"

namespace gvo::tools::gnss_stats_internal {

namespace {

using est::tdcp::Observable;

// One satellite over an epoch pair, with its time-differenced phase (the TDCP estimator's
// observable: est::tdcp::ObservableBuilder).
struct Pair {
  const SatGeo* a;
  const SatGeo* b;
  Observable obs;
};

// Its single difference with the receiver at r_a and r_b: the receiver clock change and the errors.
double Single(const Pair& p, const Eigen::Vector3d& r_a, const Eigen::Vector3d& r_b) {
  return est::tdcp::GeometryFreeResidual(p.obs, r_a, r_b);
}

// The observables from epoch ka to kb of the candidate satellites (a phase at both, no LLI
// bit 0 at kb) that the builder accepts (the mask at both epochs, a current ephemeris), the
// reference first (est::tdcp::ReferenceOf: the highest elevation at kb), the others in
// kb's order.
std::vector<Pair> FormPairs(const SystemScope& s, size_t ka, size_t kb,
                            const std::vector<std::pair<const SatGeo*, const SatGeo*>>& candidates) {
  const EpochContext& A = s.ctx[ka];
  const EpochContext& B = s.ctx[kb];
  const est::tdcp::ObservableBuilder builder(A.t_true, B.t_true, A.r, B.r, s.phase_model, s.iono);
  std::vector<Pair> formed;
  for (const auto& [ga, gb] : candidates) {
    Pair p{ga, gb, {}};
    if (builder.Form(ga->phase, gb->phase, &p.obs)) formed.push_back(p);
  }
  if (formed.size() < 2) return formed;
  std::vector<const Observable*> list;
  for (const Pair& p : formed) list.push_back(&p.obs);
  const size_t ref = est::tdcp::ReferenceOf(list);
  std::vector<Pair> pairs{formed[ref]};
  for (size_t i = 0; i < formed.size(); ++i)
    if (i != ref) pairs.push_back(formed[i]);
  return pairs;
}

// The weakest C/N0 of a satellite's two phases (NaN if one is missing).
double Weakest(const Pair& p) {
  const double a = p.a->m->cn0_dbhz, b = p.b->m->cn0_dbhz;
  return std::isfinite(a) && a > 0.0 && std::isfinite(b) && b > 0.0 ? std::min(a, b) : kNaN;
}

// (reference, satellite) -> (epoch pair index, DD) in order, for the slow error
using DdSeries = std::map<std::pair<gnss::SatId, gnss::SatId>, std::vector<std::pair<size_t, double>>>;

// What the DD passes give beside dd_values_m: the key of each DD (weakest C/N0, NaN if one is
// missing; younger arc age; half-cycle class; motion class of the settled DDs, else NaN).
struct DdKeys {
  std::vector<double> cn0, age, half, motion;
  DdSeries by_pair;  // truth mode
  size_t total = 0;  // DDs
};

// The satellites of the pair k-1 -> k, the reference first.
std::vector<Pair> PairsOfEpoch(const SystemScope& s, size_t k) {
  std::map<gnss::SatId, const SatGeo*> at_a;
  for (const SatGeo& g : s.geo[k - 1])
    if (g.m->sat.sys == s.sys && g.ok && ValidPhase(*g.m)) at_a[g.m->sat] = &g;
  std::vector<std::pair<const SatGeo*, const SatGeo*>> candidates;
  for (const SatGeo& g : s.geo[k]) {
    if (g.m->sat.sys != s.sys || !g.ok || !ValidPhase(*g.m) || g.m->lli) continue;
    auto it = at_a.find(g.m->sat);
    if (it != at_a.end()) candidates.push_back({it->second, &g});
  }
  return FormPairs(s, k - 1, k, candidates);
}

// With a truth: the DDs with the receiver at the truth at b, each also kept in by_pair.
void TruthDds(const SystemScope& s, size_t k, const std::vector<Pair>& pairs, DdSeries* by_pair,
              std::vector<double>* out) {
  const EpochContext& A = s.ctx[k - 1];
  const EpochContext& B = s.ctx[k];
  std::vector<double>& dd = *out;
  const size_t n = pairs.size() - 1;
  const double ref = Single(pairs[0], A.r, B.r);
  for (size_t i = 0; i < n; ++i) {
    dd[i] = Single(pairs[i + 1], A.r, B.r) - ref;
    (*by_pair)[{pairs[0].a->m->sat, pairs[i + 1].a->m->sat}].push_back({k, dd[i]});
  }
}

// Without a truth: the DDs after fitting the displacement a -> b to them. False with fewer than
// 4 DDs or a failed fit.
bool PostFitDds(const SystemScope& s, size_t k, const std::vector<Pair>& pairs, std::vector<double>* out) {
  const EpochContext& A = s.ctx[k - 1];
  std::vector<double>& dd = *out;
  const size_t n = pairs.size() - 1;
  if (n < 4) return false;
  // fit the antenna at b to the DDs (Gauss-Newton from the position at a; 2-3 steps)
  Eigen::Vector3d rb = A.r;
  for (int it = 0; it < 4; ++it) {
    const double ref = Single(pairs[0], A.r, rb);
    const Eigen::Vector3d u_ref = (pairs[0].obs.s_b - rb).normalized();
    Eigen::MatrixXd H(n, 3);
    Eigen::VectorXd y(n);
    for (size_t i = 0; i < n; ++i) {
      y[i] = Single(pairs[i + 1], A.r, rb) - ref;
      // d(-rho_i + rho_ref)/d rb = u_i - u_ref (u: the unit vector from the receiver to the satellite)
      H.row(i) = ((pairs[i + 1].obs.s_b - rb).normalized() - u_ref).transpose();
    }
    const Eigen::Vector3d step = H.colPivHouseholderQr().solve(y);
    if (!step.allFinite()) return false;
    rb -= step;
    if (step.norm() < 1e-6) break;
  }
  // residuals at the final position
  const double ref = Single(pairs[0], A.r, rb);
  for (size_t i = 0; i < n; ++i) dd[i] = Single(pairs[i + 1], A.r, rb) - ref;
  return true;
}

// The keys of the DDs of one epoch pair.
void AppendDdKeys(const SystemScope& s, size_t k, const std::vector<Pair>& pairs,
                  const std::map<gnss::SatId, ArcState>& arc, DdKeys* keys) {
  const size_t n = pairs.size() - 1;
  // the antenna's motion over the pair (truth mode): 0 standing, 1 straight, 2 and 3 turning, 4 unknown
  double motion_class = kNaN;
  if (s.truth != nullptr) {
    const PairMotion& pm = s.motion[k];
    motion_class = !pm.moving               ? 0.0
                   : std::isnan(pm.turn_dps) ? 4.0
                   : pm.turn_dps < 2.0       ? 1.0
                   : pm.turn_dps < 10.0      ? 2.0
                                             : 3.0;
  }
  const double ref_cn0 = Weakest(pairs[0]);
  const int ref_age = arc.at(pairs[0].b->m->sat).age;
  for (size_t i = 0; i < n; ++i) {
    const double c = Weakest(pairs[i + 1]);
    keys->cn0.push_back(std::isnan(c) || std::isnan(ref_cn0) ? kNaN : std::min(c, ref_cn0));
    keys->age.push_back(double(std::min(ref_age, arc.at(pairs[i + 1].b->m->sat).age)));
    int half_class = 0;  // 0 not set, 1 set and unchanged, 2 changed
    for (const Pair* p : {&pairs[0], &pairs[i + 1]}) {
      const bool ha = p->a->raw_lli & gnss::kLliHalfCycle, hb = p->b->raw_lli & gnss::kLliHalfCycle;
      half_class = std::max(half_class, ha != hb ? 2 : (ha ? 1 : 0));
    }
    keys->half.push_back(double(half_class));
    keys->motion.push_back(keys->age.back() >= s.o.dd_settled_age_epochs ? motion_class : kNaN);
  }
}

// The 1 s DDs of every consecutive epoch pair with positions (truth mode: the truth at both)
// into dd_values_m, with their keys.
DdKeys DoubleDifferencePasses(const SystemScope& s, const ArcStates& arcs, SystemStats* st) {
  DdKeys keys;
  const bool with_truth = s.truth != nullptr;
  for (size_t k = 1; k < s.epochs.size(); ++k) {
    const EpochContext& A = s.ctx[k - 1];
    const EpochContext& B = s.ctx[k];
    if (B.t_s - A.t_s > s.max_gap_s || !A.has_position || !B.has_position) continue;
    if (with_truth && !(A.from_truth && B.from_truth)) continue;
    ++st->dd_pairs_considered;
    const std::vector<Pair> pairs = PairsOfEpoch(s, k);
    if (pairs.size() < 2) continue;
    const size_t n = pairs.size() - 1;
    std::vector<double> dd(n);
    if (with_truth) {
      TruthDds(s, k, pairs, &keys.by_pair, &dd);
    } else if (!PostFitDds(s, k, pairs, &dd)) {
      continue;
    }
    ++st->dd_pairs;
    keys.total += n;
    st->dd_values_m.insert(st->dd_values_m.end(), dd.begin(), dd.end());
    AppendDdKeys(s, k, pairs, arcs[k], &keys);
  }
  return keys;
}

// The DDs binned by key (NaN keys left out) among increasing lower edges.
std::vector<DdBin> Binned(const std::vector<double>& key, const std::vector<double>& edges,
                          const std::vector<double>& dd_values_m, double threshold_m) {
  std::vector<DdBin> bins(edges.size());
  std::vector<std::vector<double>> abs_dd(edges.size());
  for (size_t i = 0; i < edges.size(); ++i) {
    bins[i].lo = edges[i];
    bins[i].hi = i + 1 < edges.size() ? edges[i + 1] : std::numeric_limits<double>::infinity();
  }
  for (size_t j = 0; j < key.size(); ++j)
    if (!std::isnan(key[j])) abs_dd[EdgeBin(edges, key[j])].push_back(std::fabs(dd_values_m[j]));
  for (size_t i = 0; i < edges.size(); ++i) {
    bins[i].count = abs_dd[i].size();
    size_t over_i = 0;
    for (double x : abs_dd[i])
      if (x > threshold_m) ++over_i;
    bins[i].share_over_threshold = bins[i].count ? double(over_i) / double(bins[i].count) : kNaN;
    bins[i].median_abs_m = Median(abs_dd[i]);
  }
  return bins;
}

// The bins, the summary, the share over the threshold and the gross DDs.
void SummariseDds(const SystemScope& s, const DdKeys& keys, SystemStats* out) {
  SystemStats& st = *out;
  const GnssStatsOptions& o = s.o;
  st.dd_by_cn0 = Binned(keys.cn0, o.dd_cn0_edges_dbhz, st.dd_values_m, o.dd_threshold_m);
  st.dd_by_age = Binned(keys.age, o.dd_age_edges_epochs, st.dd_values_m, o.dd_threshold_m);
  if (s.have_raw) st.dd_by_half_cycle = Binned(keys.half, {0.0, 1.0, 2.0}, st.dd_values_m, o.dd_threshold_m);
  if (s.truth != nullptr)
    st.dd_by_motion = Binned(keys.motion, {0.0, 1.0, 2.0, 3.0, 4.0}, st.dd_values_m, o.dd_threshold_m);
  st.dd_per_pair = st.dd_pairs ? double(keys.total) / double(st.dd_pairs) : kNaN;
  st.dd_m = Summarise(st.dd_values_m);
  size_t over = 0;
  for (double x : st.dd_values_m)
    if (std::fabs(x) > o.dd_threshold_m) ++over;
  st.dd_share_over_threshold = st.dd_values_m.empty() ? kNaN : double(over) / double(st.dd_values_m.size());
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
  st.dd_p99_abs_m = n_dd ? QuantileSorted(abs_dd, 0.99) : kNaN;
}

// slow error: over windows of consecutive epoch pairs under one reference, the sum of the
// DDs (the change of the between-satellite difference) over the window's time span
void ScoreSlowError(const SystemScope& s, const DdSeries& by_pair, SystemStats* st) {
  const size_t w = static_cast<size_t>(s.o.dd_slow_window);
  for (const auto& [key, v] : by_pair) {
    size_t start = 0;
    for (size_t i = 1; i <= v.size(); ++i) {
      const bool broken = i == v.size() || v[i].first != v[i - 1].first + 1;
      if (!broken && i - start < w) continue;
      if (i - start == w) {
        double sum = 0.0;
        for (size_t j = start; j < i; ++j) sum += v[j].second;
        const double span_s = s.ctx[v[i - 1].first].t_s - s.ctx[v[start].first - 1].t_s;
        if (span_s > 0.0) st->dd_slow_mps.push_back(sum / span_s);
      }
      start = i;
    }
  }
  st->dd_slow = Summarise(st->dd_slow_mps);
}

// The satellites with a valid phase at epoch k. scored: with an ephemeris and a position, above
// the mask; else any phase at all (the middle epoch: a phase there, scored or not, is no gap)
std::map<gnss::SatId, const SatGeo*> PhaseAt(const SystemScope& s, size_t k, bool scored) {
  std::map<gnss::SatId, const SatGeo*> m;
  for (const SatGeo& g : s.geo[k])
    if (g.m->sat.sys == s.sys && (!scored || (g.ok && g.el_rad >= s.mask)) && ValidPhase(*g.m)) m[g.m->sat] = &g;
  return m;
}

double ShareOver(const std::vector<double>& v, double threshold_m) {
  size_t n = 0;
  for (double x : v)
    if (std::fabs(x) > threshold_m) ++n;
  return v.empty() ? kNaN : double(n) / double(v.size());
}

}  // namespace

void ScoreDoubleDifferences(const SystemScope& s, const ArcStates& arcs, SystemStats* st) {
  st->dd_mode = s.truth != nullptr ? "truth" : "post-fit";
  const DdKeys keys = DoubleDifferencePasses(s, arcs, st);
  SummariseDds(s, keys, st);
  ScoreSlowError(s, keys.by_pair, st);
}

// Over k-2 -> k, the DDs of satellites with phase at k-2 and k, none at k-1 and no LLI bit 0
// at k, against a reference with phase at all three and no LLI bit 0 at k-1 and k; the DDs
// over the same span of satellites tracked so at all three epochs are the noise to compare with.
void ScoreAcrossPhaseGap(const SystemScope& s, SystemStats* st) {
  const GnssStatsOptions& o = s.o;
  std::vector<double> gap_dd, cont_dd;
  size_t whole_cycles = 0;
  for (size_t k = 2; k < s.epochs.size(); ++k) {
    const EpochContext& A = s.ctx[k - 2];
    const EpochContext& B = s.ctx[k];
    if (s.ctx[k - 1].t_s - A.t_s > s.max_gap_s || B.t_s - s.ctx[k - 1].t_s > s.max_gap_s) continue;
    if (!A.from_truth || !B.from_truth) continue;
    const auto pa = PhaseAt(s, k - 2, true), pm = PhaseAt(s, k - 1, false), pb = PhaseAt(s, k, true);
    std::vector<std::pair<const SatGeo*, const SatGeo*>> gap, cont;
    for (const auto& [sat, gb] : pb) {
      auto ia = pa.find(sat);
      if (ia == pa.end() || gb->m->lli) continue;
      auto im = pm.find(sat);
      if (im == pm.end())
        gap.push_back({ia->second, gb});
      else if (!im->second->m->lli && im->second->ok && im->second->el_rad >= s.mask)
        cont.push_back({ia->second, gb});
    }
    if (gap.empty()) continue;
    // the reference among the satellites tracked throughout (the reference rule over k-2 -> k)
    const std::vector<Pair> through = FormPairs(s, k - 2, k, cont);
    if (through.empty()) continue;
    const double ref = Single(through[0], A.r, B.r);
    for (const Pair& p : FormPairs(s, k - 2, k, gap)) {
      const double d = Single(p, A.r, B.r) - ref;
      gap_dd.push_back(d);
      const double lambda = p.b->m->wavelength_m;
      const double n = std::round(d / lambda);
      if (n != 0.0 && std::fabs(d - n * lambda) <= o.dd_threshold_m) ++whole_cycles;
    }
    for (size_t i = 1; i < through.size(); ++i) cont_dd.push_back(Single(through[i], A.r, B.r) - ref);
  }
  st->gap_dd_m = Summarise(gap_dd);
  st->gap_dd_share_over_threshold = ShareOver(gap_dd, o.dd_threshold_m);
  st->gap_dd_whole_cycle_share = gap_dd.empty() ? kNaN : double(whole_cycles) / double(gap_dd.size());
  st->gap_cont_dd_m = Summarise(cont_dd);
  st->gap_cont_dd_share_over_threshold = ShareOver(cont_dd, o.dd_threshold_m);
}

}  // namespace gvo::tools::gnss_stats_internal
