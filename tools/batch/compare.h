// `gvo compare`: a regression gate between two estimator parameter sets (or a
// stored baseline of metrics and the working tree), on the same scenarios and
// seeds (docs/scale_out.md, "gvo compare").
//
//   gvo compare --baseline A --candidate B.yaml [SCENARIO | FOLDER ...] [--seeds N] --out DIR
//
// A is a `gvo estimate --params` file, or a stored baseline of metrics (a .json
// file written by `gvo compare --update-baseline`, e.g. scenarios/baseline.json;
// with no scenario given, its scenarios and seeds are used). B is a params file;
// without --candidate the scenarios' own parameters (the working tree's
// defaults) are the candidate. Both sides run the same (scenario, seed) jobs
// through a runner (tools/batch/jobs.h).
//
// Statistics: for every method label and metric, pooled over the suite's jobs
// that completed on both sides, the paired differences d = candidate -
// baseline (metres; every metric is lower-is-better): their mean, 95 %
// Student-t interval and the exact sign-test p-value (tools/batch/mc_stats.h); and
// the paired log ratios q = ln((candidate + a) / (baseline + a)), a = tol_abs
// (drift errors are heavy-tailed and a degradation scales them: on the log
// scale one bad seed does not swamp the interval), whose mean and interval give
// the geometric-mean ratio exp(mean q) and its interval.
// A metric that the baseline measured (finite) and the candidate did not, on any pair, is a
// regression whatever the others say (a candidate that evaluates no segment loses its drift).
// A method none of whose metrics is in `primary` does not gate; compare.md lists it.
// Decision: a metric REGRESSES when mean(d) > tol_abs, exp(mean q) > 1 +
// tol_rel, and the mean of q is above 0 by a test whose family-wise error is
// controlled (worse beyond both tolerances, and not by chance). It IMPROVES in
// the mirror case. Fewer than 2 pairs: no decision. A job that the baseline
// completed and the candidate did not is also a regression; a job that failed
// on the baseline side is listed and left out.
//
// Multiplicity. Each metric's p is the two-sided one-sample t-test of q (df n -
// 1; 0 when every pair has the same non-zero q, 1 when all are 0). One metric a
// method is its PRIMARY metric: in each job, the first of CompareOptions::primary
// that the baseline's result of the method holds (finite); a static run, with no
// drift segments, falls to its wander, drift_from_start_max_m. A metric primary in some
// jobs and not in others has two rows, one for each. The primary rows form the gating family, and Holm's
// step-down procedure over it keeps the chance of any false verdict at or
// under fwer (default 1 %) whatever the metrics' dependence (Holm 1979, Scand. J.
// Statist. 6:65-70). Only they set the exit status. The other metrics are
// SECONDARY: Holm over their own family, reported ("regression (secondary)"),
// never gating. A metric equal on every pair (a method the change does not touch) is
// left out of its family: it cannot be rejected, and would only dilute it. With primary = {"all"} every metric is primary (one family of
// all). Testing 20 correlated metrics at 95 % each, as before, called an
// unchanged estimator improved or regressed by chance (8 false metric verdicts over 20 null
// comparisons in compare_test).
//
// Output: DIR/compare.md (a Markdown table to paste into a pull request, also
// printed on stdout), DIR/compare.json, DIR/baseline/ and DIR/candidate/ (the
// job folders). Exit status 1 when a metric regresses, 0 when none does, 2 on
// bad input (a missing or malformed baseline, a scenario changed since the
// baseline, bad options).
//
// With --runner parallel|slurm --emit-only the jobs are only written (DIR/jobs.txt,
// sweep.sbatch, compare_plan.json); `gvo compare --gather DIR` compares once they ran.
//
// `gvo compare --update-baseline [--candidate B.yaml] [SCENARIO | FOLDER ...]
// [--seeds N] [--baseline-file F]` runs one side and writes F (default
// scenarios/baseline.json): the only way that file changes.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/batch/jobs.h"
#include "tools/batch/mc_stats.h"

