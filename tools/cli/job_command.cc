// job command (tools/cli)
#include "tools/cli/commands.h"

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
    "DIR/timing.json. --params replaces every estimator's parameters. --keep-run keeps the\n"
    "whole run folder in DIR/run. Exit status: the job's (0, 2 bad input, 1 internal failure).\n";

}  // namespace

int RunJobCommand(const std::vector<std::string>& args) {
  Job job;
  bool keep = false, have_seed = false;
  for (size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw InputError(args[i] + ": expected a value");
      return args[++i];
    };
    if (args[i] == "--help" || args[i] == "-h") {
      std::cout << kJobUsage;
      return 0;
    } else if (args[i] == "--scenario") {
      job.scenario = value();
    } else if (args[i] == "--seed") {
      const std::string v = value();
      char* end = nullptr;
      errno = 0;
      const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || v[0] == '-' || *end != '\0' || errno != 0)
        throw InputError("--seed: expected a whole number >= 0, got '" + v + "'");
      job.seed = n;
      have_seed = true;
    } else if (args[i] == "--params") {
      job.params = value();
    } else if (args[i] == "--methods") {
      std::stringstream ss(value());
      std::string m;
      while (std::getline(ss, m, ',')) job.methods.push_back(m);
    } else if (args[i] == "--out") {
      job.out = value();
    } else if (args[i] == "--keep-run") {
      keep = true;
    } else {
      throw InputError(args[i] + ": unknown argument of 'gvo job' (see --help)");
    }
  }
  if (job.scenario.empty() || job.out.empty() || !have_seed)
    throw InputError("gvo job: expected --scenario S.yaml --seed N --out DIR (see --help)");
  std::string why;
  if (!job.IsValid(&why)) throw InputError(why);
  const JobResult r = RunJob(job, keep);
  if (r.status != 0) std::fprintf(stderr, "gvo job: error: %s\n", r.error.c_str());
  return r.status;
}

}  // namespace gvo::tools
