// The regression gate (tools/batch/compare.h): the paired decision on synthetic
// results, Holm's procedure against a published example, 20 null comparisons that
// must give no verdict, and `gvo compare` end to end on the scenarios/ci suite: it flags a
// deliberately degraded estimator (TDCP with its robust cost and its Doppler
// slip test off, on a drive with undetected cycle slips injected) and passes
// the unchanged one; bad input exits 2.
#include "tools/batch/compare.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

const std::string kCi = std::string(GVO_SOURCE_DIR) + "/scenarios/ci";

JobResult Result(const std::string& name, uint64_t seed, double ape, double drift) {
  JobResult r;
  r.scenario = name + ".yaml";
  r.scenario_name = name;
  r.scenario_hash = "abc";
  r.seed = seed;
  r.methods.push_back({"tdcp", "tdcp", {{"ape_rmse_m", ape}, {"drift_50m_mean_m", drift}}, {}});
  return r;
}

class CompareTest : public testing::ScratchDirTest {};

TEST_F(CompareTest, PairedDecision) {
  std::vector<JobResult> base, worse, noisy, worse_ape;
  for (uint64_t s = 1; s <= 6; ++s) {
    const double drift = 0.10 + 0.01 * s;
    base.push_back(Result("a", s, 0.20, drift));
    // the primary metric (drift_50m_mean_m) 30 % worse on every seed: beyond the 3 % tolerance, p near 0
    worse.push_back(Result("a", s, 0.20, 1.3 * drift));
    // +-0.05 alternating: mean 0, no regression
    noisy.push_back(Result("a", s, 0.20, drift + (s % 2 ? 0.05 : -0.05)));
    // only the secondary metric worse: reported, does not gate
    worse_ape.push_back(Result("a", s, 1.3 * 0.20, drift));
  }
  CompareOptions opt;
  const Comparison w = CompareResults(base, worse, {}, {}, opt);
  ASSERT_EQ(w.metrics.size(), 2u);
  EXPECT_EQ(w.metrics[0].metric, "ape_rmse_m");
  EXPECT_FALSE(w.metrics[0].primary);
  EXPECT_EQ(w.metrics[0].verdict, "same");  // identical
  EXPECT_TRUE(w.metrics[1].primary);
  EXPECT_EQ(w.metrics[1].verdict, "regression");
  EXPECT_EQ(w.metrics[1].paired.n_pos, 6u);
  EXPECT_NEAR(w.metrics[1].paired.sign_p, 2.0 / 64.0, 1e-12);
  EXPECT_LT(w.metrics[1].p, 1e-9);  // nearly the same ratio on every pair
  EXPECT_TRUE(w.Regressed());
  const Comparison n = CompareResults(base, noisy, {}, {}, opt);
  EXPECT_EQ(n.metrics[1].verdict, "same");
  EXPECT_GT(n.metrics[1].p, 0.3);
  EXPECT_FALSE(n.Regressed());
  const Comparison a = CompareResults(base, worse_ape, {}, {}, opt);
  EXPECT_EQ(a.metrics[0].verdict, "regression");
  EXPECT_FALSE(a.Regressed());
  EXPECT_NE(ComparisonMarkdown(a, "A", "B").find("| secondary | regression (secondary) |"), std::string::npos);
  CompareOptions every = opt;  // --primary all: every metric gates
  every.primary = {"all"};
  EXPECT_TRUE(CompareResults(base, worse_ape, {}, {}, every).Regressed());
  // the candidate better by 30 %: an improvement, not a regression
  const Comparison b = CompareResults(worse, base, {}, {}, opt);
  EXPECT_EQ(b.metrics[1].verdict, "improvement");
  EXPECT_FALSE(b.Regressed());
  // a job that only the candidate failed is a regression; one the baseline failed is left out
  std::vector<JobResult> five(base.begin(), base.begin() + 5);
  const Comparison f = CompareResults(base, five, {"a seed 6: no result.json"}, {}, opt);
  EXPECT_EQ(f.candidate_only_failures, 1u);
  EXPECT_TRUE(f.Regressed());
  EXPECT_EQ(f.metrics[0].n, 5u);
  const Comparison g = CompareResults(five, five, {"a seed 6: no result.json"}, {"a seed 6: crashed"}, opt);
  EXPECT_FALSE(g.Regressed());
  EXPECT_EQ(g.failed.size(), 2u);
  // a scenario changed since the baseline
  std::vector<JobResult> changed = base;
  changed[0].scenario_hash = "def";
  testing::ExpectInputError([&] { CompareResults(base, changed, {}, {}, opt); }, {"a.yaml", "changed since the baseline"});
  const std::string md = ComparisonMarkdown(w, "A.yaml", "B.yaml");
  EXPECT_NE(md.find("**REGRESSION**"), std::string::npos);
  EXPECT_NE(md.find("| tdcp | drift_50m_mean_m | 6 |"), std::string::npos) << md;
  // the candidate no longer measures the primary metric on one seed (no segment evaluated): a
  // regression, though the other seeds are unchanged
  std::vector<JobResult> nan_one = base;
  nan_one[2].methods[0].metrics["drift_50m_mean_m"] = std::nan("");
  const Comparison l = CompareResults(base, nan_one, {}, {}, opt);
  EXPECT_EQ(l.metrics[1].lost, 1u);
  EXPECT_EQ(l.metrics[1].verdict, "regression");
  EXPECT_TRUE(l.Regressed());
  EXPECT_NE(ComparisonMarkdown(l, "A", "B").find("1 pairs measured on the baseline and not on the candidate"),
            std::string::npos);
  // a method with none of the --primary metrics does not gate, and is listed
  CompareOptions other = opt;
  other.primary = {"no_such_metric"};
  const Comparison u = CompareResults(base, worse, {}, {}, other);
  EXPECT_FALSE(u.Regressed());
  ASSERT_EQ(u.no_primary.size(), 1u);
  EXPECT_NE(ComparisonMarkdown(u, "A", "B").find("Not gating (none of their metrics is in --primary): tdcp."),
            std::string::npos);
  CompareOptions none = opt;
  none.primary.clear();
  std::string why;
  EXPECT_FALSE(none.IsValid(&why));
  EXPECT_NE(why.find("--primary"), std::string::npos);
}

