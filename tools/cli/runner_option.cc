// runner option (tools/cli)
#include "tools/cli/runner_option.h"

#include <sstream>

#include "sensors/common/error.h"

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

namespace {

const char* const kRunnerOptionNames[] = {"--runner", "--jobs", "--parallel-args", "--sbatch-arg", "--emit-only",
                                          "--gvo"};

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
}

bool RunnerOptionGiven(const ArgParser& p) {
  for (const char* name : kRunnerOptionNames)
    if (p.Given(name)) return true;
  return false;
}

}  // namespace gvo::tools
