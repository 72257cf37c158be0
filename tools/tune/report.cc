#include "tools/tune/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "sensors/common/atomic_file.h"
#include "tools/eval/plot.h"
#include "tools/io/csv.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

std::string SafeName(const std::string& s) {
  std::string o;
  for (char c : s) o += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return o;
}

std::string Fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}

std::string FiguresRow(const std::string& label, const TuneFigures& f) {
  if (!f.ok) return "| " + label + " | failed | | | | | |\n";
  return "| " + label + " | " + std::to_string(f.segments) + " | " + Fmt("%.3f", f.mean_m) + " | " +
         Fmt("%.3f", f.mean_pct) + " | " + Fmt("%.3f", f.max_m) + " | " + Fmt("%.3f", f.max_pct) + " | " +
         Fmt("%.4f", f.objective) + " |\n";
}
const char* kFiguresHeader =
    "| candidate | segments | mean drift (m) | mean (%) | worst (m) | worst (%) | objective |\n"
    "|---|---|---|---|---|---|---|\n";

void SensitivityPlot(const std::string& path, const TuneSpace& space, size_t i, const TunePoint& best,
                     const SensitivityCurve& c) {
  const auto& p = space.parameters[i];
  std::string title = "Sensitivity of the " + FormatNumber(space.objective.length_m, false) + " m drift to " + p.name;
  std::string xl = p.name + (p.log ? " (log scale: log10)" : "");
  if (!c.numeric) {
    xl = p.name + ":";
    for (size_t k = 0; k < c.labels.size(); ++k) xl += " " + std::to_string(k) + "=" + c.labels[k];
  }
  std::vector<double> xs = c.xs;
  if (p.log)
    for (double& x : xs) x = std::log10(x);
  plot::Series s1{"mean drift (%)", xs, c.mean_pct, plot::PaletteColor(0), true, plot::Marker::kCircle, 2};
  plot::Series s2{"objective", xs, c.objective, plot::PaletteColor(1), true, plot::Marker::kSquare, 2};
  double bx = 0.0;
  if (c.numeric) ParseFinite(best[i], &bx);
  else bx = static_cast<double>(std::find(c.labels.begin(), c.labels.end(), best[i]) - c.labels.begin());
  if (p.log) bx = std::log10(bx);
  double ylo = kInf, yhi = -kInf;
  for (double y : c.objective)
    if (std::isfinite(y)) ylo = std::min(ylo, y), yhi = std::max(yhi, y);
  for (double y : c.mean_pct)
    if (std::isfinite(y)) ylo = std::min(ylo, y), yhi = std::max(yhi, y);
  std::vector<plot::Series> series = {s1, s2};
  if (std::isfinite(ylo))
    series.push_back({"optimum", {bx, bx}, {ylo, yhi}, plot::PaletteColor(2), true, plot::Marker::kNone, 1});
  plot::LinePlot(path, title, xl, "% (train seeds)", series, false);
}

// The best objective so far against the evaluation count, one line per search.
void SearchTracePlot(const std::string& path, const std::vector<SearchResult>& results) {
  std::vector<plot::Series> series;
  for (size_t r = 0; r < results.size(); ++r) {
    plot::Series s{results[r].method, {}, {}, plot::PaletteColor(static_cast<int>(r)), true, plot::Marker::kNone, 2};
    double b = kInf;
    for (size_t k = 0; k < results[r].trace.size(); ++k) {
      b = std::min(b, results[r].trace[k].figures.objective);
      s.xs.push_back(static_cast<double>(k + 1));
      s.ys.push_back(std::isfinite(b) ? b : std::nan(""));
    }
    series.push_back(s);
  }
  plot::LinePlot(path, "Best objective so far (train seeds)", "evaluations", "objective", series, false);
}

std::string EvaluationsCsv(const TuneSpace& space, const TuneRun& run) {
  std::ostringstream csv;
  csv << "search,index";
  for (const auto& p : space.parameters) csv << "," << SafeName(p.name);
  csv << ",ok,segments,mean_m,mean_pct,max_m,max_pct,objective\n";
  auto row = [&](const std::string& search, int index, const TunePoint& pt, const TuneFigures& f) {
    csv << search << "," << index;
    for (const auto& v : pt) csv << "," << v;
    csv << "," << (f.ok ? 1 : 0) << "," << f.segments << "," << Fmt("%.6f", f.mean_m) << ","
        << Fmt("%.6f", f.mean_pct) << "," << Fmt("%.6f", f.max_m) << "," << Fmt("%.6f", f.max_pct) << ","
        << Fmt("%.6f", f.objective) << "\n";
  };
  row("base", 0, run.base_point, run.base_train);
  for (const auto& r : run.results)
    for (const auto& e : r.trace) row(r.method, e.index, e.point, e.figures);
  return csv.str();
}