// The primary metric by scenario: one drive 30 % worse, the other unchanged, shows as such.
TEST_F(CompareTest, PrimaryMetricsByScenario) {
  std::vector<JobResult> base, cand;
  for (uint64_t s = 1; s <= 6; ++s)
    for (const std::string name : {"a", "b"}) {
      base.push_back(Result(name, s, 0.2, 0.10 + 0.01 * s));
      cand.push_back(Result(name, s, 0.2, (name == "b" ? 1.3 : 1.0) * (0.10 + 0.01 * s)));
    }
  const Comparison c = CompareResults(base, cand, {}, {}, CompareOptions{});
  const MetricComparison& m = c.metrics[1];
  ASSERT_TRUE(m.primary);
  ASSERT_EQ(m.by_scenario.size(), 2u);
  EXPECT_EQ(m.by_scenario[0].scenario, "a");
  EXPECT_NEAR(std::exp(m.by_scenario[0].log_ratio.mean), 1.0, 1e-12);
  EXPECT_EQ(m.by_scenario[1].log_ratio.n, 6u);
  EXPECT_NEAR(std::exp(m.by_scenario[1].log_ratio.mean), 1.3, 0.01);  // the 2 mm offset of the log ratio
  const std::string md = ComparisonMarkdown(c, "A", "B");
  EXPECT_NE(md.find("| tdcp | drift_50m_mean_m | b | 6 | 1.29"), std::string::npos) << md;
}

