// The runners (tools/batch/runner.h) with the real gvo binary: the pool, GNU parallel on
// localhost, the Slurm array script (run task by task as Slurm would), a crashed and a failed
// job, and result.json as the only interface.
#include "tools/batch/runner.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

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
  EXPECT_NE(script.find("#SBATCH --array=1-2%2\n"), std::string::npos);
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

// Resume: a second run on the same job folders keeps every result whose job hash matches and
// starts nothing; an edit of the scenario (a comment only) changes the hash and runs them all;
// --fresh runs them all whatever the hash.
TEST_F(JobsTest, ARunResumesFromTheResultsWhoseJobHashMatches) {
  const std::string scen = Write("tiny.yaml", kTiny);
  const std::vector<Job> jobs = Jobs("mc", scen, {1, 2, 3});
  const RunnerReport first = RunJobs(jobs, Path("work"), Runner("pool"));
  EXPECT_EQ(first.reused, 0u);
  EXPECT_EQ(first.launched, 3u);
  std::vector<std::string> bytes;
  for (const auto& j : jobs) bytes.push_back(ReadFileOrThrow(j.out + "/result.json"));
  const RunnerReport second = RunJobs(jobs, Path("work"), Runner("pool"));
  EXPECT_EQ(second.reused, 3u);
  EXPECT_EQ(second.launched, 0u);
  for (size_t i = 0; i < jobs.size(); ++i) EXPECT_EQ(ReadFileOrThrow(jobs[i].out + "/result.json"), bytes[i]);
  const nlohmann::json log = nlohmann::json::parse(ReadFileOrThrow(Path("work/runner.json")));
  EXPECT_EQ(log["reused"], 3);
  // the job hash names the build, the seed and the inputs
  const JobResult r = ParseJobResult(bytes[0], "result.json");
  EXPECT_EQ(r.build_hash, BuildHash(kGvo));
  EXPECT_EQ(r.job_hash, JobHash(jobs[0], r.build_hash));
  EXPECT_NE(JobHash(jobs[0], r.build_hash), JobHash(jobs[1], r.build_hash));
  EXPECT_NE(JobHash(jobs[0], r.build_hash), JobHash(jobs[0], "another build"));
  Write("tiny.yaml", std::string(kTiny) + "# an edit\n");
  const RunnerReport edited = RunJobs(jobs, Path("work"), Runner("pool"));
  EXPECT_EQ(edited.reused, 0u);
  EXPECT_EQ(edited.launched, 3u);
  ASSERT_EQ(edited.rerun.size(), 3u);
  EXPECT_NE(edited.rerun[0].find("job hash differs"), std::string::npos) << edited.rerun[0];
  RunnerOptions fresh = Runner("pool");
  fresh.fresh = true;
  EXPECT_EQ(RunJobs(jobs, Path("work"), fresh).launched, 3u);
}

// A params file that a scenario's estimator names is part of the job's identity.
TEST_F(JobsTest, TheJobHashCoversTheFilesTheScenarioNames) {
  const std::string p = Write("tdcp.yaml", "tdcp: {zupt_phase_m: 0.05}\n");
  const std::string scen =
      Write("named.yaml", std::string(kTiny).replace(std::string(kTiny).find("estimators: [doppler, tdcp]"), 27,
                                                     "estimators: [{method: tdcp, params_file: tdcp.yaml}]"));
  Job j = Jobs("j", scen, {1})[0];
  const std::string before = JobHash(j, "b");
  Write("tdcp.yaml", "tdcp: {zupt_phase_m: 0.04}\n");
  EXPECT_NE(JobHash(j, "b"), before);
  j.methods = {"tdcp"};
  EXPECT_NE(JobHash(j, "b"), JobHash(Jobs("j", scen, {1})[0], "b"));
}

// A result.json cut short (a crash of the file system, a copy that stopped) is not taken for a
// result: the job runs again and writes the same bytes as before.
TEST_F(JobsTest, ACorruptResultIsRunAgain) {
  const std::string scen = Write("tiny.yaml", kTiny);
  const std::vector<Job> jobs = Jobs("mc", scen, {1, 2});
  RunJobs(jobs, Path("work"), Runner("pool"));
  const std::string good = ReadFileOrThrow(jobs[1].out + "/result.json");
  WriteFileAtomically(jobs[1].out + "/result.json", good.substr(0, good.size() / 2));
  const RunnerReport r = RunJobs(jobs, Path("work"), Runner("pool"));
  EXPECT_EQ(r.reused, 1u);
  EXPECT_EQ(r.launched, 1u);
  ASSERT_EQ(r.rerun.size(), 1u);
  EXPECT_NE(r.rerun[0].find("not JSON"), std::string::npos) << r.rerun[0];
  EXPECT_EQ(ReadFileOrThrow(jobs[1].out + "/result.json"), good);
}

