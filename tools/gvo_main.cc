#include <algorithm>
// gvo: the one command-line tool of the test bed (DESIGN.md, "The CLI").
// Exit status: 0 success, 2 bad input, 1 internal failure.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "sensors/common/error.h"
#include "tools/compare.h"
#include "tools/estimate.h"
#include "tools/evaluate.h"
#include "tools/gnss_compare.h"
#include "tools/gnss_stats.h"
#include "tools/paper_report.h"
#include "tools/run.h"
#include "tools/jobs.h"
#include "tools/scenario.h"
#include "tools/sweep.h"
#include "tools/simulate.h"
#include "tools/tune.h"

namespace {

constexpr const char* kUsage =
    "usage: gvo <command> [options]\n"
    "\n"
    "commands:\n"
    "  simulate SCENARIO.yaml --out DIR   simulate a scenario and write a DATASET folder\n"
    "  estimate (--dataset DIR | --obs F --nav F) --method M --out DIR\n"
    "                                     run spp, doppler, tdcp or tdcp_batch on RINEX\n"
    "  evaluate --estimate DIR [--estimate DIR ...] --truth (DATASET|FILE) --out DIR\n"
    "                                     score estimates against a ground truth\n"
    "  gnss-stats (--obs F --nav F | --dataset DIR) [--truth T] --out DIR\n"
    "                                     tracking and carrier-phase quality of a GNSS log\n"
    "  gnss-compare --real STATS --sim STATS[,...] --out DIR\n"
    "                                     simulated runs' gnss-stats against a real log's\n"
    "  run [SCENARIO.yaml|FOLDER ...] [--out DIR]\n"
    "                                     simulate, estimate, evaluate and report (the main job;\n"
    "                                     no argument: the default scenario; --seeds N: Monte Carlo)\n"
    "  compare --baseline A --candidate B.yaml [SCENARIO|FOLDER ...] --out DIR\n"
    "                                     regression gate: paired statistics over seeds, exit 1\n"
    "                                     on a regression\n"
    "  sweep SWEEP.yaml --out DIR         many scenarios x seeds through a runner (pool, GNU\n"
    "                                     parallel, Slurm); means and confidence intervals\n"
    "  gather DIR                         summarise a sweep whose job list ran elsewhere\n"
    "  job --scenario S --seed N --out DIR\n"
    "                                     one job of a sweep (writes DIR/result.json)\n"
    "  paper-report RUNS ... --out DIR    the paper's tables and figures from `gvo run` folders\n"
    "  tune SPACE.yaml --out DIR          search estimator parameters on simulated scenarios\n"
    "\n"
    "Run 'gvo <command> --help' for a command's options.\n";

constexpr const char* kSimulateUsage =
    "usage: gvo simulate SCENARIO.yaml --out DIR [--quiet]\n"
    "\n"
    "Simulates the scenario and writes DIR/gnss/obs.rnx, DIR/gnss/nav.rnx (RINEX 3.03),\n"
    "DIR/truth.csv, DIR/meta.yaml and, when the vehicle runs in MuJoCo, DIR/sim/world.xml\n"
    "(open it with mujoco-simulate). DIR is replaced whole, or left untouched on error.\n"
    "Warnings (the vehicle tipped over, got stuck, left the world) go to stderr and meta.yaml.\n"
    "  --out DIR   output folder (required)\n"
    "  --quiet     print nothing on success\n";

int Simulate(const std::vector<std::string>& args) {
  std::string scenario_path, out;
  bool quiet = false;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      std::cout << kSimulateUsage;
      return 0;
    } else if (args[i] == "--out") {
      if (i + 1 >= args.size()) throw gvo::InputError("--out: expected a folder after --out");
      out = args[++i];
    } else if (args[i] == "--quiet") {
      quiet = true;
    } else if (!args[i].empty() && args[i][0] == '-') {
      throw gvo::InputError(args[i] + ": unknown option of 'gvo simulate'; expected --out DIR or --quiet");
    } else if (scenario_path.empty()) {
      scenario_path = args[i];
    } else {
      throw gvo::InputError(args[i] + ": unexpected argument; 'gvo simulate' takes one scenario file");
    }
  }
  if (scenario_path.empty()) throw gvo::InputError("gvo simulate: expected a scenario file (see --help)");
  if (out.empty()) throw gvo::InputError("gvo simulate: expected --out DIR (see --help)");
  const gvo::tools::Scenario scenario = gvo::tools::LoadScenario(scenario_path);
  const gvo::tools::Simulation sim = gvo::tools::RunSimulation(scenario);
  gvo::tools::DatasetWriteStats ws;
  gvo::tools::WriteDataset(out, sim, &ws);
  if (!quiet) {
    std::fprintf(stderr, "gvo simulate: %s: %zu epochs, %.1f s, %.1f m path, emulation %.1f ms -> %s\n",
                 scenario.name.c_str(), sim.gnss.obs.epochs.size(), sim.duration_s, sim.path_length_m,
                 sim.emulate_ms, out.c_str());
    if (sim.physics())
      std::fprintf(stderr, "gvo simulate: physics %.2f s (%.0fx real time), cross-track RMS %.3f m\n",
                   sim.physics_ms / 1000.0, sim.ugv.realtime_factor, sim.ugv.cross_track_rms_m);
    if (scenario.camera.enabled && scenario.camera.in_memory)
      std::fprintf(stderr, "gvo simulate: camera.in_memory: no stereo pair rendered or written (gvo run hands "
                           "them to VO in memory); stereo/ holds calib.yaml and frames.csv\n");
    if (ws.stereo_frames > 0)
      std::fprintf(stderr, "gvo simulate: stereo %ld pairs, rendering %.2f s (%.1f pairs/s), PNG %.2f s; GL %s\n",
                   ws.stereo_frames, ws.render_s, ws.stereo_frames / std::max(ws.render_s, 1e-9), ws.png_s,
                   ws.gl.c_str());
  }
  for (const auto& w : sim.ugv.warnings) std::fprintf(stderr, "gvo simulate: WARNING: %s\n", w.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  try {
    if (cmd == "simulate") return Simulate(args);
    if (cmd == "estimate") return gvo::tools::RunEstimateCommand(args);
    if (cmd == "evaluate") return gvo::tools::RunEvaluateCommand(args);
    if (cmd == "gnss-stats") return gvo::tools::RunGnssStatsCommand(args);
    if (cmd == "gnss-compare") return gvo::tools::RunGnssCompareCommand(args);
    if (cmd == "run") return gvo::tools::RunRunCommand(args);
    if (cmd == "paper-report") return gvo::tools::RunPaperReportCommand(args);
    if (cmd == "tune") return gvo::tools::RunTuneCommand(args);
    if (cmd == "compare") return gvo::tools::RunCompareCommand(args);
    if (cmd == "sweep") return gvo::tools::RunSweepCommand(args);
    if (cmd == "gather") return gvo::tools::RunGatherCommand(args);
    if (cmd == "job") return gvo::tools::RunJobCommand(args);
    std::cerr << "gvo: unknown command '" << cmd << "'\n" << kUsage;
    return 2;
  } catch (const gvo::InputError& e) {
    std::cerr << "gvo " << cmd << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gvo " << cmd << ": internal error: " << e.what() << "\n";
    return 1;
  }
}