// A static run has no 50 m drift: its wander (drift_from_start_max_m) is its primary metric. The
// same metric on a moving drive stays secondary, in a row of its own: a wander 30 % worse on the
// static receiver gates, 30 % worse on the drives alone does not.
TEST_F(CompareTest, AStaticRunGatesOnItsWander) {
  auto job = [](const std::string& name, uint64_t s, double drift, double wander) {
    JobResult r = Result(name, s, 0.2, drift);
    r.methods[0].metrics["drift_from_start_max_m"] = wander;
    return r;
  };
  std::vector<JobResult> base, static_worse, drive_worse;
  for (uint64_t s = 1; s <= 6; ++s) {
    const double w = 0.5 + 0.02 * s, d = 0.10 + 0.01 * s;
    base.push_back(job("drive", s, d, 3.0 * w));
    base.push_back(job("static", s, std::nan(""), w));
    static_worse.push_back(job("drive", s, d, 3.0 * w));
    static_worse.push_back(job("static", s, std::nan(""), 1.3 * w));
    drive_worse.push_back(job("drive", s, d, 1.3 * 3.0 * w));
    drive_worse.push_back(job("static", s, std::nan(""), w));
  }
  const Comparison c = CompareResults(base, static_worse, {}, {}, CompareOptions{});
  int wander_rows = 0;
  for (const auto& m : c.metrics) {
    if (m.metric != "drift_from_start_max_m") continue;
    ++wander_rows;
    ASSERT_EQ(m.by_scenario.size(), 1u);
    EXPECT_EQ(m.by_scenario[0].scenario, m.primary ? "static" : "drive");
    EXPECT_EQ(m.verdict, m.primary ? "regression" : "same");
  }
  EXPECT_EQ(wander_rows, 2);
  EXPECT_TRUE(c.Regressed());
  const Comparison d = CompareResults(base, drive_worse, {}, {}, CompareOptions{});
  EXPECT_FALSE(d.Regressed());
  for (const auto& m : d.metrics) {
    if (m.metric == "drift_from_start_max_m" && !m.primary) {
      EXPECT_EQ(m.verdict, "regression");
    }
  }
  // the wander is not primary where a drift is, so without the fallback the static run does not gate
  CompareOptions drift_only;
  drift_only.primary = {"vehicle_drift_50m_mean_m", "drift_50m_mean_m"};
  EXPECT_FALSE(CompareResults(base, static_worse, {}, {}, drift_only).Regressed());
}

