// runner option (tools/cli)
#include "tools/cli/runner_option.h"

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

namespace gvo::tools {

const char* const kRunnerUsage =
    "  --runner R          pool (default: a local process pool), parallel (GNU parallel; add\n"
    "                      --parallel-args \"--sshloginfile FILE\" for several hosts) or slurm\n"
    "                      (a job array through sbatch --wait)\n"
    "  -j N, --jobs N      concurrent jobs on this machine (default: every core)\n"
    "  --parallel-args A   extra GNU parallel arguments, split at spaces\n"
    "  --sbatch-arg OPT    an extra #SBATCH option for the array script (repeatable)\n"
    "  --emit-only         parallel/slurm: write jobs.txt (and sweep.sbatch) and stop;\n"
    "                      run them elsewhere, then 'gvo gather DIR'\n"
    "  --gvo EXE           the gvo binary the jobs run (default: this one)\n";

bool ParseRunnerOption(const std::vector<std::string>& args, size_t* i, RunnerOptions* opt) {
  const std::string& a = args[*i];
  auto value = [&]() -> std::string {
    if (*i + 1 >= args.size()) throw InputError(a + ": expected a value after " + a);
    return args[++*i];
  };
  if (a == "--runner") {
    opt->runner = value();
  } else if (a == "-j" || a == "--jobs") {
    const std::string v = value();
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n < 0 || n > 4096) throw InputError(a + ": expected 0 to 4096 jobs, got '" + v + "'");
    opt->jobs = static_cast<int>(n);
  } else if (a == "--parallel-args") {
    std::stringstream ss(value());
    std::string w;
    while (ss >> w) opt->parallel_args.push_back(w);
  } else if (a == "--sbatch-arg") {
    const std::string v = value();
    if (v.find_first_of("\n\r") != std::string::npos) throw InputError("--sbatch-arg: expected one line");
    opt->sbatch_args.push_back(v);
  } else if (a == "--emit-only") {
    opt->emit_only = true;
  } else if (a == "--gvo") {
    opt->gvo_exe = value();
  } else {
    return false;
  }
  return true;
}

}  // namespace gvo::tools
