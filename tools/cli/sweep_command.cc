// sweep command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"
#include "tools/cli/runner_option.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "tools/batch/sweep.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/output_lock.h"
#include "tools/io/csv.h"
#include "tools/pipeline/estimate.h"
#include "tools/batch/mc_stats.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"
#include "tools/io/yaml_util.h"

namespace fs = std::filesystem;

namespace gvo::tools {

namespace {

const char* const kSweepUsage =
    "usage: gvo sweep SWEEP.yaml --out DIR [runner options]\n"
    "\n"
    "Runs every scenario of the sweep file at every seed as independent jobs\n"
    "(docs/scale_out.md) and writes DIR/summary.md: mean and 95 % confidence interval\n"
    "per scenario, method and metric. Exit 1 when a job failed (listed, left out).\n";

const char* const kGatherUsage =
    "usage: gvo gather DIR\n"
    "\n"
    "Reads DIR/jobs.json and every job's result.json and writes DIR/summary.md and\n"
    "DIR/summary.json, as 'gvo sweep' does: for a job list emitted with --emit-only\n"
    "and run elsewhere (GNU parallel, Slurm). Exit 1 when a job failed.\n";

}  // namespace

int RunSweepCommand(const std::vector<std::string>& args) {
  std::string file, out;
  RunnerOptions opt;
  ArgParser p("gvo sweep", std::string(kSweepUsage) + kRunnerUsage);
  p.Positional(&file, "one sweep file").Value("--out", &out).Flag("--quiet", &opt.quiet);
  AddRunnerOptions(&p, &opt);
  if (!p.Parse(args)) return 0;
  if (file.empty() || out.empty()) throw InputError("gvo sweep: expected SWEEP.yaml and --out DIR (see --help)");
  std::string why;
  if (!opt.IsValid(&why)) throw InputError(why);
  return RunSweep(LoadSweep(file), out, opt) == 0 ? 0 : 1;
}

int RunGatherCommand(const std::vector<std::string>& args) {
  std::string dir;
  bool quiet = false;
  ArgParser p("gvo gather", kGatherUsage);
  p.Positional(&dir, "one folder").Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  if (dir.empty()) throw InputError("gvo gather: expected a sweep folder (see --help)");
  const std::string manifest = dir + "/jobs.json";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) throw InputError(manifest + ": missing; expected the folder of a sweep");
  const OutputLock lock(dir);  // not while a sweep still writes there
  const std::vector<Job> jobs = ParseJobManifest(ReadFileOrThrow(manifest), manifest);
  return SummariseJobs(jobs, dir, quiet) == 0 ? 0 : 1;
}

}  // namespace gvo::tools