std::string BestParamsYaml(const TuneSpace& space, const std::string& space_path, const TuneRun& run) {
  std::string y = "# gvo tune: the best parameters of the " + run.results.front().method + " search on " +
                  space_path + "\n# (train seeds";
  for (auto s : space.train_seeds) y += " " + std::to_string(s);
  y += "; objective " + Fmt("%.4f", run.best_train.objective) + ", base " + Fmt("%.4f", run.base_train.objective) +
       (run.kept_base ? "; no candidate beat the base, which is kept" : "") + ")\n";
  y += "# Read by: gvo estimate --params best_params.yaml\n";
  y += CandidateParamsYaml(space, run.best);
  ParseEstimatorParams(y, "best_params.yaml");  // it must load
  return y;
}

// report.md: the set-up and the parameters.
void ReportSetup(std::ostringstream& md, const TuneSpace& space, const std::string& space_path, const TuneRun& run) {
  md << "# gvo tune: " << space_path << "\n\n";
  md << (space.estimator.empty() ? "Method `" + MethodName(space.method) + "`"
                                   : "Your own estimator `" + space.estimator + "` (scored as gvo jobs)")
     << "; objective = mean " << FormatNumber(space.objective.length_m, false)
     << " m drift (% of L, pooled over every segment of every dataset) + " << space.objective.worst_weight
     << " x worst segment (%).\n\n";
  md << "Scenarios (" << space.scenario_files.size() << "):";
  for (const auto& f : space.scenario_files) md << " `" << fs::path(f).filename().string() << "`";
  md << ". Train seeds:";
  for (auto s : space.train_seeds) md << " " << s;
  md << "; held-out seeds:";
  for (auto s : space.heldout_seeds) md << " " << s;
  if (space.heldout_seeds.empty()) md << " none (no cross-validation)";
  md << ". Base params: " << (space.base_params_file.empty() ? "the in-code defaults" : "`" + space.base_params_file + "`")
     << ". Budget " << space.search.budget << " distinct candidates per search.\n\n";
  md << "## Parameters\n\n| name | keys | searched over | base | best |\n|---|---|---|---|---|\n";
  for (size_t i = 0; i < space.parameters.size(); ++i) {
    const auto& p = space.parameters[i];
    std::string keys, over;
    for (const auto& k : p.keys) keys += (keys.empty() ? "" : ", ") + k;
    if (p.is_range()) {
      over = "[" + FormatNumber(p.lo, p.integer) + ", " + FormatNumber(p.hi, p.integer) + "]" + (p.log ? " log" : "");
    } else {
      for (const auto& g : p.grid) over += (over.empty() ? "" : ", ") + g;
      over = "{" + over + "}";
    }
    md << "| " << p.name << " | " << keys << " | " << over << " | " << run.base_point[i] << " | " << run.best[i]
       << " |\n";
  }
}

// report.md: the searches, each with its held-out figures.
void ReportSearches(std::ostringstream& md, const TuneRun& run) {
  const bool held = !run.held.empty();
  auto held_cells = [&](size_t k) {
    return (held ? Fmt("%.4f", run.held_figs[k].objective) : "-") + " | " +
           (held ? Fmt("%.3f", run.held_figs[k].mean_pct) : "-") + " | " +
           (held ? Fmt("%.3f", run.held_figs[k].max_pct) : "-");
  };
  md << "\n## Searches (train seeds, the same budget)\n\n"
     << "| search | evaluations | best objective | mean (%) | worst (%) | held-out objective | held-out mean (%) | "
        "held-out worst (%) | time (s) |\n|---|---|---|---|---|---|---|---|---|\n";
  md << "| base | 1 | " << Fmt("%.4f", run.base_train.objective) << " | " << Fmt("%.3f", run.base_train.mean_pct)
     << " | " << Fmt("%.3f", run.base_train.max_pct) << " | " << held_cells(0) << " | |\n";
  for (size_t r = 0; r < run.results.size(); ++r) {
    const auto& b = run.results[r].trace[run.results[r].best].figures;
    md << "| " << run.results[r].method << " | " << run.results[r].trace.size() << " | " << Fmt("%.4f", b.objective)
       << " | " << Fmt("%.3f", b.mean_pct) << " | " << Fmt("%.3f", b.max_pct) << " | " << held_cells(r + 1) << " | "
       << Fmt("%.1f", run.search_s[r]) << " |\n";
  }
  md << "\n![search_trace.png](search_trace.png)\n\n";
}

