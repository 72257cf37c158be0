// Independent runs (jobs) and the runners that execute many of them: the
// Monte Carlo of `gvo run --seeds`, `gvo sweep`, `gvo compare` (and usable by
// `gvo tune`). docs/scale_out.md describes the command lines and the files.
//
// A Job is one scenario at one seed, optionally with a `gvo estimate --params`
// file laid over every estimator's parameters (a labelled variant keeps the keys
// the file does not set; tools/io/yaml_util.h OverlayYaml), and a list of methods (the
// scenario's GNSS estimators by default: stereo methods, and with them the
// camera, only when listed). `gvo job --scenario S --seed N [--params P]
// [--methods a,b] --out DIR` runs one job in its own process: simulate (the
// seed replaces the scenario's; every noise stream derives from it), estimate,
// evaluate, and write DIR/result.json atomically. result.json is the ONLY
// interface between a runner and the aggregation: it holds the job's identity,
// its exit status (0, 2 bad input, 1 internal failure; with the message) and
// the metrics of each method, and nothing that depends on the machine, the
// runner or the time, so a job of one build gives the same bytes wherever it
// runs (the build's hash is in it: BuildHash). (The wall time of the job goes
// to DIR/timing.json.)
//
// The runners that execute many jobs are in tools/batch/runner.h; then GatherResults reads
// every job's result.json: a job without one (it crashed or never ran) or with a non-zero
// status is a failure, listed, and left out of every statistic.
//
// Metrics (all in metres, lower is better): for each segment length L of the
// scenario's evaluation, drift_<L>m_mean_m and drift_<L>m_max_m (segment drift,
// tools/eval/metrics.h), ape_rmse_m, final_drift_m and drift_from_start_max_m.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gvo::tools {

struct Scenario;

struct Job {
  std::string scenario;              // the scenario file (absolute once planned)
  uint64_t seed = 1;                 // replaces the scenario's seed
  std::string params;                // a `gvo estimate --params` file for every estimator, or "" (the scenario's own)
  std::vector<std::string> methods;  // estimator labels or methods of the scenario; empty: its GNSS estimators
  std::string out;                   // the job folder (receives result.json, job.log, timing.json)
  // True if usable; otherwise says why.
  bool IsValid(std::string* why) const;
};

// The arguments after the binary for one job: {"job", "--scenario", ..., "--out", DIR}.
std::vector<std::string> JobArgs(const Job& job);
// The job as one shell command line (POSIX quoting): `EXE job ... > DIR/job.log 2>&1`.
std::string JobCommandLine(const std::string& gvo_exe, const Job& job);
// Single-quotes a word for a POSIX shell.
std::string ShellQuote(const std::string& word);

struct MethodMetrics {
  std::string label, method;
  std::map<std::string, double> metrics;  // metric name -> value (m); NaN written as null
  // "drift_<L>m" -> the error of every segment of that length (m), for pooling across jobs
  // (gvo tune); optional in result.json ("segments_m")
  std::map<std::string, std::vector<double>> segments_m;
};

struct JobResult {
  // identity
  std::string scenario;       // the file, as the job was given it
  std::string scenario_name;  // the scenario's `name`
  std::string scenario_hash;  // FNV-1a 64 of the scenario file, hex
  uint64_t seed = 0;
  std::string params;         // the params file as given, or ""
  std::string params_hash;    // FNV-1a 64 of the params file, hex, or ""
  std::string build_hash;     // BuildHash of the gvo that ran the job ("" in files before it)
  std::string job_hash;       // JobHash: what a resumed run compares ("" in files before it)
  // outcome
  int status = 0;             // 0 ok, 2 bad input, 1 internal failure
  std::string error;          // the message when status != 0
  std::vector<MethodMetrics> methods;
  // the scenario's own estimators (tools/pipeline/external.h) that failed in a job that went
  // on without them: label -> why (result.json "estimator_failures", only when there are any)
  std::map<std::string, std::string> estimator_failures;
};

// The scenario a job runs: the file read, the seed, the methods and the params
// file applied. Throws InputError (an unknown method, no GNSS estimator left).
Scenario JobScenario(const Job& job);

// This process's executable (/proc/self/exe). Throws std::runtime_error when it cannot be told.
std::string SelfExecutable();
// The file that a program name starts: the name itself when it holds a '/', else the first
// executable of that name in PATH; "" when there is none.
std::string FindProgram(const std::string& name);
// Appends one field to a text that is then hashed, with its length in front, so that no two
// different lists of fields make one text (job hashes, the tune's score keys).
void AppendHashField(std::string* text, const std::string& field);

// The build that runs a job: FNV-1a 64 of the executable's bytes, hex. The project's libraries
// are linked in statically, so this names the code; "" if the file cannot be read.
std::string BuildHash(const std::string& exe);
// BuildHash of this process's executable (/proc/self/exe), computed once.
std::string SelfBuildHash();

// A job's identity, for resuming a sweep (tools/batch/runner.h): FNV-1a 64, hex, over the build
// hash, the seed, the methods, the bytes of the scenario file, of the params file, and of every
// file the scenario names (its estimators' params files, the navigation or TLE file, a poses
// file). Two jobs with one hash write the same result.json. A scenario that does not read
// hashes its own bytes only (the job then fails, and a failure is never reused).
std::string JobHash(const Job& job, const std::string& build_hash);

// JobHash for many jobs of few scenarios: a scenario's part (its file and the files it names) is
// read once per scenario file.
class JobHasher {
 public:
  explicit JobHasher(std::string build_hash) : build_hash_(std::move(build_hash)) {}
  std::string Hash(const Job& job);

 private:
  std::string build_hash_;
  std::map<std::string, std::string> scenario_part_, params_part_;
};

// Runs one job in this process and writes job.out/result.json (also for a
// failure: status and message). Returns the result; never throws for a failure
// of the job itself (only when result.json cannot be written).
JobResult RunJob(const Job& job, bool keep_run = false);

nlohmann::json JobResultJson(const JobResult& r);
// Parses a result.json text; throws InputError naming `file` and the key.
JobResult ParseJobResult(const std::string& text, const std::string& file);

struct JobOutcome {
  Job job;
  bool ok = false;
  JobResult result;     // valid when ok (and when a failed job wrote one)
  std::string failure;  // why not ok: "no result.json (...)" or the job's message
};

// The manifest WORK/jobs.json: the job list, so that `gvo gather WORK` can
// collect results after an emitted job list ran elsewhere.
nlohmann::json JobManifestJson(const std::vector<Job>& jobs);
std::vector<Job> ParseJobManifest(const std::string& text, const std::string& file);

// Reads each job's result.json (never throws for a missing or unreadable one:
// that job is a failure).
std::vector<JobOutcome> GatherResults(const std::vector<Job>& jobs);

}  // namespace gvo::tools
