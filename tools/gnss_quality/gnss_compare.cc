#include "tools/gnss_quality/gnss_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/side_by_side.h"

namespace gvo::tools {

namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double At(const json& j, const std::string& path) { return JsonNumberAt(j, path); }

// One statistic: its name, unit, scale to the unit, and where it is (in the system's object, or
// at the top level for the route).
struct Stat {
  const char* name;
  const char* unit;
  double scale;
  std::function<double(const json& sys, const json& top)> get;
};

std::function<double(const json&, const json&)> Sys(const std::string& path) {
  return [path](const json& sys, const json&) { return At(sys, path); };
}
std::function<double(const json&, const json&)> Top(const std::string& path) {
  return [path](const json&, const json& top) { return At(top, path); };
}

const std::vector<Stat>& Stats() {
  static const std::vector<Stat> k = {
      {"phase present", "%", 100.0, Sys("phase_availability")},
      {"satellites per epoch", "", 1.0, Sys("satellites_per_epoch")},
      {"mean phase arc", "epochs", 1.0, Sys("arcs.mean")},
      {"mean phase arc, split at any LLI bit", "epochs", 1.0, Sys("arcs_split_at_any_lli.mean")},
      {"arcs begun by LLI bit 0 right after a phase", "%", 100.0,
       [](const json& s, const json&) {
         const double n = At(s, "arcs.count");
         return n > 0 ? At(s, "arcs.breaks.lli") / n : kNaN;
       }},
      {"C/N0 median", "dB-Hz", 1.0, Sys("cn0_dbhz.median")},
      {"C/N0 p10", "dB-Hz", 1.0, Sys("cn0_dbhz.p10")},
      {"C/N0 change over 1 s (RMS)", "dB", 1.0, Sys("cn0_change.0.rms_db")},
      {"C/N0 change over 3 s", "dB", 1.0, Sys("cn0_change.1.rms_db")},
      {"C/N0 change over 10 s", "dB", 1.0, Sys("cn0_change.2.rms_db")},
      {"C/N0 change over 30 s", "dB", 1.0, Sys("cn0_change.3.rms_db")},
      {"standing: phase present", "%", 100.0, Sys("tracking_by_motion.0.phase_share")},
      {"standing: arc starts per phase epoch", "%", 100.0, Sys("tracking_by_motion.0.arc_start_rate")},
      {"standing: C/N0 change per epoch", "dB", 1.0, Sys("tracking_by_motion.0.cn0_change_1_epoch_rms_db")},
      {"moving: phase present", "%", 100.0, Sys("tracking_by_motion.1.phase_share")},
      {"moving: arc starts per phase epoch", "%", 100.0, Sys("tracking_by_motion.1.arc_start_rate")},
      {"moving: C/N0 change per epoch", "dB", 1.0, Sys("tracking_by_motion.1.cn0_change_1_epoch_rms_db")},
      {"LLI bit 0", "%", 100.0, Sys("lli.slip_rate")},
      {"LLI bit 1 (half cycle)", "%", 100.0, Sys("lli.half_cycle_rate")},
      {"arcs beginning with bit 1", "%", 100.0, Sys("lli.arcs_started_half_cycle_share")},
      {"bit 1 clear rate per epoch", "", 1.0, Sys("lli.half_cycle_clear_rate")},
      {"CMC first difference RMS", "m", 1.0, Sys("cmc_diff_m.rms")},
      {"Doppler residual median abs", "m/s", 1.0, Sys("doppler.residual_mps.median_abs")},
      {"DD RMS", "mm", 1000.0, Sys("dd.residual_m.rms")},
      {"DD median abs", "mm", 1000.0, Sys("dd.residual_m.median_abs")},
      {"DD share over the threshold (5 cm)", "%", 100.0, Sys("dd.share_over_threshold")},
      {"DD share over the gross threshold (0.5 m)", "%", 100.0, Sys("dd.share_over_gross")},
      {"DD RMS below the gross threshold", "mm", 1000.0, Sys("dd.core_rms_m")},
      {"DD p99 abs", "mm", 1000.0, Sys("dd.p99_abs_m")},
      {"DDs per epoch pair", "", 1.0, Sys("dd.dd_per_epoch_pair")},
      {"DDs across a one-epoch gap over the threshold", "%", 100.0, Sys("across_phase_gap.share_over_threshold")},
      {"route: standing", "%", 100.0, Top("truth_motion.standing_share")},
      {"route: speed while moving, median", "m/s", 1.0, Top("truth_motion.speed_mps.median")},
      {"route: turn rate, median", "deg/s", 1.0, Top("truth_motion.turn_dps.median")},
      {"route: turning at 10 deg/s or more", "%", 100.0, Top("truth_motion.turn_over_10_dps_share")},
      {"route: turning at 20 deg/s or more", "%", 100.0, Top("truth_motion.turn_over_20_dps_share")},
  };
  return k;
}

struct BinTable {
  const char* name;
  const char* key;  // under dd
};
const BinTable kBinTables[] = {{"settled DDs by motion", "settled_by_motion"},
                               {"DDs by the younger arc's age", "by_arc_age_epochs"},
                               {"DDs by the weakest C/N0", "by_weakest_cn0_dbhz"},
                               {"DDs by the half-cycle bit", "by_half_cycle_flag"}};

std::string BinLabel(const std::string& key, const json& b) {
  const double lo = At(b, "lo"), hi = At(b, "hi");
  if (!std::isfinite(lo) || lo < 0.0 || lo > 1e6) return "?";
  char buf[64];
  if (key == "settled_by_motion") {
    static const char* const names[] = {"standing", "moving, turning < 2 deg/s", "turning 2-10 deg/s",
                                        "turning >= 10 deg/s", "moving, turn unknown"};
    const int i = static_cast<int>(lo);
    return i >= 0 && i < 5 ? names[i] : "?";
  }
  if (key == "by_half_cycle_flag") {
    static const char* const names[] = {"bit 1 not set", "bit 1 set, unchanged", "bit 1 changed"};
    const int i = static_cast<int>(lo);
    return i >= 0 && i < 3 ? names[i] : "?";
  }
  const char* unit = key == "by_arc_age_epochs" ? " epochs" : " dB-Hz";
  if (key == "by_arc_age_epochs" && std::isfinite(hi) && hi - lo == 1.0)
    std::snprintf(buf, sizeof(buf), "%g%s", lo, unit);
  else if (std::isfinite(hi))
    std::snprintf(buf, sizeof(buf), "%g-%g%s", lo, key == "by_arc_age_epochs" ? hi - 1.0 : hi, unit);
  else
    std::snprintf(buf, sizeof(buf), ">= %g%s", lo, unit);
  return buf;
}

const json& SystemOf(const json& doc, const std::string& system, const std::string& what) {
  const auto tool = doc.is_object() ? doc.find("tool") : doc.end();
  if (!doc.is_object() || tool == doc.end() || !tool->is_string() || tool->get<std::string>() != "gvo gnss-stats")
    throw InputError(what + ": expected a stats.json written by gvo gnss-stats (no \"tool\": \"gvo gnss-stats\")");
  auto s = doc.find("systems");
  if (s == doc.end() || !s->is_object() || !s->contains(system))
    throw InputError(what + ": has no statistics for system " + system + " (gvo gnss-stats --system)");
  return (*s)[system];
}

std::string Fmt(double x, const char* f = nullptr) { return FormatCompareNumber(x, f); }

json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace

GnssCompare CompareGnssStats(const json& real, const std::vector<json>& sims, const std::string& system,
                             double tolerance, const std::string& real_what,
                             const std::vector<std::string>& sim_what) {
  if (sims.empty()) throw InputError("gnss-compare: expected at least one simulated stats.json");
  if (!(tolerance > 0.0 && tolerance < 10.0)) throw InputError("--tolerance: expected a fraction in (0, 10)");
  const json& rs = SystemOf(real, system, real_what);
  std::vector<const json*> ss;
  for (size_t i = 0; i < sims.size(); ++i)
    ss.push_back(&SystemOf(sims[i], system, i < sim_what.size() ? sim_what[i] : "run " + std::to_string(i + 1)));
  GnssCompare c;
  c.system = system;
  c.tolerance = tolerance;
  for (const Stat& st : Stats()) {
    std::vector<double> per_run;
    for (size_t i = 0; i < sims.size(); ++i) per_run.push_back(st.scale * st.get(*ss[i], sims[i]));
    const CompareRow r = MakeCompareRow(st.name, st.unit, st.scale * st.get(rs, real), per_run, tolerance);
    if (!std::isfinite(r.real) && r.sims.empty()) continue;  // neither side has it (e.g. no truth)
    if (r.compared) ++c.compared;
    if (r.within) ++c.within;
    c.rows.push_back(r);
  }
  for (const BinTable& t : kBinTables) {
    const std::string path = std::string("dd.") + t.key;
    auto bins_of = [&](const json& sys) -> const json* {
      auto d = sys.find("dd");
      if (d == sys.end() || !d->is_object()) return nullptr;
      auto b = d->find(t.key);
      return b != d->end() && b->is_array() ? &*b : nullptr;
    };
    const json* rb = bins_of(rs);
    if (!rb) continue;
    for (size_t i = 0; i < rb->size(); ++i) {
      const json& b = (*rb)[i];
      CompareBin cb;
      cb.table = t.name;
      cb.bin = BinLabel(t.key, b);
      cb.real_count = At(b, "count");
      cb.real_share = At(b, "share_over_threshold");
      cb.real_median_m = At(b, "median_abs_m");
      double n = 0.0, over = 0.0, med = 0.0;
      for (const json* s : ss) {
        const json* sb = bins_of(*s);
        if (!sb || i >= sb->size()) continue;
        // the same bin: runs scored with other bin edges are not pooled with it
        auto same = [&](const char* k) {
          const double a = At(b, k), x = At((*sb)[i], k);
          return (std::isnan(a) && std::isnan(x)) || a == x;
        };
        if (!same("lo") || !same("hi")) continue;
        const double cnt = At((*sb)[i], "count"), sh = At((*sb)[i], "share_over_threshold"),
                     md = At((*sb)[i], "median_abs_m");
        if (!(cnt > 0) || !std::isfinite(sh) || !std::isfinite(md)) continue;
        n += cnt;
        over += cnt * sh;
        med += cnt * md;
      }
      cb.sim_count = n;
      cb.sim_share = n > 0 ? over / n : kNaN;
      cb.sim_median_m = n > 0 ? med / n : kNaN;
      c.bins.push_back(cb);
    }
  }
  return c;
}

std::string GnssCompareMarkdown(const GnssCompare& c, const std::string& real_name,
                                const std::vector<std::string>& sim_names) {
  std::ostringstream md;
  md << "# Simulated against real: GNSS tracking and phase statistics\n\n";
  md << "- real: `" << real_name << "`\n";
  md << "- simulated (" << sim_names.size() << " runs):";
  for (const auto& n : sim_names) md << " `" << n << "`";
  md << "\n- system " << c.system << "; the simulated column is the runs' mean (least-largest); the difference is "
     << "(mean - real) / real\n\n";
  md << CompareRowsMarkdown(c.rows, c.tolerance);
  std::string table;
  for (const auto& b : c.bins) {
    if (b.table != table) {
      table = b.table;
      md << "\n" << table << " (share over the 5 cm threshold, median abs; simulated runs pooled by count, their "
         << "medians averaged by count):\n\n";
      md << "| bin | real DDs | real share | real median | simulated DDs | simulated share | simulated medians, mean |\n";
      md << "|---|---|---|---|---|---|---|\n";
    }
    auto with_unit = [](double x, const char* unit) {
      return std::isfinite(x) ? Fmt(x, "%.1f") + " " + unit : std::string("n/a");
    };
    md << "| " << b.bin << " | " << Fmt(b.real_count, "%.0f") << " | " << with_unit(100.0 * b.real_share, "%")
       << " | " << with_unit(1000.0 * b.real_median_m, "mm") << " | " << Fmt(b.sim_count, "%.0f") << " | "
       << with_unit(100.0 * b.sim_share, "%") << " | " << with_unit(1000.0 * b.sim_median_m, "mm") << " |\n";
  }
  return md.str();
}

std::string GnssCompareJson(const GnssCompare& c, const std::string& real_name,
                            const std::vector<std::string>& sim_names) {
  json j;
  j["tool"] = "gvo gnss-compare";
  j["real"] = real_name;
  j["sims"] = sim_names;
  j["system"] = c.system;
  j["tolerance"] = c.tolerance;
  j["compared"] = c.compared;
  j["within"] = c.within;
  const json rows = CompareRowsJson(c.rows);
  j["statistics"] = rows;
  json bins = json::array();
  for (const auto& b : c.bins)
    bins.push_back({{"table", b.table},
                    {"bin", b.bin},
                    {"real_count", Num(b.real_count)},
                    {"real_share", Num(b.real_share)},
                    {"real_median_m", Num(b.real_median_m)},
                    {"sim_count", Num(b.sim_count)},
                    {"sim_share", Num(b.sim_share)},
                    {"sim_median_m", Num(b.sim_median_m)}});
  j["dd_bins"] = bins;
  return j.dump(2) + "\n";
}

}  // namespace gvo::tools
