// Jobs and runners (tools/batch/jobs.h) with the real gvo binary: the pool, GNU
// parallel on localhost, the Slurm array script (run task by task as Slurm
// would, since no Slurm controller runs under ctest), a crashed and a failed
// job, and result.json as the only interface.
#include "tools/batch/jobs.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/config/scenario.h"
#include "tools/pipeline/estimate.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

const std::string kGvo = std::string(GVO_BINARY_DIR) + "/bin/gvo";

// A 20 s kinematic drive: a job takes a fraction of a second.
const char* kTiny =
    "name: tiny\nseed: 3\nvehicle: {dynamics: kinematic}\n"
    "path: {waypoints: [[0, 0], [20, 0], [20, 10]], speed_mps: 1.5, start_wait_s: 2}\n"
    "gnss: {constellations: [gps]}\nevaluation: {segment_lengths_m: [10]}\nestimators: [doppler, tdcp]\n";

class JobsTest : public testing::ScratchDirTest {
 protected:
  std::vector<Job> Jobs(const std::string& root, const std::string& scenario, std::vector<uint64_t> seeds) {
    std::vector<Job> jobs;
    for (uint64_t s : seeds) {
      Job j;
      j.scenario = scenario;
      j.seed = s;
      j.out = Path(root + "/seed_" + std::to_string(s));
      jobs.push_back(j);
    }
    return jobs;
  }
  RunnerOptions Runner(const std::string& kind) {
    RunnerOptions o;
    o.runner = kind;
    o.gvo_exe = kGvo;
    o.jobs = 2;
    o.quiet = true;
    return o;
  }
};

// A job's params lie over each estimator's own: a labelled variant keeps the keys that set it
// apart, and the job's keys win where both set one.
TEST_F(JobsTest, AJobsParamsLieOverTheEstimatorsOwn) {
  const std::string scenario = Path("variant.yaml");
  WriteFileAtomically(scenario, std::string(kTiny).substr(0, std::string(kTiny).find("estimators:")) +
                                "estimators: [tdcp, {method: tdcp, label: still, params: {tdcp: {zupt_phase_m: 0.05, "
                                "robust_k: 3}}}]\n");
  const std::string params = Path("p.yaml");
  WriteFileAtomically(params, "tdcp: {robust_k: 2}\n");
  Job job;
  job.scenario = scenario;
  job.params = params;
  const Scenario s = JobScenario(job);
  ASSERT_EQ(s.estimators.size(), 2u);
  EXPECT_EQ(s.estimators[0].params_file, params);
  const EstimatorParams still = ParseEstimatorParams(s.estimators[1].params_yaml, "merged");
  EXPECT_EQ(still.tdcp.zupt_phase_m, 0.05);
  EXPECT_EQ(still.tdcp.robust_k, 2.0);
  // a bad key in the job's params is named in its own file
  WriteFileAtomically(params, "tdcp: {robust_kk: 2}\n");
  testing::ExpectInputError([&] { JobScenario(job); }, {"p.yaml", "robust_kk"});
  // an estimator's own params_file: merged the same way, and its own bad key named in it
  WriteFileAtomically(params, "tdcp: {robust_k: 2}\n");
  const std::string own = Path("own.yaml");
  WriteFileAtomically(own, "tdcp: {zupt_phase_m: 0.05, robust_k: 3}\n");
  WriteFileAtomically(scenario, std::string(kTiny).substr(0, std::string(kTiny).find("estimators:")) +
                                    "estimators: [{method: tdcp, label: still, params_file: own.yaml}]\n");
  const EstimatorParams from_file = ParseEstimatorParams(JobScenario(job).estimators[0].params_yaml, "merged");
  EXPECT_EQ(from_file.tdcp.zupt_phase_m, 0.05);
  EXPECT_EQ(from_file.tdcp.robust_k, 2.0);
  WriteFileAtomically(own, "tdcp: {zupt_phase_mm: 0.05}\n");
  testing::ExpectInputError([&] { JobScenario(job); }, {"own.yaml", "zupt_phase_mm"});
}

