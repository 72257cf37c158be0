// The runner options that gvo run, sweep, compare and tune share (tools/batch/jobs.h).
#pragma once

#include <string>
#include <vector>

#include "tools/batch/jobs.h"

namespace gvo::tools {

// Reads one runner option at args[*i] (advancing *i past its value) into opt;
// false if args[*i] is not one. The options: --runner pool|parallel|slurm,
// -j N (--jobs N), --parallel-args "ARGS" (split at spaces), --sbatch-arg OPT
// (repeatable), --emit-only, --gvo EXE. Throws InputError for a missing or bad value.
bool ParseRunnerOption(const std::vector<std::string>& args, size_t* i, RunnerOptions* opt);
// The usage lines of those options.
extern const char* const kRunnerUsage;

}  // namespace gvo::tools
