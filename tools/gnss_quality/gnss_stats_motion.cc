#include "tools/gnss_quality/gnss_stats_motion.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "tools/eval/distribution.h"

namespace gvo::tools::gnss_stats_internal {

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

TruthMotion SummariseRoute(const std::vector<PairMotion>& motion) {
  TruthMotion tm;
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
  return tm;
}

void ScoreTrackingByMotion(const SystemScope& s, SystemStats* st) {
  st->tracking_by_motion.resize(2);
  std::vector<double> cn0_ss(2, 0.0);
  for (size_t k = 1; k < s.epochs.size(); ++k) {
    if (!s.motion[k].truth) continue;
    const int cls = s.motion[k].moving ? 1 : 0;
    SystemStats::MotionTracking& mt = st->tracking_by_motion[cls];
    std::map<gnss::SatId, const SatGeo*> before;
    for (const SatGeo& g : s.geo[k - 1])
      if (g.m->sat.sys == s.sys && g.ok && g.el_rad >= s.mask) before[g.m->sat] = &g;
    for (const SatGeo& g : s.geo[k]) {
      if (g.m->sat.sys != s.sys || !g.ok || g.el_rad < s.mask) continue;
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
    SystemStats::MotionTracking& mt = st->tracking_by_motion[c];
    mt.phase_share = mt.sat_epochs ? double(mt.phase_sat_epochs) / double(mt.sat_epochs) : kNaN;
    mt.arc_start_rate = mt.phase_sat_epochs ? double(mt.arc_starts) / double(mt.phase_sat_epochs) : kNaN;
    mt.cn0_change_rms_db = mt.cn0_pairs ? std::sqrt(cn0_ss[c] / double(mt.cn0_pairs)) : kNaN;
  }
}

}  // namespace gvo::tools::gnss_stats_internal