// --retries: a job that crashed once passes on its second attempt, and its first is recorded; a
// bad input (status 2) is not tried again.
TEST_F(JobsTest, RetriesRunATransientFailureAgainButNeverABadInput) {
  const std::string scen = Write("tiny.yaml", kTiny);
  const std::string bad = Write("leave.yaml", "name: leave\npath: {waypoints: [[0, 0], [400, 0]]}\n");
  for (const std::string kind : {"pool", "parallel"}) {
    std::vector<Job> jobs = Jobs(kind + "/mc", scen, {1, 2});
    jobs.push_back(Jobs(kind + "/bad", bad, {1})[0]);
    RunnerOptions o = Runner(kind);
    o.retries = 2;
    ASSERT_EQ(setenv("GVO_JOB_CRASH_ONCE_SEED", "2", 1), 0);
    const RunnerReport r = RunJobs(jobs, Path(kind + "/work"), o);
    unsetenv("GVO_JOB_CRASH_ONCE_SEED");
    EXPECT_EQ(r.launched, 4u) << kind;  // 3 jobs, and seed 2 once more
    ASSERT_EQ(r.retries.size(), 1u) << kind;
    EXPECT_NE(r.retries[0].find("seed_2: attempt 1: no result.json"), std::string::npos) << r.retries[0];
    const auto g = GatherResults(jobs);
    EXPECT_TRUE(g[1].ok) << g[1].failure;
    EXPECT_FALSE(g[2].ok);
    const std::string attempts = ReadFileOrThrow(jobs[1].out + "/attempts.log");
    EXPECT_EQ(attempts.rfind("attempt 1 (" + kind + "): no result.json", 0), 0u) << attempts;
    EXPECT_NE(ReadFileOrThrow(jobs[2].out + "/attempts.log").find("status 2"), std::string::npos);
  }
}

// --max-failures K: once more than K jobs failed no job starts; the unstarted ones have no log,
// and the same call without the bound resumes (what finished is kept).
TEST_F(JobsTest, MaxFailuresStopsStartingJobs) {
  const std::string scen = Write("tiny.yaml", kTiny);
  const std::string bad = Write("leave.yaml", "name: leave\npath: {waypoints: [[0, 0], [400, 0]]}\n");
  for (const std::string kind : {"pool", "parallel"}) {
    std::vector<Job> jobs = Jobs(kind + "/mc", scen, {1});
    for (const Job& b : Jobs(kind + "/bad", bad, {1, 2, 3})) jobs.push_back(b);
    for (const Job& t : Jobs(kind + "/late", scen, {4})) jobs.push_back(t);
    RunnerOptions o = Runner(kind);
    o.jobs = 1;
    o.max_failures = 1;
    const RunnerReport r = RunJobs(jobs, Path(kind + "/work"), o);
    EXPECT_TRUE(r.stopped_early) << kind;
    EXPECT_EQ(r.launched, 3u) << kind;  // the jobs that started: what has a log
    EXPECT_TRUE(fs::exists(jobs[2].out + "/job.log")) << kind;
    EXPECT_FALSE(fs::exists(jobs[3].out + "/job.log")) << kind << ": a job started after the bound";
    EXPECT_FALSE(fs::exists(jobs[4].out + "/result.json")) << kind;
    RunnerOptions resume = Runner(kind);
    const RunnerReport again = RunJobs(jobs, Path(kind + "/work"), resume);
    EXPECT_EQ(again.reused, 1u) << kind;
    EXPECT_FALSE(again.stopped_early);
    EXPECT_TRUE(GatherResults(jobs)[4].ok) << kind;
  }
}

TEST_F(JobsTest, RunnerOptionsOfTheFaultBudget) {
  RunnerOptions o;
  std::string why;
  o.retries = 101;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("--retries"), std::string::npos);
  o.retries = 0;
  o.runner = "slurm";
  o.max_failures = 3;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("--max-failures: not with --runner slurm"), std::string::npos);
}

// -j with Slurm throttles the array (`%N`); every task may be requeued when its node fails.
TEST_F(JobsTest, SlurmArrayIsThrottledAndRequeued) {
  const std::string scen = Write("tiny.yaml", kTiny);
  RunnerOptions o = Runner("slurm");
  o.emit_only = true;
  o.jobs = 3;
  RunJobs(Jobs("s", scen, {1, 2, 3, 4, 5}), Path("work"), o);
  const std::string script = ReadFileOrThrow(Path("work/sweep.sbatch"));
  EXPECT_NE(script.find("#SBATCH --array=1-5%3\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --requeue\n"), std::string::npos) << script;
  // --array-tasks 2: two tasks, each running every other job
  o.array_tasks = 2;
  o.fresh = true;
  RunJobs(Jobs("s", scen, {1, 2, 3, 4, 5}), Path("work"), o);
  const std::string two = ReadFileOrThrow(Path("work/sweep.sbatch"));
  EXPECT_NE(two.find("#SBATCH --array=1-2%3\n"), std::string::npos) << two;
  EXPECT_NE(two.find("k <= 5; k += 2"), std::string::npos) << two;
  RunnerOptions pool = Runner("pool");
  pool.array_tasks = 2;
  std::string why;
  EXPECT_FALSE(pool.IsValid(&why));
  EXPECT_NE(why.find("--array-tasks: goes with --runner slurm"), std::string::npos) << why;
}

