// job command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tools/batch/jobs.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"

namespace fs = std::filesystem;

namespace gvo::tools {

namespace {

const char* const kJobUsage =
    "usage: gvo job --scenario S.yaml --seed N [--params P.yaml] [--methods a,b] --out DIR [--keep-run]\n"
    "\n"
    "Runs one job (docs/scale_out.md): the scenario at seed N (replacing its own), its GNSS\n"
    "estimators (or the listed ones; stereo methods only when listed), evaluated; writes\n"
    "DIR/result.json (identity, status, metrics) atomically, also for a failed job, and\n"
    "DIR/timing.json. --params lies over every estimator's parameters (an estimator with its\n"
    "own params keeps the keys that P does not set). --keep-run keeps the whole run folder in\n"
    "DIR/run. Exit status: the job's (0, 2 bad input, 1 internal failure).\n";

}  // namespace

int RunJobCommand(const std::vector<std::string>& args) {
  Job job;
  bool keep = false;
  ArgParser p("gvo job", kJobUsage);
  p.Value("--scenario", &job.scenario).WholeNumber("--seed", &job.seed, 0, std::numeric_limits<uint64_t>::max());
  p.Value("--params", &job.params).List("--methods", &job.methods).Value("--out", &job.out).Flag("--keep-run", &keep);
  if (!p.Parse(args)) return 0;
  const bool have_seed = p.Given("--seed");
  if (job.scenario.empty() || job.out.empty() || !have_seed)
    throw InputError("gvo job: expected --scenario S.yaml --seed N --out DIR (see --help)");
  std::string why;
  if (!job.IsValid(&why)) throw InputError(why);
  const JobResult r = RunJob(job, keep);
  if (r.status != 0) std::fprintf(stderr, "gvo job: error: %s\n", r.error.c_str());
  return r.status;
}

}  // namespace gvo::tools