// report.md: the best against the base, on the train and the held-out seeds.
void ReportBest(std::ostringstream& md, const TuneSpace& space, const TuneRun& run) {
  md << "## Best (" << run.results.front().method << ") against the base\n\n";
  if (run.kept_base) md << "No candidate beat the base on the train seeds: best_params.yaml holds the base.\n\n";
  md << "Train seeds (" << run.train.size() << " datasets):\n\n" << kFiguresHeader
     << FiguresRow("base", Summarise(run.train_pair[0], space.objective))
     << FiguresRow("best", Summarise(run.train_pair[1], space.objective)) << "\n";
  if (run.held.empty()) return;
  md << "Held-out seeds (" << run.held.size() << " datasets, never seen by the search):\n\n" << kFiguresHeader
     << FiguresRow("base", Summarise(run.held_pair[0], space.objective))
     << FiguresRow("best", Summarise(run.held_pair[1], space.objective)) << "\n";
  md << "Per held-out dataset, mean drift (m):\n\n| dataset | base | best |\n|---|---|---|\n";
  for (size_t k = 0; k < run.held.size(); ++k) {
    const TuneFigures a = Summarise({run.held_pair[0][k]}, space.objective);
    const TuneFigures b = Summarise({run.held_pair[1][k]}, space.objective);
    md << "| " << run.held[k].name << " | " << (a.ok ? Fmt("%.3f", a.mean_m) : run.held_pair[0][k].error) << " | "
       << (b.ok ? Fmt("%.3f", b.mean_m) : run.held_pair[1][k].error) << " |\n";
  }
  md << "\n";
}

// report.md: the sensitivity curves and the cost.
void ReportSensitivity(std::ostringstream& md, const TuneSpace& space, const std::string& cache_dir,
                       const TuneRun& run) {
  md << "## Sensitivity (train seeds; one parameter moved, the others at the best)\n\n";
  if (run.curves.empty()) md << "Not computed (search.sensitivity_points: 0).\n";
  for (size_t i = 0; i < run.curves.size(); ++i) {
    const SensitivityCurve& c = run.curves[i];
    const std::string f = "sensitivity_" + SafeName(space.parameters[i].name) + ".png";
    md << "- " << space.parameters[i].name << ":";
    for (size_t k = 0; k < c.labels.size(); ++k)
      md << " " << c.labels[k] << " -> " << Fmt("%.3f", c.mean_pct[k]) << " %"
         << (c.labels[k] == run.best[i] ? " (best)" : "") << (k + 1 < c.labels.size() ? ";" : "");
    md << "\n\n  ![" << f << "](" << f << ")\n";
  }
  md << "\n## Cost\n\nSimulation " << Fmt("%.1f", run.simulate_s) << " s (cached in `" << cache_dir << "`); "
     << run.estimates << " estimate+evaluate runs in all (searches, held-out, sensitivity); " << run.distinct_train
     << " distinct candidates on the train seeds.\n";
}

}  // namespace

void WriteTuneReport(const std::string& dir, const TuneSpace& space, const std::string& space_path,
                     const std::string& cache_dir, const TuneRun& run) {
  const fs::path d(dir);
  for (size_t i = 0; i < run.curves.size(); ++i)
    SensitivityPlot((d / ("sensitivity_" + SafeName(space.parameters[i].name) + ".png")).string(), space, i, run.best,
                    run.curves[i]);
  SearchTracePlot((d / "search_trace.png").string(), run.results);
  WriteFileAtomically((d / "evaluations.csv").string(), EvaluationsCsv(space, run));
  WriteFileAtomically((d / "best_params.yaml").string(), BestParamsYaml(space, space_path, run));
  std::ostringstream md;
  ReportSetup(md, space, space_path, run);
  ReportSearches(md, run);
  ReportBest(md, space, run);
  ReportSensitivity(md, space, cache_dir, run);
  WriteFileAtomically((d / "report.md").string(), md.str());
}

}  // namespace gvo::tools