// Past 1000 jobs (Slurm's default MaxArraySize is 1001) the array has 1000 tasks and task k runs
// lines k, k + 1000, ...; a line the node cannot read fails its task instead of passing as empty.
TEST_F(JobsTest, ALargeSlurmArrayRunsSeveralJobsATaskAndAnUnreadableLineFails) {
  const std::string scen = Write("tiny.yaml", kTiny);
  std::vector<uint64_t> seeds;
  for (uint64_t s = 1; s <= 1001; ++s) seeds.push_back(s);
  const std::vector<Job> jobs = Jobs("big", scen, seeds);
  RunnerOptions o = Runner("slurm");
  o.emit_only = true;
  o.jobs = 0;
  RunJobs(jobs, Path("work"), o);
  const std::string script = ReadFileOrThrow(Path("work/sweep.sbatch"));
  EXPECT_NE(script.find("#SBATCH --array=1-1000\n"), std::string::npos) << script;
  const std::string run = "SLURM_ARRAY_TASK_ID=1 bash " + ShellQuote(Path("work/sweep.sbatch")) + " 2> " +
                          ShellQuote(Path("task.log"));
  ASSERT_EQ(std::system(run.c_str()), 0) << ReadFileOrThrow(Path("task.log"));
  EXPECT_TRUE(GatherResults({jobs[0]})[0].ok);
  EXPECT_TRUE(GatherResults({jobs[1000]})[0].ok) << "task 1 did not run line 1001";
  EXPECT_FALSE(fs::exists(jobs[1].out + "/result.json")) << "task 1 ran line 2";
  // the job list cut short, as a node without the shared folder's file would see it
  WriteFileAtomically(Path("work/jobs.txt"), "");
  const std::string lost = "SLURM_ARRAY_TASK_ID=7 bash " + ShellQuote(Path("work/sweep.sbatch")) + " 2> " +
                           ShellQuote(Path("lost.log"));
  EXPECT_NE(std::system(lost.c_str()), 0);
  EXPECT_NE(ReadFileOrThrow(Path("lost.log")).find("line 7 of"), std::string::npos) << ReadFileOrThrow(Path("lost.log"));
}

// Emitting when every job's result is there writes no array (an empty one does not submit).
TEST_F(JobsTest, EmittingWithEveryResultThereWritesNoArray) {
  const std::string scen = Write("tiny.yaml", kTiny);
  const std::vector<Job> jobs = Jobs("e", scen, {1});
  RunJobs(jobs, Path("work"), Runner("pool"));
  RunnerOptions o = Runner("slurm");
  o.emit_only = true;
  const RunnerReport r = RunJobs(jobs, Path("work"), o);
  EXPECT_EQ(r.reused, 1u);
  EXPECT_NE(r.note.find("nothing to run"), std::string::npos) << r.note;
  EXPECT_FALSE(fs::exists(Path("work/sweep.sbatch")));
  o.retries = 1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("not with --emit-only"), std::string::npos) << why;
}

// A job in which one of the scenario's own estimators failed keeps the others' figures but is not
// done: a second run does not reuse it, and --retries runs it again. Its program is part of the
// job hash: a new build of it is another job.
TEST_F(JobsTest, AJobWhoseOwnEstimatorFailedIsNotReused) {
  const std::string prog = Write("own.sh", "#!/bin/sh\nexit 3\n");
  fs::permissions(prog, fs::perms::owner_exec, fs::perm_options::add);
  const std::string scen = Write("own.yaml", std::string(kTiny).replace(
      std::string(kTiny).find("estimators: [doppler, tdcp]"), 27,
      "estimators: [tdcp, {label: own, command: [\"{scenario_dir}/own.sh\"], output: {file: a.tum}}]"));
  const std::vector<Job> jobs = Jobs("own", scen, {1});
  RunnerOptions o = Runner("pool");
  o.retries = 1;
  const RunnerReport first = RunJobs(jobs, Path("work"), o);
  EXPECT_EQ(first.launched, 2u) << "the job was not retried";
  ASSERT_EQ(first.retries.size(), 1u);
  EXPECT_NE(first.retries[0].find("its own estimators failed: own"), std::string::npos) << first.retries[0];
  const RunnerReport second = RunJobs(jobs, Path("work"), Runner("pool"));
  EXPECT_EQ(second.reused, 0u);
  ASSERT_EQ(second.rerun.size(), 1u);
  const std::string before = JobHash(jobs[0], "b");
  Write("own.sh", "#!/bin/sh\nexit 4\n");
  EXPECT_NE(JobHash(jobs[0], "b"), before) << "the program's bytes are not in the job hash";
}

}  // namespace
}  // namespace gvo::tools
