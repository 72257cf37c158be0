// Monte Carlo sweeps: many seeds of one or more scenarios through a runner
// (tools/batch/jobs.h), summarised with means and 95 % Student-t confidence
// intervals (tools/batch/mc_stats.h). `gvo run SCENARIO --seeds N`, `gvo sweep
// SWEEP.yaml` and `gvo gather DIR` (docs/scale_out.md).
//
// A sweep file (YAML):
//   scenarios: [a.yaml, folder/]   # files or folders (their *.yaml), relative to the sweep file
//   seeds: 16                      # seeds 1..16; or
//   seed_list: [3, 5, 8]           # these seeds (one of the two)
//   params: p.yaml                 # optional: a `gvo estimate --params` file for every estimator
//   methods: [spp, tdcp]           # optional: estimator labels (default: the GNSS ones)
// Unknown keys, an empty list, a seed given twice, both seeds and seed_list, and
// missing files are errors naming the file, the line and the key.
//
// The output folder DIR: DIR/jobs/<scenario name>/seed_<N>/ (one job folder
// each: result.json, job.log, timing.json), DIR/jobs.txt and DIR/jobs.json (the
// job list), and DIR/summary.md + DIR/summary.json: per scenario, method and
// metric the number of completed seeds, mean and 95 % interval; failed jobs are
// listed and left out. An existing DIR is replaced only if it is an earlier
// sweep (holds jobs.json) or empty.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/batch/runner.h"

namespace gvo::tools {

struct SweepSpec {
  std::vector<std::string> scenarios;  // scenario files (folders expanded), absolute
  std::vector<uint64_t> seeds = {1};   // the seeds of every scenario
  std::string params;                  // a params file for every estimator, or ""
  std::vector<std::string> methods;    // estimator labels; empty: the GNSS ones
  // True if usable; otherwise says why.
  bool IsValid(std::string* why) const;
};

// Parses a sweep file; `base_dir` resolves its relative paths. Throws InputError.
SweepSpec ParseSweep(const std::string& text, const std::string& file, const std::string& base_dir);
SweepSpec LoadSweep(const std::string& path);

// Parses "--seeds N" (1..N) or "--seed-list a,b,c" values. Throws InputError naming `option`.
std::vector<uint64_t> SeedsUpTo(const std::string& n_text, const std::string& option);
std::vector<uint64_t> ParseSeedList(const std::string& text, const std::string& option);

// The jobs of a sweep: every scenario at every seed, in DIR/jobs/<name>/seed_<N>/
// (`jobs_root`). Reads every scenario first (InputError for a bad one, or two with one name).
std::vector<Job> PlanJobs(const SweepSpec& spec, const std::string& jobs_root);

// Refuses an output folder that exists and is neither empty nor an earlier sweep
// (holding `marker`), so a mistyped --out never mixes with other files.
void CheckSweepOutput(const std::string& dir, const std::string& marker = "jobs.json");

// The Monte Carlo summary of gathered jobs: Markdown and JSON.
std::string MonteCarloMarkdown(const std::vector<JobOutcome>& outcomes, const std::string& title);
nlohmann::json MonteCarloJson(const std::vector<JobOutcome>& outcomes);

// Runs a sweep into out_dir (runner, gather, summary). Returns the number of failed jobs.
size_t RunSweep(const SweepSpec& spec, const std::string& out_dir, const RunnerOptions& opt);

// Gathers the jobs' results into out_dir/summary.md and summary.json; returns the number
// of failed jobs (each named on stderr), counting those whose own estimators failed
// (result.json estimator_failures) though their other figures are kept.
size_t SummariseJobs(const std::vector<Job>& jobs, const std::string& out_dir, bool quiet);

}  // namespace gvo::tools
