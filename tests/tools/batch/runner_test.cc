// The runners (tools/batch/runner.h) with the real gvo binary: the pool, GNU parallel on
// localhost, the Slurm array script (run task by task as Slurm would), a crashed and a failed
// job, and result.json as the only interface.
#include "tools/batch/runner.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"
#include "tests/tools/batch/jobs_fixture.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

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