TEST_F(JobsTest, ShellQuotingSurvivesTheShell) {
  const std::string odd = "a b'c\"$HOME;`x`\\";
  // the shell gives back exactly the word
  const std::string cmd = "printf %s " + ShellQuote(odd) + " > " + ShellQuote(Path("echo.txt"));
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(ReadFileOrThrow(Path("echo.txt")), odd);
  EXPECT_EQ(ShellQuote("/plain/path-1.yaml"), "/plain/path-1.yaml");
  Job j;
  j.scenario = "s.yaml";
  j.seed = 7;
  j.params = "p q.yaml";
  j.methods = {"spp", "tdcp"};
  j.out = "o";
  EXPECT_EQ(JobCommandLine("/bin/gvo", j),
            "/bin/gvo job --scenario s.yaml --seed 7 --params 'p q.yaml' --methods spp,tdcp --out o > o/job.log 2>&1");
}

TEST_F(JobsTest, ResultJsonRoundTripsAndBadOnesNameTheKey) {
  JobResult r;
  r.scenario = "s.yaml";
  r.scenario_name = "s";
  r.scenario_hash = "00ff";
  r.seed = 4;
  r.methods.push_back({"tdcp", "tdcp", {{"ape_rmse_m", 0.25}, {"drift_50m_mean_m", NAN}}, {}});
  const std::string text = JobResultJson(r).dump(2);
  const JobResult back = ParseJobResult(text, "r.json");
  EXPECT_EQ(JobResultJson(back).dump(2), text);
  EXPECT_TRUE(std::isnan(back.methods[0].metrics.at("drift_50m_mean_m")));
  testing::ExpectInputError([] { ParseJobResult("{", "r.json"); }, {"r.json", "not JSON"});
  testing::ExpectInputError([] { ParseJobResult(R"({"format": "x"})", "r.json"); }, {"r.json", "format"});
  std::string no_seed = text;
  no_seed.replace(no_seed.find("\"seed\""), 6, "\"sead\"");
  testing::ExpectInputError([&] { ParseJobResult(no_seed, "r.json"); }, {"r.json", "seed: missing"});
}

TEST_F(JobsTest, ManifestRoundTrips) {
  const auto jobs = Jobs("j", "s.yaml", {1, 2});
  const auto back = ParseJobManifest(JobManifestJson(jobs).dump(), "jobs.json");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].out, jobs[1].out);
  EXPECT_EQ(back[1].seed, 2u);
  testing::ExpectInputError([] { ParseJobManifest(R"({"format": "gvo-jobs-1", "jobs": [{"seed": 1}]})", "jobs.json"); },
                            {"jobs.json", "jobs[0]", "scenario"});
}

