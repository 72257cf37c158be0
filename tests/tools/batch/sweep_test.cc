// Sweep files, job planning and the Monte Carlo summary (tools/batch/sweep.h).
#include "tools/batch/sweep.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

const char* kTiny =
    "name: tiny\nseed: 3\nvehicle: {dynamics: kinematic}\n"
    "path: {waypoints: [[0, 0], [20, 0], [20, 10]], speed_mps: 1.5, start_wait_s: 2}\n"
    "gnss: {constellations: [gps]}\nevaluation: {segment_lengths_m: [10]}\nestimators: [doppler, tdcp]\n";

class SweepTest : public testing::ScratchDirTest {};

TEST_F(SweepTest, ParsesAndPlans) {
  Write("s/a.yaml", kTiny);
  Write("s/b.yaml", std::string(kTiny).replace(6, 4, "tin2"));
  Write("p.yaml", "tdcp: {window_s: 5}\n");
  const SweepSpec spec = ParseSweep("scenarios: [s]\nseed_list: [4, 9]\nparams: p.yaml\nmethods: [tdcp]\n", "sw.yaml", Path(""));
  ASSERT_EQ(spec.scenarios.size(), 2u);
  EXPECT_EQ(spec.seeds, (std::vector<uint64_t>{4, 9}));
  EXPECT_EQ(spec.params, fs::absolute(Path("p.yaml")).lexically_normal().string());
  const std::vector<Job> jobs = PlanJobs(spec, Path("out/jobs"));
  ASSERT_EQ(jobs.size(), 4u);
  EXPECT_EQ(jobs[3].out, fs::absolute(Path("out/jobs/tin2/seed_9")).lexically_normal().string());
  EXPECT_EQ(jobs[3].methods, (std::vector<std::string>{"tdcp"}));
  EXPECT_EQ(ParseSweep("scenarios: s/a.yaml\nseeds: 3\n", "sw.yaml", Path("")).seeds, (std::vector<uint64_t>{1, 2, 3}));
}

TEST_F(SweepTest, BadSweepFilesNameTheKey) {
  Write("a.yaml", kTiny);
  const std::string d = Path("");
  testing::ExpectInputError([&] { ParseSweep("scenarios: [a.yaml]\nseeds: 3\nsede: 1\n", "sw.yaml", d); },
                            {"sw.yaml", "sede"});
  testing::ExpectInputError([&] { ParseSweep("seeds: 3\n", "sw.yaml", d); }, {"sw.yaml", "scenarios: missing"});
  testing::ExpectInputError([&] { ParseSweep("scenarios: [nope.yaml]\n", "sw.yaml", d); },
                            {"sw.yaml:1", "scenarios", "nope.yaml", "no such scenario"});
  testing::ExpectInputError([&] { ParseSweep("scenarios: [a.yaml]\nseeds: 0\n", "sw.yaml", d); }, {"sw.yaml:2", "seeds"});
  testing::ExpectInputError([&] { ParseSweep("scenarios: [a.yaml]\nseed_list: [1, 2, 1]\n", "sw.yaml", d); },
                            {"sw.yaml:2", "seed_list[2]", "twice"});
  testing::ExpectInputError([&] { ParseSweep("scenarios: [a.yaml]\nseeds: 2\nseed_list: [1]\n", "sw.yaml", d); },
                            {"sw.yaml", "not both"});
  testing::ExpectInputError([&] { ParseSweep("scenarios: [a.yaml]\nparams: none.yaml\n", "sw.yaml", d); },
                            {"sw.yaml:2", "params", "no such parameters file"});
  testing::ExpectInputError([&] { ParseSweep("scenarios: [a.yaml]\nseed_list: [x]\n", "sw.yaml", d); },
                            {"sw.yaml:2", "seed_list[0]"});
  // two scenarios with one name
  Write("b.yaml", kTiny);
  testing::ExpectInputError([&] { PlanJobs(ParseSweep("scenarios: [a.yaml, b.yaml]\n", "sw.yaml", d), Path("o")); },
                            {"b.yaml", "name 'tiny'"});
  // an unknown method or a bad params file fails when planned, not in every job
  testing::ExpectInputError([&] { PlanJobs(ParseSweep("scenarios: [a.yaml]\nmethods: [tdcq]\n", "sw.yaml", d), Path("o")); },
                            {"a.yaml", "no estimator 'tdcq'", "doppler, tdcp"});
  Write("bad_params.yaml", "tdcp: {window_s: -1}\n");
  testing::ExpectInputError([&] { PlanJobs(ParseSweep("scenarios: [a.yaml]\nparams: bad_params.yaml\n", "sw.yaml", d), Path("o")); },
                            {"bad_params.yaml", "window_s"});
  EXPECT_THROW(SeedsUpTo("0", "--seeds"), InputError);
  EXPECT_THROW(ParseSeedList("1,,2", "--seed-list"), InputError);
}