namespace gvo::tools {

struct CompareOptions {
  double tol_rel = 0.03;   // relative tolerance: of the geometric-mean ratio candidate / baseline (3 %: a 10 % regression stays detectable)
  double tol_abs = 0.002;  // absolute tolerance of the mean difference (m); also the offset a of the log ratio
  double level = 0.95;     // confidence level of the reported intervals
  // the family-wise error of the verdicts (Holm): the chance that a change with no effect gets any verdict.
  // 1 %: 0.6 % of 4000 null comparisons gave a gating verdict, 3.7 % at 5 % (compare_test's
  // CompareNull rerun with 4000 draws instead of 20)
  double fwer = 0.01;
  // a method's primary metric in a job: the first of these that its baseline result holds ("all":
  // every metric)
  std::vector<std::string> primary = {"vehicle_drift_50m_mean_m", "drift_50m_mean_m", "drift_from_start_max_m"};
  // the regression whose detection power is estimated for each primary metric (1.10: 10 % worse)
  double power_ratio = 1.10;
  // True if usable; otherwise says why.
  bool IsValid(std::string* why) const;
};

// A stored baseline of metrics: completed job results.
struct Baseline {
  std::string params;       // the params file it was made with (as given), or ""
  std::string params_hash;  // of that file, or ""
  std::vector<uint64_t> seeds;
  std::vector<std::string> scenarios;  // scenario files, relative to the baseline file's folder
  std::vector<JobResult> results;
};

// "NAME seed N": how a result is named in messages, and matched between the two sides.
std::string ResultKey(const std::string& name, uint64_t seed);

nlohmann::json BaselineJson(const Baseline& b);
// Throws InputError naming the file and the key.
Baseline ParseBaseline(const std::string& text, const std::string& file);

struct MetricComparison {
  std::string label, metric;
  size_t n = 0;                   // pairs
  double baseline_mean = 0.0, candidate_mean = 0.0;
  PairedStats paired;             // of d = candidate - baseline
  MeanCi log_ratio;               // of q = ln((candidate + a) / (baseline + a))
  double p = 1.0;                 // two-sided t-test of mean q = 0
  double p_holm = 1.0;            // Holm-adjusted over the metric's family (primary or secondary)
  bool primary = false;           // the method's primary metric: it gates
  size_t lost = 0;                // pairs measured on the baseline and not on the candidate (NaN, missing): a regression
  struct ByScenario {
    std::string scenario;
    MeanCi log_ratio;  // of this scenario's pairs
  };
  std::vector<ByScenario> by_scenario;  // in first-seen order; compare.md shows them for the primary metrics
  // primary metrics with scatter in q only (else NaN and 0): the chance that the gate flags a
  // change with this change's scatter whose mean ratio is power_ratio, at n pairs, and the
  // smallest of n x 2^k pairs (k = -4..6) that reaches 80 % (0: none)
  double power = std::nan("");
  size_t pairs_for_80 = 0;
  std::string verdict;            // "regression", "improvement", "same", "no decision"
};

struct Comparison {
  CompareOptions options;
  std::vector<MetricComparison> metrics;
  std::vector<std::string> failed;           // failed jobs, either side (listed, left out)
  size_t candidate_only_failures = 0;        // baseline completed, candidate did not: a regression
  size_t pairs = 0;                          // (scenario, seed) pairs completed on both sides
  std::vector<std::string> no_primary;       // labels with no metric of options.primary: they do not gate
  bool Regressed() const;  // a primary metric regressed, or a job failed on the candidate only
};

// Power. For a primary metric whose q varies over the pairs, the gate also estimates how
// likely it is to flag a regression of power_ratio with the same per-pair scatter: the pairs'
// q, centred and shifted to mean ln(power_ratio), are resampled with replacement (1000 times,
// seeded) at n pairs, and a resample counts when its mean exceeds ln(1 + tol_rel) and its
// t-test p is at or under fwer / m (Holm's first step, m = the primary metrics that differ
// between the sides). The resampling assumes nothing of the scatter's shape and keeps its heavy
// tail; the t-test on each resample is the gate's own rule. tol_abs is not applied (it is far below a 10 % change of metre-level drift).
struct PowerResult {
  double power = 0.0;       // at the pairs given
  size_t pairs_for_80 = 0;  // the smallest of n x 2^k (k = -4..6, at least 4) with power >= 0.8; 0: none
};
PowerResult GatePower(const std::vector<double>& q, double ratio, double tol_rel, double alpha, size_t n_pairs,
                      uint64_t seed);

// Holm's step-down adjusted p-values of a family (the same order as p): p_adj of the k-th
// smallest is max over j <= k of min(1, (m - j + 1) p_(j)). Reject where p_adj <= alpha.
std::vector<double> HolmAdjusted(const std::vector<double>& p);

// The paired comparison of results by (scenario name, seed). `failed_*` are
// the failed jobs' descriptions of each side, keyed "name seed N".
Comparison CompareResults(const std::vector<JobResult>& baseline, const std::vector<JobResult>& candidate,
                          const std::vector<std::string>& candidate_failures, const std::vector<std::string>& baseline_failures,
                          const CompareOptions& opt);

std::string ComparisonMarkdown(const Comparison& c, const std::string& baseline_name, const std::string& candidate_name);
nlohmann::json ComparisonJson(const Comparison& c);

// DIR/compare_plan.json: what a comparison needs once its jobs have run, so that
// `gvo compare ... --runner parallel|slurm --emit-only --out DIR` and, after the
// job list ran elsewhere, `gvo compare --gather DIR` finish it.
struct ComparePlanFile {
  std::string baseline_arg;   // --baseline as given (for the table)
  std::string baseline_path;  // the stored baseline's absolute path, or ""
  bool stored = false;        // A is a stored baseline of metrics
  std::string candidate;      // the candidate params file (absolute), or ""
  CompareOptions options;
  std::vector<Job> base_jobs, cand_jobs;  // base_jobs empty for a stored baseline
};
nlohmann::json ComparePlanJson(const ComparePlanFile& p);
// Throws InputError naming the file and the key.
ComparePlanFile ParseComparePlan(const std::string& text, const std::string& file);

}  // namespace gvo::tools
