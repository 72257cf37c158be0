// What one `gvo run` of a scenario measured: the figures of each estimator
// (drift per segment length, APE, timing) and of the run (distance, satellites,
// warnings, gates, stage timing). tools/pipeline/run fills them; the gates, the
// summary and the batch statistics read them.
#pragma once

#include <string>
#include <vector>

#include "tools/eval/gates.h"

namespace gvo::tools {

struct MethodFigures {
  std::string label, method;
  size_t epochs = 0;
  double ape_rmse_m = 0.0, final_drift_m = 0.0;
  // the largest drift from the start over the run: for a receiver standing still, its wander
  double drift_from_start_max_m = 0.0;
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

// A user's own estimator as it ran (tools/pipeline/external.h): what ran, how it ended, and why
// it failed if it did (then it has no MethodFigures).
struct ExternalRunFigures {
  std::string label;
  std::vector<std::string> command;  // as the scenario wrote it (the run's paths are temporary)
  bool ok = false;
  std::string failure;
  int exit_status = -1, signal = 0;
  bool timed_out = false;
  double wall_s = 0.0;
  std::string stderr_tail;
};

struct RunFigures {
  std::string name, dir;
  std::string group;  // the folder (or "files") it came from in a multi-scenario run
  double distance_m = 0.0, duration_s = 0.0;
  int sats_median = 0, sats_min = 0, sats_max = 0;  // satellites with L1 phase per epoch
  std::vector<MethodFigures> methods;
  std::vector<ExternalRunFigures> externals;  // the scenario's own estimators, failed or not
  bool ExternalsOk() const {
    for (const auto& x : externals)
      if (!x.ok) return false;
    return true;
  }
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

}  // namespace gvo::tools
