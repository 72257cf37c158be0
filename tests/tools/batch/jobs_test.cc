// Jobs (tools/batch/jobs.h): a job's scenario and params, its command line, result.json and the
// manifest. runner_test.cc runs jobs through the runners.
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
#include "tests/tools/batch/jobs_fixture.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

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
}  // namespace
}  // namespace gvo::tools
