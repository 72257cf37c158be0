// The runners that execute many jobs (tools/batch/jobs.h): the Monte Carlo of `gvo run --seeds`,
// `gvo sweep`, `gvo compare` and `gvo tune`. docs/scale_out.md describes the command lines and
// the files.
//
// Runners (RunJobs):
//   pool      a local process pool: posix_spawn of the gvo binary (`gvo job ...`),
//             `jobs` at a time (default: every core), each job's output in DIR/job.log
//   parallel  writes WORK/jobs.txt (one shell command per job) and runs GNU parallel
//             on it (`parallel --joblog WORK/joblog.tsv -j N [parallel_args] < jobs.txt`);
//             on a cluster pass `--sshloginfile FILE` (and a shared folder) in parallel_args
//   slurm     writes WORK/jobs.txt and WORK/sweep.sbatch, a job array (`--array=1-N`) whose
//             task k runs line k (and k + 1000, ... past 1000 jobs); without emit_only it submits it
//             (sbatch --parsable) and waits (squeue), cancelling it on a signal
// Then GatherResults (tools/batch/jobs.h) reads every job's result.json.
#pragma once

#include <string>
#include <vector>

#include "tools/batch/jobs.h"

namespace gvo::tools {

struct RunnerOptions {
  std::string runner = "pool";     // pool, parallel or slurm
  int jobs = 0;                    // concurrent jobs on this machine; 0: every core (pool, parallel)
  std::string gvo_exe;             // the gvo binary; "": this process's (/proc/self/exe)
  std::vector<std::string> parallel_args;  // extra GNU parallel arguments (--sshloginfile FILE, ...)
  std::vector<std::string> sbatch_args;    // extra #SBATCH lines' options (--partition=x, --time=10, ...)
  bool emit_only = false;          // parallel/slurm: write jobs.txt (and sweep.sbatch), run nothing
  bool quiet = false;              // no progress lines on stderr
  bool fresh = false;              // run every job, even one whose result an earlier run left (--fresh)
  int retries = 0;                 // runs again a job that failed for a reason that may pass (--retries N)
  int max_failures = -1;           // stop starting jobs once more than this many failed; -1: never (--max-failures K)
  int array_tasks = 1000;          // slurm: at most this many array tasks, each running every that-many-th job
  // True if usable; otherwise says why.
  bool IsValid(std::string* why) const;
};

struct RunnerReport {
  size_t jobs = 0;                  // the jobs asked for
  size_t reused = 0;                // kept from an earlier run on the output (their job hash matched)
  size_t launched = 0;              // job starts, retries included
  std::vector<std::string> retries; // "JOB_DIR: attempt N: why" for every job run again
  std::vector<std::string> rerun;   // why an earlier run's result.json was not kept
  bool stopped_early = false;       // --max-failures was exceeded: jobs were left unstarted
  double wall_s = 0.0;
  std::string note;  // e.g. "emitted WORK/jobs.txt and WORK/sweep.sbatch"
};

// Runs the jobs with the chosen runner; WORK receives jobs.txt, jobs.json
// (the manifest, ReadJobManifest) and the runner's logs. Old result.json files
// of the jobs are removed first. Throws InputError for invalid options or jobs,
// std::runtime_error when the runner itself cannot start (GNU parallel or
// sbatch missing). Failed jobs are not errors here: GatherResults reports them.
RunnerReport RunJobs(const std::vector<Job>& jobs, const std::string& work_dir, const RunnerOptions& opt);

// WORK/runner.json: what the last RunJobs on WORK did (jobs, reused, launched, retries, ...).
nlohmann::json RunnerReportJson(const RunnerReport& rep, const RunnerOptions& opt);

// The number of cores (at least 1).
int HardwareJobs();

}  // namespace gvo::tools
