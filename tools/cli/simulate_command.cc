// simulate command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"

#include <algorithm>
#include <cstdio>
#include <iostream>

#include "sensors/common/error.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace gvo::tools {

namespace {

constexpr const char* kSimulateUsage =
    "usage: gvo simulate SCENARIO.yaml --out DIR [--quiet]\n"
    "\n"
    "Simulates the scenario and writes DIR/gnss/obs.rnx, DIR/gnss/nav.rnx (RINEX 3.03),\n"
    "DIR/truth.csv, DIR/meta.yaml and, when the vehicle runs in MuJoCo, DIR/sim/world.xml\n"
    "(open it with mujoco-simulate). DIR is replaced whole, or left untouched on error.\n"
    "Warnings (the vehicle tipped over, got stuck, left the world) go to stderr and meta.yaml.\n"
    "  --out DIR   output folder (required)\n"
    "  --quiet     print nothing on success\n";

}  // namespace

int RunSimulateCommand(const std::vector<std::string>& args) {
  std::string scenario_path, out;
  bool quiet = false;
  ArgParser p("gvo simulate", kSimulateUsage);
  p.Positional(&scenario_path, "one scenario file").Value("--out", &out).Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  if (scenario_path.empty()) throw InputError("gvo simulate: expected a scenario file (see --help)");
  if (out.empty()) throw InputError("gvo simulate: expected --out DIR (see --help)");
  const Scenario scenario = LoadScenario(scenario_path);
  const Simulation sim = RunSimulation(scenario);
  DatasetWriteStats ws;
  WriteDataset(out, sim, &ws);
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

}  // namespace gvo::tools
