// `gvo run`: a scenario from end to end, or a set of them.
//
// For one scenario, OUT/ receives:
//   dataset/            the simulated DATASET (gnss/, truth.csv, meta.yaml, sim/world.xml)
//   <label>/            one `gvo estimate` folder per entry of the scenario's `estimators`
//   evaluation/         metrics.json and the PNG plots of `gvo evaluate`
//   report.md           one page for a person: the run, its warnings, the figures, the plots
//   run.json            the same figures for machines (and the timing)
// For a folder of scenarios (or several files), OUT/<name>/ holds each run
// and OUT/summary.md and OUT/summary.json hold one table like the paper's:
// per scenario and pooled over all of them.
//
// Every folder is staged and renamed into place, so a failed run leaves no
// partial output. A progress line is drawn on a terminal (stderr is a TTY
// and CI is unset); otherwise the run is quiet apart from one line per
// scenario (none with --quiet).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/eval/run_figures.h"
#include "tools/config/scenario.h"

namespace gvo::tools {

struct RunOptions {
  bool quiet = false;
  bool progress = false;  // draw the progress line
};

// Runs one scenario into out_dir (replaced whole on success).
RunFigures RunScenario(const Scenario& scenario, const std::string& out_dir, const RunOptions& opt);

// run.json (with_timing) or a summary.json entry of one run.
nlohmann::json FiguresJson(const RunFigures& f, bool with_timing);

// The scenario files of a `gvo run` argument: a file, or a folder's *.yaml
// in name order. Throws InputError if there are none.
std::vector<std::string> ScenarioFiles(const std::string& path);

// The Markdown summary of several runs.
std::string SummaryMarkdown(const std::vector<RunFigures>& runs);

}  // namespace gvo::tools
