#include "tools/gnss_quality/gnss_stats_json.h"

#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/gnss_quality/gnss_stats_internal.h"

namespace gvo::tools {

namespace {

using gnss_stats_internal::kNaN;
using gnss_stats_internal::SysKey;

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

nlohmann::json OptionsJson(const GnssStatsOptions& o) {
  std::vector<std::string> sys;
  for (auto x : o.systems) sys.push_back(SysKey(x));
  return {{"systems", sys},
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
          {"ionosphere", o.ionosphere},
          {"elevation_bins_deg", o.elevation_bins_deg}};
}

nlohmann::json TruthMotionJson(const TruthMotion& tm) {
  return {{"epoch_pairs", tm.pairs},
          {"standing_share", Num(tm.standing_share)},
          {"speed_mps", DistJson(tm.speed_mps)},
          {"turn_dps", DistJson(tm.turn_dps)},
          {"turn_over_10_dps_share", Num(tm.turn_over_10_share)},
          {"turn_over_20_dps_share", Num(tm.turn_over_20_share)}};
}

nlohmann::json LliJson(const SystemStats& st) {
  return {{"slip_bit0", st.lli_slip},
          {"slip_rate", Num(st.lli_slip_rate)},
          {"half_cycle_known", st.half_cycle_known},
          {"half_cycle_bit1", st.half_cycle_known ? nlohmann::json(st.lli_half_cycle) : nlohmann::json(nullptr)},
          {"half_cycle_rate", Num(st.lli_half_cycle_rate)},
          {"arcs_started", st.arcs_started},
          {"arcs_started_half_cycle_share", Num(st.arcs_started_half_cycle_share)},
          {"half_cycle_cleared", st.half_cycle_cleared},
          {"half_cycle_kept", st.half_cycle_kept},
          {"half_cycle_clear_rate", Num(st.half_cycle_clear_rate)}};
}

nlohmann::json ElevationBinsJson(const SystemStats& st) {
  nlohmann::json bins = nlohmann::json::array();
  for (const auto& b : st.by_elevation)
    bins.push_back({{"lo_deg", b.lo_deg},
                    {"hi_deg", b.hi_deg},
                    {"sat_epochs", b.sat_epochs},
                    {"phase_sat_epochs", b.phase_sat_epochs},
                    {"phase_availability", Num(b.sat_epochs ? double(b.phase_sat_epochs) / double(b.sat_epochs) : kNaN)},
                    {"cn0_median_dbhz", Num(b.cn0_median_dbhz)},
                    {"cmc_diff_m", DistJson(b.cmc_diff_m)}});
  return bins;
}

nlohmann::json Cn0BinsJson(const SystemStats& st) {
  nlohmann::json cbins = nlohmann::json::array();
  for (const auto& b : st.by_cn0)
    cbins.push_back({{"lo_dbhz", b.lo},
                     {"hi_dbhz", Num(b.hi)},
                     {"sat_epochs", b.sat_epochs},
                     {"phase_sat_epochs", b.phase_sat_epochs},
                     {"phase_availability",
                      Num(b.sat_epochs ? double(b.phase_sat_epochs) / double(b.sat_epochs) : kNaN)}});
  return cbins;
}

nlohmann::json Cn0ChangeJson(const SystemStats& st) {
  nlohmann::json ch = nlohmann::json::array();
  for (const auto& c : st.cn0_change) ch.push_back({{"lag_s", c.lag_s}, {"pairs", c.pairs}, {"rms_db", Num(c.rms_db)}});
  return ch;
}

nlohmann::json DdJson(const SystemStats& st, const GnssStatsOptions& o) {
  return {{"mode", st.dd_mode},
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
          {"settled_age_epochs", o.dd_settled_age_epochs},
          {"slow_window_epochs", o.dd_slow_window},
          {"slow_rate_mps", DistJson(st.dd_slow)}};
}

nlohmann::json TrackingByMotionJson(const SystemStats& st) {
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
  return tm;
}

nlohmann::json AcrossPhaseGapJson(const SystemStats& st) {
  return {{"residual_m", DistJson(st.gap_dd_m)},
          {"share_over_threshold", Num(st.gap_dd_share_over_threshold)},
          {"whole_cycle_share", Num(st.gap_dd_whole_cycle_share)},
          {"continuous_residual_m", DistJson(st.gap_cont_dd_m)},
          {"continuous_share_over_threshold", Num(st.gap_cont_dd_share_over_threshold)}};
}

nlohmann::json SystemJson(const SystemStats& st, const GnssStatsOptions& o) {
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
  y["lli"] = LliJson(st);
  y["cn0_dbhz"] = DistJson(st.cn0);
  y["cmc_diff_m"] = DistJson(st.cmc_diff_m);
  y["cmc_arc_mean_removed_m"] = DistJson(st.cmc_arc_m);
  y["by_elevation"] = ElevationBinsJson(st);
  y["by_cn0"] = Cn0BinsJson(st);
  y["cn0_change"] = Cn0ChangeJson(st);
  y["doppler"] = {{"mode", st.doppler_mode},
                  {"epochs", st.doppler_epochs},
                  {"residual_mps", DistJson(st.doppler_residual_mps)}};
  y["dd"] = DdJson(st, o);
  y["tracking_by_motion"] = TrackingByMotionJson(st);
  y["across_phase_gap"] = AcrossPhaseGapJson(st);
  return y;
}

}  // namespace

std::string GnssStatsJson(const GnssStats& s, const GnssStatsInputs& in) {
  nlohmann::json j;
  j["tool"] = "gvo gnss-stats";
  j["inputs"] = {{"obs", in.obs}, {"nav", in.nav}, {"truth", in.truth.empty() ? nlohmann::json(nullptr) : nlohmann::json(in.truth)}};
  if (in.lever_arm_given) j["inputs"]["lever_arm_r_rv_inv_m"] = {in.lever_arm.x(), in.lever_arm.y(), in.lever_arm.z()};
  j["options"] = OptionsJson(s.options);
  j["epochs"] = s.epochs;
  j["median_interval_s"] = Num(s.median_interval_s);
  j["has_truth"] = s.has_truth;
  j["truth"] = s.truth_description;
  j["epochs_with_truth"] = s.epochs_with_truth;
  j["epochs_with_spp"] = s.epochs_with_spp;
  j["epochs_with_position"] = s.epochs_with_position;
  if (s.has_truth) j["truth_motion"] = TruthMotionJson(s.truth_motion);
  for (const auto& st : s.systems) j["systems"][SysKey(st.system)] = SystemJson(st, s.options);
  j["notes"] = s.notes;
  return j.dump(2) + "\n";
}

}  // namespace gvo::tools
