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

#include "tools/gates.h"
#include "tools/scenario.h"

namespace gvo::tools {

struct MethodFigures {
  std::string label, method;
  size_t epochs = 0;
  double ape_rmse_m = 0.0, final_drift_m = 0.0;
  double median_update_us = 0.0, estimate_s = 0.0;
  struct Drift {
    double length_m = 0.0;
    size_t count = 0;
    double mean_m = 0.0, median_m = 0.0, max_m = 0.0, mean_pct = 0.0;
    std::vector<double> errors_m;  // per segment
  };
  std::vector<Drift> drift;
  std::vector<Drift> vehicle_drift;  // at the vehicle origin (evaluate.h MethodResult::vehicle_drift)
};

struct RunFigures {
  std::string name, dir;
  std::string group;  // the folder (or "files") it came from in a multi-scenario run
  double distance_m = 0.0, duration_s = 0.0;
  int sats_median = 0, sats_min = 0, sats_max = 0;  // satellites with L1 phase per epoch
  std::vector<MethodFigures> methods;
  std::vector<std::string> warnings;
  std::vector<GateResult> gates;  // the scenario's gates, checked
  bool GatesPass() const {
    for (const auto& g : gates)
      if (!g.pass) return false;
    return true;
  }
  double physics_rtf = 0.0, physics_s = 0.0, simulate_s = 0.0, total_s = 0.0;
  long stereo_frames = 0;               // camera.enabled: pairs rendered
  long png_frames = 0;                  // pairs written as PNG (0 with camera.in_memory)
  bool in_memory = false;               // camera.in_memory
  double render_s = 0.0, png_s = 0.0;   // their rendering and PNG writing (threads of their own)
  double vo_s = 0.0;                    // VO (during the rendering, on its own thread)
  double stereo_wall_s = 0.0;           // the stereo stage from its start to the last pair consumed
};

struct RunOptions {
  bool quiet = false;
  bool progress = false;  // draw the progress line
};

// Runs one scenario into out_dir (replaced whole on success).
RunFigures RunScenario(const Scenario& scenario, const std::string& out_dir, const RunOptions& opt);

// The scenario files of a `gvo run` argument: a file, or a folder's *.yaml
// in name order. Throws InputError if there are none.
std::vector<std::string> ScenarioFiles(const std::string& path);

// The Markdown summary of several runs.
std::string SummaryMarkdown(const std::vector<RunFigures>& runs);

// `gvo run [SCENARIO.yaml|FOLDER ...] [--out DIR] [--quiet]`: exit 0, 1 when a
// scenario's gate failed (the outputs are complete), 2 on bad input.
int RunRunCommand(const std::vector<std::string>& args);

}  // namespace gvo::tools