// The pool and GNU parallel run the same jobs: the same result.json bytes. A
// job that aborts (fault injection, GVO_JOB_CRASH_SEED) leaves no result and is
// reported; a job whose scenario fails at run time writes status 2 and its
// message; neither touches the others.
TEST_F(JobsTest, PoolAndParallelGiveIdenticalResultsAndReportFailures) {
  const std::string scen = Write("tiny.yaml", kTiny);
  // leaves the world only when driven: an InputError inside the job
  const std::string bad = Write("leave.yaml", "name: leave\npath: {waypoints: [[0, 0], [400, 0]]}\n");
  ASSERT_EQ(setenv("GVO_JOB_CRASH_SEED", "2", 1), 0);
  std::vector<Job> pool = Jobs("pool", scen, {1, 2, 3});
  std::vector<Job> par = Jobs("par", scen, {1, 2, 3});
  pool.push_back(Jobs("pool_bad", bad, {1})[0]);
  const RunnerReport rp = RunJobs(pool, Path("pool_work"), Runner("pool"));
  const RunnerReport rq = RunJobs(par, Path("par_work"), Runner("parallel"));
  unsetenv("GVO_JOB_CRASH_SEED");
  EXPECT_EQ(rp.launched, 4u);
  EXPECT_EQ(rq.launched, 3u);
  const auto gp = GatherResults(pool), gq = GatherResults(par);
  for (size_t i : {0, 2}) {
    ASSERT_TRUE(gp[i].ok) << gp[i].failure;
    ASSERT_TRUE(gq[i].ok) << gq[i].failure;
    EXPECT_EQ(ReadFileOrThrow(pool[i].out + "/result.json"), ReadFileOrThrow(par[i].out + "/result.json"));
    ASSERT_EQ(gp[i].result.methods.size(), 2u);
    EXPECT_EQ(gp[i].result.methods[1].label, "tdcp");
    EXPECT_GT(gp[i].result.methods[1].metrics.at("ape_rmse_m"), 0.0);
    EXPECT_EQ(gp[i].result.scenario_name, "tiny");
  }
  // different seeds, different noise
  EXPECT_NE(gp[0].result.methods[1].metrics.at("ape_rmse_m"), gp[2].result.methods[1].metrics.at("ape_rmse_m"));
  for (const auto* g : {&gp, &gq}) {
    EXPECT_FALSE((*g)[1].ok);
    EXPECT_NE((*g)[1].failure.find("no result.json"), std::string::npos) << (*g)[1].failure;
  }
  EXPECT_NE(gp[1].failure.find("killed by signal 6"), std::string::npos) << gp[1].failure;  // SIGABRT
  EXPECT_FALSE(gp[3].ok);
  EXPECT_EQ(gp[3].result.status, 2);
  EXPECT_NE(gp[3].failure.find("leaves the world"), std::string::npos) << gp[3].failure;
  // GNU parallel's job log names every job, the crashed one with its signal
  const std::string log = ReadFileOrThrow(Path("par_work/joblog.tsv"));
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 4);
  EXPECT_TRUE(fs::exists(Path("par_work/jobs.txt")));
}

// The emitted Slurm array script, executed task by task with the variable
// Slurm sets, gives the jobs' results (what sbatch would run).
TEST_F(JobsTest, SlurmArrayScriptRunsEachLine) {
  const std::string scen = Write("tiny.yaml", kTiny);
  const std::vector<Job> jobs = Jobs("slurm", scen, {5, 6});
  RunnerOptions o = Runner("slurm");
  o.emit_only = true;
  o.sbatch_args = {"--time=5"};
  const RunnerReport r = RunJobs(jobs, Path("work"), o);
  EXPECT_EQ(r.launched, 0u);
  const std::string script = ReadFileOrThrow(Path("work/sweep.sbatch"));
  EXPECT_NE(script.find("#SBATCH --array=1-2\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --time=5\n"), std::string::npos);
  for (int k : {1, 2}) {
    const std::string cmd = "SLURM_ARRAY_TASK_ID=" + std::to_string(k) + " bash " + ShellQuote(Path("work/sweep.sbatch"));
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  const auto g = GatherResults(jobs);
  ASSERT_TRUE(g[0].ok) << g[0].failure;
  ASSERT_TRUE(g[1].ok) << g[1].failure;
  EXPECT_EQ(g[1].result.seed, 6u);
}

TEST_F(JobsTest, BadRunnerOptionsAndStaleResults) {
  RunnerOptions o;
  std::string why;
  o.runner = "condor";
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("pool, parallel or slurm"), std::string::npos);
  o.runner = "pool";
  o.emit_only = true;
  EXPECT_FALSE(o.IsValid(&why));
  // a result.json of another job is not taken for this one
  const std::vector<Job> jobs = Jobs("j", "other.yaml", {1});
  MakeDirectories(jobs[0].out);
  JobResult r;
  r.scenario = "some.yaml";
  r.seed = 1;
  WriteFileAtomically(jobs[0].out + "/result.json", JobResultJson(r).dump());
  const auto g = GatherResults(jobs);
  EXPECT_FALSE(g[0].ok);
  EXPECT_NE(g[0].failure.find("another job"), std::string::npos);
}

}  // namespace
}  // namespace gvo::tools
