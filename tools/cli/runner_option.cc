// runner option (tools/cli)
#include "tools/cli/runner_option.h"

#include <sstream>
#include <string>

#include "sensors/common/error.h"

namespace gvo::tools {

const char* const kRunnerUsage =
    "  --runner R          pool (default: a local process pool), parallel (GNU parallel; add\n"
    "                      --parallel-args \"--sshloginfile FILE\" for several hosts) or slurm\n"
    "                      (a job array: sbatch, then squeue until it ends)\n"
    "  -j N, --jobs N      concurrent jobs on this machine (default: every core)\n"
    "  --parallel-args A   extra GNU parallel arguments, split at spaces\n"
    "  --sbatch-arg OPT    an extra #SBATCH option for the array script (repeatable)\n"
    "  --emit-only         parallel/slurm: write jobs.txt (and sweep.sbatch) and stop;\n"
    "                      run them elsewhere, then 'gvo gather DIR'\n"
    "  --gvo EXE           the gvo binary the jobs run (default: this one)\n"
    "  --fresh             run every job again; by default a job whose result.json an earlier\n"
    "                      run on this --out left, with the same job hash (build, scenario and\n"
    "                      the files it names, seed, params), is kept and not run\n"
    "  --retries N         run a job that failed for a reason that may pass (killed, crashed,\n"
    "                      lost node, internal error) up to N times more; never a bad input\n"
    "  --max-failures K    start no job once more than K failed (pool, parallel); the sweep says\n"
    "                      so and exits 1, and the same command resumes it\n"
    "  --array-tasks N     slurm: at most N array tasks (default 1000, under Slurm's default\n"
    "                      MaxArraySize), task k running jobs k, k+N, ...: fewer tasks for many\n"
    "                      short jobs (Slurm starts a task in about a second)\n";

namespace {

const char* const kRunnerOptionNames[] = {"--runner", "--jobs",  "--parallel-args", "--sbatch-arg",  "--emit-only",
                                          "--gvo",    "--fresh", "--retries",       "--max-failures", "--array-tasks"};

}  // namespace

void AddRunnerOptions(ArgParser* p, RunnerOptions* opt) {
  p->Value("--runner", &opt->runner);
  p->WholeNumber("--jobs", &opt->jobs, 0, 4096).Alias("-j", "--jobs");
  p->Value("--parallel-args", [opt](const std::string&, const std::string& text) {
    std::stringstream ss(text);
    std::string w;
    while (ss >> w) opt->parallel_args.push_back(w);
  });
  p->Value("--sbatch-arg", [opt](const std::string& as, const std::string& text) {
    if (text.find_first_of("\n\r") != std::string::npos) throw InputError(as + ": expected one line");
    opt->sbatch_args.push_back(text);
  });
  p->Flag("--emit-only", &opt->emit_only);
  p->Value("--gvo", &opt->gvo_exe);
  p->Flag("--fresh", &opt->fresh);
  p->WholeNumber("--retries", &opt->retries, 0, 100);
  p->WholeNumber("--max-failures", &opt->max_failures, 0, 100000000);
  p->WholeNumber("--array-tasks", &opt->array_tasks, 1, 1000000);
}

bool RunnerOptionGiven(const ArgParser& p, bool count_fresh) {
  for (const char* name : kRunnerOptionNames)
    if (p.Given(name) && (count_fresh || std::string(name) != "--fresh")) return true;
  return false;
}

}  // namespace gvo::tools