// Holm's step-down procedure, the worked example of Holm-Bonferroni (Wikipedia, "Holm-Bonferroni
// method", after Holm 1979): p = 0.01, 0.04, 0.03, 0.005 at alpha 0.05 rejects the first and the
// fourth. The adjusted values are R's p.adjust(method = "holm"): 0.03, 0.06, 0.06, 0.02.
TEST(Holm, WorkedExample) {
  const std::vector<double> adj = HolmAdjusted({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_NEAR(adj[3], 0.02, 1e-15);
  EXPECT_TRUE(HolmAdjusted({}).empty());
  EXPECT_EQ(HolmAdjusted({0.6, 0.9})[0], 1.0);  // capped at 1
}

// The gate's power by resampling against the normal approximation of the one-sided t-test,
// Phi(sqrt(n) ln R / sigma - t_{1 - alpha/2, n - 1}) (a second derivation: a closed form for
// normal scatter, where the resampling knows nothing of the shape).
TEST(GatePower, MatchesTheNormalApproximation) {
  Rng rng(DeriveSeed(22, "gate_power"));
  std::vector<double> q;
  for (int i = 0; i < 4000; ++i) q.push_back(0.7 + 0.3 * rng.Normal());  // the mean is removed
  const double alpha = 0.01, ln_r = std::log(1.10);
  for (size_t n : {32, 64, 128}) {
    const double expected = 0.5 * std::erfc(-(std::sqrt(static_cast<double>(n)) * ln_r / 0.3 -
                                              StudentTQuantile(1.0 - 0.5 * alpha, static_cast<double>(n - 1))) /
                                            std::sqrt(2.0));
    const PowerResult r = GatePower(q, 1.10, 0.0, alpha, n, 7);
    EXPECT_NEAR(r.power, expected, 0.05) << n << " pairs";
  }
  // 80 %: sqrt(n) ln R / sigma >= t + 0.84, n about 118 (the closed form gives 0.84 at 128 and
  // 0.46 at 64): the first doubling of 32 over it is 128
  EXPECT_EQ(GatePower(q, 1.10, 0.0, alpha, 32, 7).pairs_for_80, 128u);
  // a 10 % tolerance caps the power for a 10 % regression near one half
  EXPECT_LT(GatePower(q, 1.10, 0.10, alpha, 512, 7).power, 0.56);
  EXPECT_EQ(GatePower({0.1}, 1.10, 0.0, alpha, 32, 7).power, 0.0);  // too few pairs to say
}

// One result with the 20 metrics of the stored baseline (spp, doppler and tdcp), each the
// seed's common difficulty times a metric's own scatter: drift errors of one drive are strongly
// correlated, and heavy-tailed (lognormal).
JobResult TwentyMetrics(const std::string& name, uint64_t seed, Rng* rng) {
  const double common = std::exp(0.25 * rng->Normal());
  JobResult r;
  r.scenario = name + ".yaml";
  r.scenario_name = name;
  r.scenario_hash = "abc";
  r.seed = seed;
  const std::vector<std::string> gnss = {"ape_rmse_m",       "drift_25m_max_m",  "drift_25m_mean_m",
                                         "drift_50m_max_m",  "drift_50m_mean_m", "final_drift_m"};
  for (const std::string label : {"spp", "doppler", "tdcp"}) {
    MethodMetrics m{label, label, {}, {}};
    std::vector<std::string> names = gnss;
    if (label == "tdcp") names.insert(names.end(), {"vehicle_drift_25m_mean_m", "vehicle_drift_50m_mean_m"});
    for (const auto& k : names) m.metrics[k] = 0.5 * common * std::exp(0.15 * rng->Normal());
    r.methods.push_back(m);
  }
  return r;
}

// Issue 22: an estimator whose change has no effect is called neither improved nor regressed.
// 20 comparisons of 2 scenarios x 4 seeds (the stored baseline's shape), the candidate drawn
// from the same distribution as the baseline (a change that only reshuffles the outcomes). The
// rule of before (every metric at 95 %, no correction) is counted too, so that the test can
// fail: it gives false verdicts in this very data.
TEST(CompareNull, TwentyUnchangedRunsGiveNoVerdict) {
  Rng rng(DeriveSeed(22, "compare_null"));
  CompareOptions opt, every = opt;
  every.primary = {"all"};
  int gated = 0, holm_all = 0, uncorrected = 0;
  for (int run = 0; run < 20; ++run) {
    std::vector<JobResult> base, cand;
    for (const std::string name : {"a", "b"})
      for (uint64_t s = 1; s <= 4; ++s) {
        base.push_back(TwentyMetrics(name, s, &rng));
        cand.push_back(TwentyMetrics(name, s, &rng));
      }
    const Comparison c = CompareResults(base, cand, {}, {}, opt);
    ASSERT_EQ(c.metrics.size(), 20u);
    gated += c.Regressed();
    for (const auto& m : c.metrics) {
      gated += m.primary && m.verdict == "improvement";
      const double d = m.paired.diff.mean, q = m.log_ratio.mean, tol = std::log1p(0.10);  // the tolerance before
      const bool beyond = (d > opt.tol_abs && q > tol) || (d < -opt.tol_abs && q < -tol);
      uncorrected += beyond && m.p <= 0.05;  // the rule before: each metric at 95 %
    }
    for (const auto& m : CompareResults(base, cand, {}, {}, every).metrics) holm_all += m.verdict != "same";
  }
  EXPECT_EQ(gated, 0);
  EXPECT_EQ(holm_all, 0);
  EXPECT_GT(uncorrected, 0) << "the null draws are too tame to test the correction";
  std::printf("20 unchanged comparisons: %d gating verdicts (Holm over the primary metrics), %d (Holm over all 20), "
              "%d (each metric at 95 %%, the rule before)\n",
              gated, holm_all, uncorrected);
}

TEST_F(CompareTest, PlanFileRoundTrips) {
  ComparePlanFile p;
  p.baseline_arg = "A.yaml";
  p.candidate = "/B.yaml";
  p.options.tol_rel = 0.2;
  p.options.fwer = 0.05;
  p.options.power_ratio = 1.2;
  p.options.primary = {"ape_rmse_m"};
  Job j;
  j.scenario = "/s.yaml";
  j.seed = 3;
  j.out = "/o/b";
  p.base_jobs = {j};
  j.out = "/o/c";
  p.cand_jobs = {j};
  const std::string text = ComparePlanJson(p).dump(2);
  const ComparePlanFile back = ParseComparePlan(text, "plan.json");
  EXPECT_EQ(ComparePlanJson(back).dump(2), text);
  EXPECT_EQ(back.options.tol_rel, 0.2);
  EXPECT_EQ(back.options.fwer, 0.05);
  EXPECT_EQ(back.options.power_ratio, 1.2);
  EXPECT_EQ(back.options.primary, std::vector<std::string>{"ape_rmse_m"});
  p.stored = true;  // a stored baseline has no baseline jobs
  testing::ExpectInputError([&] { ParseComparePlan(ComparePlanJson(p).dump(), "plan.json"); }, {"plan.json", "baseline_jobs"});
}

TEST_F(CompareTest, BaselineFileRoundTripsAndBadOnesAreNamed) {
  Baseline b;
  b.seeds = {1, 2};
  b.scenarios = {"ci/a.yaml"};
  b.results = {Result("a", 1, 0.1, 0.2), Result("a", 2, 0.1, 0.2)};
  const std::string text = BaselineJson(b).dump(2);
  EXPECT_EQ(BaselineJson(ParseBaseline(text, "b.json")).dump(2), text);
  testing::ExpectInputError([] { ParseBaseline("[]", "b.json"); }, {"b.json", "format"});
  b.results.push_back(Result("a", 2, 0.1, 0.2));
  testing::ExpectInputError([&] { ParseBaseline(BaselineJson(b).dump(), "b.json"); }, {"b.json", "results[2]", "twice"});
}

// (2) of issue 10: the gate catches a regression and passes the unchanged estimator.
TEST_F(CompareTest, GateFlagsAnEstimatorWithoutSlipDefencesAndPassesTheUnchanged) {
  const std::string slips = kCi + "/campus_slips.yaml", params = std::string(GVO_SOURCE_DIR) + "/tests/data/gate/";
  const auto bad = testing::RunGvo("compare --baseline " + params + "defaults.yaml --candidate " + params +
                                   "no_slip_defence.yaml " + slips + " --seeds 3 --methods tdcp -j 2 --quiet --out " + Path("bad"));
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_NE(bad.output.find("**REGRESSION**"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("| tdcp | drift_25m_mean_m | 3 |"), std::string::npos) << bad.output;
  EXPECT_TRUE(fs::exists(Path("bad/compare.md")));
  const auto same = testing::RunGvo("compare --baseline " + params + "defaults.yaml --candidate " + params +
                                    "defaults.yaml " + slips + " --seeds 2 --methods tdcp -j 2 --quiet --out " + Path("same"));
  EXPECT_EQ(same.status, 0) << same.output;
  EXPECT_NE(same.output.find("no regression"), std::string::npos) << same.output;
  EXPECT_EQ(same.output.find("**REGRESSION**"), std::string::npos) << same.output;
}

// (2) of issue 10, the other degradation: a wrong sign on one lever-arm component. Invisible
// at the antenna, flagged by the drift of the vehicle origin.
TEST_F(CompareTest, GateFlagsALeverArmWithTheWrongSign) {
  const std::string turns = kCi + "/campus_turns.yaml", params = std::string(GVO_SOURCE_DIR) + "/tests/data/gate/";
  const auto bad = testing::RunGvo("compare --baseline " + params + "defaults.yaml --candidate " + params +
                                   "lever_arm_x_sign.yaml " + turns + " --seeds 3 --methods tdcp -j 2 --quiet --out " +
                                   Path("lever"));
  EXPECT_EQ(bad.status, 1) << bad.output;
  const size_t row = bad.output.find("| tdcp | vehicle_drift_50m_mean_m | 3 |");
  ASSERT_NE(row, std::string::npos) << bad.output;
  const std::string line = bad.output.substr(row, bad.output.find('\n', row) - row);
  EXPECT_NE(line.find("**REGRESSION**"), std::string::npos) << line;
  // the antenna's own drift does not regress
  const size_t arow = bad.output.find("| tdcp | drift_50m_mean_m | 3 |");
  ASSERT_NE(arow, std::string::npos) << bad.output;
  EXPECT_EQ(bad.output.substr(arow, bad.output.find('\n', arow) - arow).find("REGRESSION"), std::string::npos);
}

// A stored baseline of metrics stands in for A; only --update-baseline writes it.
TEST_F(CompareTest, StoredBaseline) {
  const std::string slips = kCi + "/campus_slips.yaml", params = std::string(GVO_SOURCE_DIR) + "/tests/data/gate/";
  const std::string file = Path("baseline.json");
  const auto up = testing::RunGvo("compare --update-baseline " + slips + " --seeds 3 --methods tdcp -j 2 --quiet --baseline-file " + file);
  ASSERT_EQ(up.status, 0) << up.output;
  const Baseline b = ParseBaseline(ReadFileOrThrow(file), file);
  EXPECT_EQ(b.results.size(), 3u);
  EXPECT_EQ(b.scenarios.size(), 1u);
  const auto bad = testing::RunGvo("compare --baseline " + file + " --candidate " + params +
                                   "no_slip_defence.yaml --methods tdcp -j 2 --quiet --out " + Path("bad"));
  EXPECT_EQ(bad.status, 1) << bad.output;
  // the unchanged estimator against it, emitted, run elsewhere (here: jobs.txt as a plain
  // shell script), then gathered
  const auto emit = testing::RunGvo("compare --baseline " + file + " --methods tdcp --runner slurm --emit-only --quiet --out " + Path("em"));
  ASSERT_EQ(emit.status, 0) << emit.output;
  EXPECT_FALSE(fs::exists(Path("em/compare.md")));
  EXPECT_NE(ReadFileOrThrow(Path("em/sweep.sbatch")).find("#SBATCH --array=1-3\n"), std::string::npos);
  ASSERT_EQ(std::system(("sh " + Path("em/jobs.txt")).c_str()), 0);
  const auto gathered = testing::RunGvo("compare --gather " + Path("em"));
  EXPECT_EQ(gathered.status, 0) << gathered.output;
  EXPECT_NE(gathered.output.find("no regression"), std::string::npos) << gathered.output;
  // seeds the baseline does not hold, a missing baseline, a malformed one: exit 2, clear message
  const auto more = testing::RunGvo("compare --baseline " + file + " --seeds 4 --out " + Path("more"));
  EXPECT_EQ(more.status, 2);
  EXPECT_NE(more.output.find("holds no result for ci_campus_slips seed 4"), std::string::npos) << more.output;
  const auto missing = testing::RunGvo("compare --baseline " + Path("none.json") + " --out " + Path("m"));
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("none.json: no such baseline"), std::string::npos) << missing.output;
  // renewing without scenarios keeps the file's suite (its scenarios; the seeds given)
  const auto renew = testing::RunGvo("compare --update-baseline --seeds 2 --methods tdcp -j 2 --quiet --baseline-file " + file);
  ASSERT_EQ(renew.status, 0) << renew.output;
  const Baseline r = ParseBaseline(ReadFileOrThrow(file), file);
  EXPECT_EQ(r.scenarios, b.scenarios);
  EXPECT_EQ(r.results.size(), 2u);
  const auto nosuite = testing::RunGvo("compare --update-baseline --quiet --baseline-file " + Path("new.json"));
  EXPECT_EQ(nosuite.status, 2);
  EXPECT_NE(nosuite.output.find("new.json: no such baseline, whose scenarios are the default suite"), std::string::npos)
      << nosuite.output;
  const auto broken = testing::RunGvo("compare --baseline " + Write("broken.json", "{\"format\": 1}") + " --out " + Path("m"));
  EXPECT_EQ(broken.status, 2);
  EXPECT_NE(broken.output.find("broken.json: format"), std::string::npos) << broken.output;
  EXPECT_FALSE(fs::exists(Path("m")));
}

}  // namespace
}  // namespace gvo::tools
