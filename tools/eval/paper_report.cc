#include "tools/eval/paper_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/io/csv.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/evaluate.h"
#include "tools/eval/plot.h"
#include "sensors/common/statistics.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

// The mean and 95 % interval of one table cell's values.
MeanCi OfValues(const std::vector<double>& v) { return MeanConfidence(v, 0.95); }

double Pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 3) return NAN;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : NAN;
}

std::string F(double v, int decimals) { return FormatFixedOrNa(v, decimals); }

std::string Ci(const MeanCi& c, int decimals, const std::string& unit) {
  if (c.n == 0) return "n/a";
  std::string s = F(c.mean, decimals) + unit;
  if (std::isfinite(c.half)) s += " ± " + F(c.half, decimals);
  return s + " (n=" + std::to_string(c.n) + ")";
}

struct Run {
  std::string dir, name, experiment;  // experiment: comparison, gps_only, dropout
  uint64_t seed = 0;                  // dataset/meta.yaml seeds.base (0 if absent)
  std::string label, tag;             // the name, with the seed when a scenario ran at several seeds
  Evaluation ev;
};

std::string ExperimentOf(const std::string& name) {
  for (const char* e : {"comparison", "gps_only", "dropout"})
    if (name.rfind(e, 0) == 0) return e;
  return "";
}

bool IsVo(const std::string& method) { return method == "vo"; }

// The runs under the roots: folders with run.json and dataset/, in path order.
std::vector<std::string> FindRunFolders(const std::vector<std::string>& roots) {
  std::set<std::string> found;
  for (const auto& root : roots) {
    if (!fs::is_directory(root)) throw InputError(root + ": not a folder (expected `gvo run` output folders)");
    auto consider = [&](const fs::path& d) {
      if (fs::is_regular_file(d / "run.json") && fs::is_directory(d / "dataset")) found.insert(d.string());
    };
    consider(root);
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
      if (!it->is_directory()) continue;
      const std::string leaf = it->path().filename().string();
      if (leaf == "dataset" || leaf == "evaluation" || (!leaf.empty() && leaf[0] == '.')) {
        it.disable_recursion_pending();
        continue;
      }
      consider(it->path());
    }
  }
  return {found.begin(), found.end()};
}