TEST_F(SweepTest, SummaryGivesMeansAndIntervalsAndListsFailures) {
  std::vector<JobOutcome> outcomes;
  const double ape[] = {1.0, 2.0, 3.0, 4.0, 5.0};
  for (int k = 0; k < 6; ++k) {
    JobOutcome o;
    o.job.scenario = "/x/tiny.yaml";
    o.job.seed = k + 1;
    if (k == 5) {
      o.failure = "no result.json: the job crashed";
    } else {
      o.ok = true;
      o.result.scenario_name = "tiny";
      o.result.seed = k + 1;
      o.result.methods.push_back({"tdcp", "tdcp", {{"ape_rmse_m", ape[k]}}, {}});
    }
    outcomes.push_back(o);
  }
  const std::string md = MonteCarloMarkdown(outcomes, "MC");
  // mean 3, s = sqrt(2.5), t_{0.975,4} = 2.776 (NIST table, mc_stats_test): 3 +- 1.963
  EXPECT_NE(md.find("| ape_rmse_m | 3.000 [1.037, 4.963] (n=5) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| tiny.yaml | 6 | no result.json: the job crashed |"), std::string::npos) << md;
  EXPECT_NE(md.find("6 jobs, 5 completed, 1 failed"), std::string::npos);
  const nlohmann::json j = MonteCarloJson(outcomes);
  EXPECT_EQ(j["cells"][0]["n"], 5);
  EXPECT_EQ(j["failed"].size(), 1u);
}

// `gvo run SCENARIO --seeds N` end to end through the pool; `gvo gather` gives the same summary.
TEST_F(SweepTest, RunSeedsAndGather) {
  const std::string scen = Write("tiny.yaml", kTiny);
  const auto r = testing::RunGvo("run " + scen + " --seeds 3 -j 2 --quiet --out " + Path("mc"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string md = ReadFileOrThrow(Path("mc/summary.md"));
  EXPECT_NE(md.find("3 jobs, 3 completed, 0 failed"), std::string::npos) << md;
  EXPECT_NE(md.find("(n=3)"), std::string::npos);
  EXPECT_TRUE(fs::exists(Path("mc/jobs/tiny/seed_2/result.json")));
  fs::remove(Path("mc/summary.md"));
  const auto g = testing::RunGvo("gather --quiet " + Path("mc"));
  ASSERT_EQ(g.status, 0) << g.output;
  EXPECT_EQ(ReadFileOrThrow(Path("mc/summary.md")), md);
  // a folder that is not an earlier sweep is refused before anything runs
  Write("other/keep.txt", "x");
  const auto bad = testing::RunGvo("run " + scen + " --seeds 2 --out " + Path("other"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("not an earlier output"), std::string::npos) << bad.output;
  const auto bad_sweep = testing::RunGvo("sweep " + Write("sw.yaml", "scenarios: [tiny.yaml]\nseedz: 2\n") + " --out " + Path("s"));
  EXPECT_EQ(bad_sweep.status, 2);
  EXPECT_NE(bad_sweep.output.find("sw.yaml:2: seedz"), std::string::npos) << bad_sweep.output;
  EXPECT_FALSE(fs::exists(Path("s")));
}

}  // namespace
}  // namespace gvo::tools
