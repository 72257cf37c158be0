// gvo: the one command-line tool of the test bed (DESIGN.md, "The CLI").
// Exit status: 0 success, 2 bad input, 1 internal failure.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "sensors/common/error.h"
#include "sensors/common/cleanup.h"
#include "tools/cli/commands.h"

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
    "  image-stats --stereo DIR --out DIR  the image statistics of a stereo folder (simulated\n"
    "                                     or KITTI) as the VO sees them\n"
    "  image-compare --real STATS --sim STATS[,...] --out DIR\n"
    "                                     simulated runs' image-stats against a real folder's\n"
    "  export-kitti --dataset DIR [--stride N] --out DIR\n"
    "                                     a DATASET's stereo pairs in the KITTI layout, with poses\n"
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

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  // SIGINT, SIGTERM, SIGHUP: remove the staged outputs and signal the children first
  gvo::InstallSignalCleanup();
  try {
    if (cmd == "simulate") return gvo::tools::RunSimulateCommand(args);
    if (cmd == "estimate") return gvo::tools::RunEstimateCommand(args);
    if (cmd == "evaluate") return gvo::tools::RunEvaluateCommand(args);
    if (cmd == "gnss-stats") return gvo::tools::RunGnssStatsCommand(args);
    if (cmd == "image-stats") return gvo::tools::RunImageStatsCommand(args);
    if (cmd == "image-compare") return gvo::tools::RunImageCompareCommand(args);
    if (cmd == "export-kitti") return gvo::tools::RunExportKittiCommand(args);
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