Run LoadRun(const std::string& dir, const EvaluateOptions& eo_base, double vo_offset_m) {
  Run r;
  r.dir = dir;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFileOrThrow(dir + "/run.json"));
    r.name = j.at("name").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(dir + "/run.json: expected the JSON of `gvo run` with name and methods (" + e.what() + ")");
  }
  r.experiment = ExperimentOf(r.name);
  if (r.experiment.empty()) return r;
  try {
    const YAML::Node meta = ParseYaml(ReadFileOrThrow(dir + "/dataset/meta.yaml"), dir + "/dataset/meta.yaml");
    if (meta["seeds"] && meta["seeds"]["base"]) r.seed = meta["seeds"]["base"].as<uint64_t>();
  } catch (const YAML::Exception&) {
    r.seed = 0;  // an older or hand-made dataset: the name alone labels the run
  }
  // the comparison sections start after VO's alignment run-up, so that every method is scored
  // on the same sections; the GPS-only runs from their start
  EvaluateOptions eo = eo_base;
  if (r.experiment == "comparison") eo.segment_offset_m = vo_offset_m;
  std::vector<EstimateFolder> folders;
  try {
    for (const auto& m : j.at("methods")) folders.push_back(ReadEstimateFolder(dir + "/" + m.at("label").get<std::string>()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(dir + "/run.json: methods: expected label per method (" + e.what() + ")");
  }
  if (folders.empty()) throw InputError(dir + "/run.json: no methods");
  r.ev = Evaluate(LoadTruth(dir + "/dataset"), folders, eo);
  return r;
}

const SegmentDrift* FindSegment(const MethodResult& m, double length_m, long start_k, double section_m) {
  for (const auto& s : m.segments)
    if (std::fabs(s.length_m - length_m) < 1e-6 && std::lround(s.start_distance_m / section_m) == start_k) return &s;
  return nullptr;
}

// The mean satellite count of an estimate over [t0, t1].
double MeanSatellites(const MethodResult& m, double t0, double t1) {
  double s = 0.0;
  int n = 0;
  for (const auto& c : m.satellites)
    if (c.t_s >= t0 - 1e-6 && c.t_s <= t1 + 1e-6) s += c.satellites, ++n;
  return n > 0 ? s / n : NAN;
}

constexpr int kGray = -1;  // the truth and the dropout window

plot::Series Line(const std::string& name, int color, std::vector<double> xs, std::vector<double> ys) {
  plot::Series s;
  s.name = name;
  s.color = color == kGray ? plot::Color{90, 90, 90} : plot::PaletteColor(color);
  s.xs = std::move(xs);
  s.ys = std::move(ys);
  return s;
}

// The report's sections, one method each, over the loaded runs.
class PaperReportWriter {
 public:
  PaperReportWriter(const PaperReportOptions& o, const EvaluateOptions& eo, const std::vector<Run>& runs,
                    const std::string& out_dir)
      : o(o), eo(eo), runs(runs), stage(out_dir, {"report.md"}) {}

  PaperReportSummary Write() {
    Intro();
    if (sum.comparison_runs > 0) {
      Comparison();
      TdcpAgainstVo();
      SatellitesAgainstError();
    }
    if (sum.gps_only_runs > 0) GpsOnly();
    Overhead();
    if (sum.dropout_runs > 0) Dropouts();
    WriteFileAtomically(stage.PathOf("report.md"), r.str());
    sum.files.push_back("report.md");
    stage.Commit();
    return sum;
  }

 private:
  void write_plot(const std::string& file, const std::string& title, const std::string& xl, const std::string& yl,
                  const std::vector<plot::Series>& series, bool equal_aspect) {
    plot::PlotOptions po;
    po.equal_aspect = equal_aspect;
    po.y_from_zero = !equal_aspect;
    po.x_from_zero = !equal_aspect;
    plot::LinePlot(stage.PathOf(file), title, xl, yl, series, po);
    sum.files.push_back(file);
  }

  // the title, the method and the runs of each experiment
  void Intro() {
    r << "# The paper's experiments, regenerated\n\n"
      << "Congram and Barfoot, \"Experimental Comparison of Visual and Single-Receiver GPS Odometry\" (PAPER.md), "
         "against the simulated runs below. Every figure is recomputed from the estimates and the ground truth ("
      << F(o.section_m, 0) << " m sections every " << F(o.section_m, 0) << " m of truth distance from "
      << F(o.vo_align_m, 0) << " m into each comparison run; VO aligned in "
      << "heading on the " << F(o.vo_align_m, 0) << " m of truth before each section, as in the paper). Means come "
      << "with a 95 % Student t confidence interval over the sections or runs (±).\n\n";
    r << "| experiment | runs |\n|---|---|\n";
    for (const char* e : {"comparison", "gps_only", "dropout"}) {
      std::string names;
      int n = 0;
      for (const auto& run : runs)
        if (run.experiment == e) names += (n++ ? ", " : "") + run.label;
      r << "| " << e << " | " << n << (n ? ": " + names : "") << " |\n";
      (std::string(e) == "comparison" ? sum.comparison_runs : std::string(e) == "gps_only" ? sum.gps_only_runs
                                                                                          : sum.dropout_runs) = n;
    }
  }

  // Fig. 1 and the section table (comparison runs)
  void Comparison() {
    std::vector<std::string> labels;  // in first-seen order
    std::map<std::string, std::string> method_of;
    for (const auto& run : runs) {
      if (run.experiment != "comparison") continue;
      for (const auto& m : run.ev.methods)
        if (!method_of.count(m.label)) labels.push_back(m.label), method_of[m.label] = m.method;
    }
      r << "\n## Comparison: drift over " << F(o.section_m, 0) << " m sections (Fig. 1)\n\n";
      r << "| method | 25 m mean | " << F(o.section_m, 0) << " m mean | " << F(o.section_m, 0)
        << " m mean (m) | paper |\n|---|---|---|---|---|\n";
      std::vector<plot::Series> fig1;
      int color = 0;
      for (const auto& label : labels) {
        if (label == "spp") continue;
        std::vector<double> xs = {0.0}, ys = {0.0};
        std::vector<double> pct25, pct50, m50;
        for (double L : eo.segment_lengths_m) {
          if (L > o.section_m + 1e-9) continue;
          std::vector<double> e;
          for (const auto& run : runs) {
            if (run.experiment != "comparison") continue;
            for (const auto& m : run.ev.methods)
              if (m.label == label)
                for (const auto& s : m.segments)
                  if (std::fabs(s.length_m - L) < 1e-6) {
                    e.push_back(s.error_m);
                    if (std::fabs(L - 25.0) < 1e-6) pct25.push_back(s.error_pct);
                    if (std::fabs(L - o.section_m) < 1e-6) pct50.push_back(s.error_pct), m50.push_back(s.error_m);
                  }
          }
          const MeanCi c = OfValues(e);
          xs.push_back(L);
          ys.push_back(c.mean);
        }
        const std::string& method = method_of[label];
        const std::string paper = method == "tdcp" ? "0.57 % / 0.56 % (0.281 m)"
                                  : method == "vo"  ? "2.26 % / 2.25 % (1.127 m)"
                                                    : "";
        r << "| " << label << " | " << Ci(OfValues(pct25), 2, " %") << " | " << Ci(OfValues(pct50), 2, " %") << " | "
          << Ci(OfValues(m50), 3, " m") << " | " << paper << " |\n";
        if (method == "tdcp") sum.tdcp_50m_mean_pct = OfValues(pct50).mean, sum.sections = static_cast<int>(pct50.size());
        if (method == "vo") sum.vo_50m_mean_pct = OfValues(pct50).mean, sum.vo_sections = static_cast<int>(pct50.size());
        fig1.push_back(Line(label + " (n=" + std::to_string(m50.size()) + ")", color++, xs, ys));
        fig1.back().marker = plot::Marker::kCircle;
      }
      // the paper's two end points, for scale
      plot::Series pt = Line("paper TDCP / VO at 50 m", 7, {o.section_m, o.section_m}, {0.281, 1.127});
      pt.line = false;
      pt.marker = plot::Marker::kCross;
      fig1.push_back(pt);
      write_plot("fig1_error_vs_distance.png", "Fig. 1: mean error against distance into a section", "distance (m)",
                 "mean translation error (m)", fig1, false);
  }

  // TDCP against VO, section by section
  void TdcpAgainstVo() {
    int both = 0, tdcp_better = 0;
    for (const auto& run : runs) {
      if (run.experiment != "comparison") continue;
      const MethodResult *t = nullptr, *v = nullptr;
      for (const auto& m : run.ev.methods) {
        if (m.method == "tdcp" && !t) t = &m;
        if (IsVo(m.method) && !v) v = &m;
      }
      if (!t || !v) continue;
      for (const auto& st : t->segments) {
        if (std::fabs(st.length_m - o.section_m) > 1e-6) continue;
        const SegmentDrift* sv = FindSegment(*v, o.section_m, std::lround(st.start_distance_m / o.section_m), o.section_m);
        if (!sv) continue;
        ++both;
        tdcp_better += st.error_m < sv->error_m ? 1 : 0;
      }
    }
    sum.tdcp_beats_vo = tdcp_better;
    if (both > 0)
      r << "\nTDCP has the smaller " << F(o.section_m, 0) << " m error on " << tdcp_better << " of the " << both
        << " sections that TDCP and VO both have (paper: 14 of 15). VO cannot be scored on a section with less than "
        << F(o.vo_align_m, 0) << " m of truth before it.\n";
    else
      r << "\nThese runs have no section scored by both TDCP and VO (paper: TDCP better on 14 of 15).\n";
    r << "\n![Fig. 1](fig1_error_vs_distance.png)\n";
  }

  // Fig. 8: satellites against error
  void SatellitesAgainstError() {
    std::vector<double> sats, err;
    for (const auto& run : runs) {
      if (run.experiment != "comparison") continue;
      for (const auto& m : run.ev.methods) {
        if (m.method != "tdcp" || !m.has_satellites) continue;
        for (const auto& s : m.segments) {
          if (std::fabs(s.length_m - o.section_m) > 1e-6) continue;
          const double n = MeanSatellites(m, s.start_t_s, s.end_t_s);
          if (std::isfinite(n)) sats.push_back(n), err.push_back(s.error_m);
        }
        break;
      }
    }
    sum.satellites_r = Pearson(sats, err);
    plot::Series sc = Line("TDCP sections (r = " + F(sum.satellites_r, 2) + ")", 0, sats, err);
    sc.line = false;
    sc.marker = plot::Marker::kCircle;
    plot::PlotOptions po;
    po.y_from_zero = true;
    plot::LinePlot(stage.PathOf("fig8_satellites_vs_error.png"), "Fig. 8: satellites against the 50 m error",
                   "mean satellites with L1 phase in the section", "TDCP 50 m error (m)", {sc}, po);
    sum.files.push_back("fig8_satellites_vs_error.png");
    r << "\n## Satellites against error (Fig. 8)\n\nPearson's r between the mean satellite count of a section and "
         "its TDCP "
      << F(o.section_m, 0) << " m error: **r = " << F(sum.satellites_r, 2) << "** over " << sats.size()
      << " sections (paper: r = -0.10, a weak negative correlation).\n\n![Fig. 8](fig8_satellites_vs_error.png)\n";
  }

  // Fig. 6: the 250 m GPS-only runs
  void GpsOnly() {
    r << "\n## GPS-only runs of " << F(o.long_run_m, 0) << " m (Fig. 6)\n\n| run | distance |";
    std::vector<std::string> gl;
    for (const auto& run : runs)
      if (run.experiment == "gps_only")
        for (const auto& m : run.ev.methods)
          if (m.label != "spp" && std::find(gl.begin(), gl.end(), m.label) == gl.end()) gl.push_back(m.label);
    for (const auto& l : gl) r << " " << l << " at " << F(o.long_run_m, 0) << " m |";
    r << "\n|---|---|";
    for (size_t i = 0; i < gl.size(); ++i) r << "---|";
    r << "\n";
    std::map<std::string, std::vector<double>> at_end;
    std::vector<plot::Series> fig6;
    int k = 0;
    for (const auto& run : runs) {
      if (run.experiment != "gps_only") continue;
      r << "| " << run.label << " | " << F(run.ev.methods.empty() ? 0.0 : run.ev.methods[0].truth_distance_m, 0) << " m |";
      for (const auto& l : gl) {
        const MethodResult* m = nullptr;
        for (const auto& x : run.ev.methods)
          if (x.label == l) m = &x;
        const SegmentDrift* s = m ? FindSegment(*m, o.long_run_m, 0, o.section_m) : nullptr;
        r << " " << (s ? F(s->error_m, 3) + " m" : "n/a") << " |";
        if (s) at_end[l].push_back(s->error_m);
        if (m) {
          std::vector<double> xs, ys;
          for (size_t i = 0; i < m->match.samples.size() && i < m->drift_from_start_m.size(); ++i)
            xs.push_back(m->match.samples[i].distance_m), ys.push_back(m->drift_from_start_m[i]);
          fig6.push_back(Line(run.label + " " + l, static_cast<int>(std::find(gl.begin(), gl.end(), l) - gl.begin()),
                              xs, ys));
          fig6.back().line_width = 1 + (k % 2);
        }
      }
      ++k;
      r << "\n";
    }
    r << "| mean |  |";
    for (const auto& l : gl) r << " " << Ci(OfValues(at_end[l]), 3, " m") << " |";
    r << "\n\nPaper: TDCP under 1 m on all 4 runs, mean 0.78 m; integrated Doppler about twice the TDCP error.";
    if (at_end.count("tdcp") && at_end.count("doppler") && !at_end["tdcp"].empty())
      r << " Here Doppler / TDCP = " << F(OfValues(at_end["doppler"]).mean / OfValues(at_end["tdcp"]).mean, 2) << ".";
    r << "\n\n![Fig. 6](fig6_gps_only_error.png)\n";
    write_plot("fig6_gps_only_error.png", "Fig. 6: error from the start, GPS-only runs", "distance travelled (m)",
               "error from the start (m)", fig6, false);
  }

  // Fig. 7: overhead trajectories
  void Overhead() {
    bool fig7_title = false;
    for (const auto& run : runs) {
      if (run.experiment != "comparison" && run.experiment != "gps_only") continue;
      if (!fig7_title) r << "\n## Overhead trajectories (Fig. 7)\n\n", fig7_title = true;
      std::vector<plot::Series> s;
      std::vector<double> tx, ty;
      for (const auto& p : run.ev.truth_enu) tx.push_back(p.r.x()), ty.push_back(p.r.y());
      s.push_back(Line("truth", kGray, tx, ty));
      int c = 0;
      for (const auto& m : run.ev.methods) {
        if (m.label == "spp") continue;
        std::vector<double> xs, ys;
        for (const auto& p : m.est_enu) xs.push_back(p.r.x()), ys.push_back(p.r.y());
        s.push_back(Line(m.label, c++, xs, ys));
        s.back().line_width = 1;
      }
      const std::string file = "fig7_overhead_" + run.tag + ".png";
      write_plot(file, "Fig. 7: " + run.label + " from above (ENU)", "east (m)", "north (m)", s, true);
      r << "![" << run.label << "](" << file << ")\n";
    }
  }

  // Fig. 9: dropouts
  void Dropouts() {
    r << "\n## Dropouts (Fig. 9)\n\nError from the start at the end of each run (the dropout window is where the "
         "TDCP estimate had 2 satellites or fewer):\n\n| run | dropout | ";
    std::vector<std::string> dl;
    for (const auto& run : runs)
      if (run.experiment == "dropout")
        for (const auto& m : run.ev.methods)
          if (m.label != "spp" && m.label != "doppler" && std::find(dl.begin(), dl.end(), m.label) == dl.end())
            dl.push_back(m.label);
    for (const auto& l : dl) r << l << " | ";
    r << "\n|---|---|";
    for (size_t i = 0; i < dl.size(); ++i) r << "---|";
    r << "\n";
    std::map<std::string, std::vector<double>> finals;
    for (const auto& run : runs) {
      if (run.experiment != "dropout") continue;
      double d0 = NAN, d1 = NAN;
      int min_sats = 99;
      for (const auto& m : run.ev.methods)
        if (m.method == "tdcp" && m.has_satellites) {
          for (const auto& c : m.satellites)
            if (c.satellites <= 2 && c.t_s > m.satellites.front().t_s) {
              if (!std::isfinite(d0)) d0 = c.t_s;
              d1 = c.t_s;
              min_sats = std::min(min_sats, c.satellites);
            }
          break;
        }
      const double t0 = run.ev.truth_enu.empty() ? 0.0 : run.ev.truth_enu.front().t_s;
      r << "| " << run.label << " | "
        << (std::isfinite(d0) ? F(d0 - t0, 0) + "-" + F(d1 - t0, 0) + " s, " + std::to_string(min_sats) + " sats"
                              : "none seen")
        << " |";
      std::vector<plot::Series> s;
      double ymax = 0.0;
      int c = 0;
      for (const auto& l : dl) {
        const MethodResult* m = nullptr;
        for (const auto& x : run.ev.methods)
          if (x.label == l) m = &x;
        r << " " << (m ? F(m->drift_from_start_final_m, 3) + " m" : "n/a") << " |";
        if (!m) continue;
        finals[l].push_back(m->drift_from_start_final_m);
        std::vector<double> xs, ys;
        for (size_t i = 0; i < m->match.samples.size() && i < m->drift_from_start_m.size(); ++i) {
          xs.push_back(m->match.samples[i].t_s - t0);
          ys.push_back(m->drift_from_start_m[i]);
          ymax = std::max(ymax, ys.back());
        }
        s.push_back(Line(l, c++, xs, ys));
      }
      r << "\n";
      if (std::isfinite(d0)) {
        plot::Series w = Line("dropout", kGray, {d0 - t0, d0 - t0, NAN, d1 - t0, d1 - t0}, {0, ymax, NAN, 0, ymax});
        w.line_width = 1;
        s.push_back(w);
      }
      const std::string file = "fig9_" + run.tag + ".png";
      write_plot(file, "Fig. 9: " + run.label, "time (s)", "error from the start (m)", s, false);
    }
    r << "| mean |  |";
    for (const auto& l : dl) r << " " << Ci(OfValues(finals[l]), 3, " m") << " |";
    r << "\n\nPaper: through a 15 s dropout GPS-only odometry suffers (it relies on the motion model) and recovers; "
         "TDCP+VO is barely affected.\n\n";
    for (const auto& run : runs)
      if (run.experiment == "dropout") r << "![" << run.label << "](fig9_" << run.tag << ".png)\n";
  }

  const PaperReportOptions& o;
  const EvaluateOptions& eo;
  const std::vector<Run>& runs;
  DatasetStaging stage;
  PaperReportSummary sum;
  std::ostringstream r;
};

}  // namespace

