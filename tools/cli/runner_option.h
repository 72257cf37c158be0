// The runner options that gvo run, sweep, compare and tune share (tools/batch/jobs.h).
#pragma once

#include <string>
#include <vector>

#include "tools/batch/runner.h"
#include "tools/cli/args.h"

namespace gvo::tools {

// Declares the runner options on p, read into *opt: --runner pool|parallel|slurm,
// -j N (--jobs N, 0 to 4096), --parallel-args "ARGS" (split at spaces), --sbatch-arg OPT
// (repeatable, one line), --emit-only, --gvo EXE.
void AddRunnerOptions(ArgParser* p, RunnerOptions* opt);
// Whether the last p->Parse met one of them (--fresh too, unless count_fresh is false).
bool RunnerOptionGiven(const ArgParser& p, bool count_fresh = true);
// The usage lines of those options.
extern const char* const kRunnerUsage;

}  // namespace gvo::tools