PaperReportSummary WritePaperReport(const std::vector<std::string>& roots, const std::string& out_dir,
                                    const PaperReportOptions& o) {
  if (!(o.section_m > 0 && o.step_m > 0 && o.step_m <= o.section_m && o.vo_align_m >= 0 && o.long_run_m > 0))
    throw InputError("gvo paper-report: the section, step, alignment and long-run lengths must be positive");
  EvaluateOptions eo;
  eo.segment_lengths_m.clear();
  for (double L = o.step_m; L <= o.section_m + 1e-9; L += o.step_m) eo.segment_lengths_m.push_back(L);
  if (std::find_if(eo.segment_lengths_m.begin(), eo.segment_lengths_m.end(),
                   [&](double L) { return std::fabs(L - o.long_run_m) < 1e-9; }) == eo.segment_lengths_m.end())
    eo.segment_lengths_m.push_back(o.long_run_m);
  eo.segment_spacing_m = o.section_m;
  eo.vo_align_m = o.vo_align_m;
  std::string why;
  if (!eo.IsValid(&why)) throw InputError("gvo paper-report: " + why);

  std::vector<Run> runs;
  for (const auto& d : FindRunFolders(roots)) {
    Run r = LoadRun(d, eo, o.vo_align_m);
    if (!r.experiment.empty()) runs.push_back(std::move(r));
  }
  if (runs.empty())
    throw InputError("gvo paper-report: no comparison_*, gps_only_* or dropout_* run found under the given folders "
                     "(expected the output of `gvo run scenarios/paper/...`)");
  // a scenario run at several seeds (tools/studies/paper_suite.sh --seeds): label and name files by the seed
  std::map<std::string, int> count;
  for (const auto& run : runs) ++count[run.name];
  for (auto& run : runs) {
    const bool several = count[run.name] > 1;
    run.label = several ? run.name + " (seed " + std::to_string(run.seed) + ")" : run.name;
    run.tag = several ? run.name + "_seed" + std::to_string(run.seed) : run.name;
  }
  std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) {
    return a.name != b.name ? a.name < b.name : a.seed < b.seed;
  });

  return PaperReportWriter(o, eo, runs, out_dir).Write();
}

}  // namespace gvo::tools
