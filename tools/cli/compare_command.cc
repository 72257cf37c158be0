// compare command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/runner_option.h"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "tools/batch/compare.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/output_lock.h"
#include "tools/io/csv.h"
#include "tools/pipeline/estimate.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"
#include "tools/batch/sweep.h"

namespace fs = std::filesystem;

namespace gvo::tools {

namespace {

const char* const kCompareUsage =
    "usage: gvo compare --baseline A --candidate B.yaml [SCENARIO | FOLDER ...] [--seeds N] --out DIR\n"
    "       gvo compare --update-baseline [--candidate B.yaml] [SCENARIO | FOLDER ...] [--seeds N]\n"
    "       gvo compare --gather DIR\n"
    "\n"
    "A regression gate (docs/scale_out.md). A is a 'gvo estimate --params' file or a stored\n"
    "baseline of metrics (scenarios/baseline.json); B a params file (default: the scenarios'\n"
    "own parameters). Both sides run the same scenarios and seeds; per method and metric the\n"
    "paired differences candidate - baseline give a mean, a 95 % interval and a sign test.\n"
    "Writes DIR/compare.md (printed too) and DIR/compare.json. Exit 1 when a primary metric\n"
    "regresses (Holm over the methods' primary metrics, 1 % family-wise), 0 when none does,\n"
    "2 on bad input. Default suite: the scenarios and seeds of scenarios/baseline.json (for\n"
    "--update-baseline: of the file it renews).\n"
    "  --seeds N, --seed-list a,b  the seeds (1..N)\n"
    "  --tolerance-rel F       tolerance of the ratio candidate / baseline - 1 (default 0.03)\n"
    "  --tolerance-abs M       tolerance of the mean difference in metres (default 0.002)\n"
    "  --fwer F                the family-wise error of the verdicts, Holm (default 0.01)\n"
    "  --power-ratio R         the regression whose detection power is reported (default 1.10)\n"
    "  --primary a,b           a method's primary metric in a job, the first of these its\n"
    "                          baseline result holds; only primary metrics gate, Holm-corrected\n"
    "                          (default vehicle_drift_50m_mean_m,drift_50m_mean_m,\n"
    "                          drift_from_start_max_m: a static run gates on its wander; all:\n"
    "                          every metric)\n"
    "  --methods a,b           estimator labels (default: the scenarios' GNSS ones)\n"
    "  --update-baseline       run the candidate side only and write the baseline file\n"
    "  --gather DIR            finish a comparison emitted with --emit-only, once its jobs ran\n"
    "  --baseline-file F       the file --update-baseline writes (default scenarios/baseline.json)\n";

struct Side {
  std::vector<JobResult> ok;
  std::vector<std::string> failed;  // "name seed N: why"
};

Side Collect(const std::vector<JobOutcome>& outcomes) {
  Side s;
  for (const auto& o : outcomes) {
    if (o.ok) {
      s.ok.push_back(o.result);
    } else {
      std::string name = o.result.scenario_name;
      if (name.empty()) {
        try {
          name = LoadScenario(o.job.scenario).name;
        } catch (const std::exception&) {
          name = o.job.scenario;
        }
      }
      s.failed.push_back(ResultKey(name, o.job.seed) + ": " + o.failure);
    }
  }
  return s;
}

std::string Relative(const std::string& path, const std::string& base_dir) {
  return fs::absolute(path).lexically_normal().lexically_relative(fs::absolute(base_dir).lexically_normal()).string();
}

}  // namespace
namespace {

// Gathers both sides and writes the comparison; 1 on a regression.
int FinishCompare(const ComparePlanFile& p, const std::string& out) {
  const Side cand = Collect(GatherResults(p.cand_jobs));
  Side base;
  if (p.stored) {
    std::error_code ec;
    if (!fs::is_regular_file(p.baseline_path, ec)) throw InputError(p.baseline_path + ": no such baseline");
    base.ok = ParseBaseline(ReadFileOrThrow(p.baseline_path), p.baseline_path).results;
  } else {
    base = Collect(GatherResults(p.base_jobs));
  }
  const Comparison c = CompareResults(base.ok, cand.ok, cand.failed, base.failed, p.options);
  if (c.pairs == 0) throw InputError("gvo compare: no (scenario, seed) pair completed on both sides; see " + out);
  const std::string md = ComparisonMarkdown(
      c, p.baseline_arg, p.candidate.empty() ? std::string("scenario parameters (working tree)") : p.candidate);
  WriteFileAtomically(out + "/compare.md", md);
  WriteFileAtomically(out + "/compare.json", ComparisonJson(c).dump(2) + "\n");
  std::cout << md;
  return c.Regressed() ? 1 : 0;
}

}  // namespace

struct CompareArgs {
  std::string baseline_arg, candidate, out, gather;
  std::string baseline_file = std::string(GVO_SOURCE_DIR) + "/scenarios/baseline.json";
  std::vector<std::string> inputs, methods;
  std::vector<uint64_t> seeds;
  bool update = false, help = false;
  CompareOptions copt;
  RunnerOptions ropt;
};

CompareArgs ParseCompareArgs(const std::vector<std::string>& args) {
  CompareArgs c;
  ArgParser p("gvo compare", std::string(kCompareUsage) + kRunnerUsage);
  p.Value("--baseline", &c.baseline_arg).Value("--candidate", &c.candidate).Value("--out", &c.out);
  p.Value("--seeds", [&c](const std::string& as, const std::string& text) { c.seeds = SeedsUpTo(text, as); });
  p.Value("--seed-list", [&c](const std::string& as, const std::string& text) { c.seeds = ParseSeedList(text, as); });
  p.Number("--tolerance-rel", &c.copt.tol_rel).Number("--tolerance-abs", &c.copt.tol_abs)
      .Number("--fwer", &c.copt.fwer).Number("--power-ratio", &c.copt.power_ratio).List("--methods", &c.methods);
  p.Value("--primary", [&c](const std::string&, const std::string& text) {
    c.copt.primary.clear();  // replaces the default list
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
      const size_t a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
      c.copt.primary.push_back(a == std::string::npos ? "" : item.substr(a, b - a + 1));
    }
  });
  p.Flag("--update-baseline", &c.update).Value("--gather", &c.gather).Value("--baseline-file", &c.baseline_file);
  p.Flag("--quiet", &c.ropt.quiet).Positionals(&c.inputs);
  AddRunnerOptions(&p, &c.ropt);
  c.help = !p.Parse(args);
  return c;
}

// --update-baseline: the candidate's results become the stored baseline (none may have failed).
int WriteBaseline(const CompareArgs& c, const SweepSpec& spec, const Side& cand, const std::string& out, bool tmp_out) {
  const std::string& candidate = c.candidate;
  const std::string& baseline_file = c.baseline_file;
  std::error_code ec;
  if (!cand.failed.empty()) {
    for (const auto& f : cand.failed) std::fprintf(stderr, "gvo compare: FAILED %s\n", f.c_str());
    throw InputError("--update-baseline: " + std::to_string(cand.failed.size()) +
                     " jobs failed; the baseline is left unchanged (see above)");
  }
  const std::string base_dir = fs::absolute(baseline_file).parent_path().string();
  Baseline b;
  b.params = candidate.empty() ? "" : Relative(candidate, base_dir);
  if (!candidate.empty()) b.params_hash = cand.ok.empty() ? "" : cand.ok.front().params_hash;
  b.seeds = c.seeds;
  for (const auto& f : spec.scenarios) b.scenarios.push_back(Relative(f, base_dir));
  for (JobResult r : cand.ok) {
    r.scenario = Relative(r.scenario, base_dir);
    r.params = b.params;
    // the gate compares the metrics; each segment's error (gvo tune's pooling) would make the
    // stored file several times larger
    for (auto& m : r.methods) m.segments_m.clear();
    // nor the build and the job's inputs: the stored gate compares metrics across builds
    r.build_hash.clear();
    r.job_hash.clear();
    b.results.push_back(r);
  }
  WriteFileAtomically(baseline_file, BaselineJson(b).dump(2) + "\n");
  if (tmp_out) fs::remove_all(out, ec);
  if (!c.ropt.quiet)
    std::fprintf(stderr, "gvo compare: wrote %s (%zu results)\n", baseline_file.c_str(), b.results.size());
  return 0;
}

int RunCompareCommand(const std::vector<std::string>& args) {
  CompareArgs c = ParseCompareArgs(args);
  if (c.help) return 0;  // the usage is printed
  std::string& baseline_arg = c.baseline_arg;
  std::string& candidate = c.candidate;
  std::string& out = c.out;
  std::vector<std::string>& inputs = c.inputs;
  std::vector<uint64_t>& seeds = c.seeds;
  const bool update = c.update;
  const CompareOptions& copt = c.copt;
  const RunnerOptions& ropt = c.ropt;
  const std::string& gather = c.gather;
  std::string why;
  if (!copt.IsValid(&why) || !ropt.IsValid(&why)) throw InputError(why);
  if (!gather.empty()) {
    if (!baseline_arg.empty() || !candidate.empty() || update || !inputs.empty())
      throw InputError("--gather DIR: takes nothing else (the comparison is in DIR/compare_plan.json)");
    const std::string plan = gather + "/compare_plan.json";
    std::error_code ec;
    if (!fs::is_regular_file(plan, ec)) throw InputError(plan + ": missing; expected the folder of gvo compare --emit-only");
    const OutputLock lock(gather);  // not while the comparison's jobs still write there
    return FinishCompare(ParseComparePlan(ReadFileOrThrow(plan), plan), gather);
  }
  if (ropt.emit_only && update) throw InputError("--emit-only: --update-baseline runs its jobs");
  if (!update && baseline_arg.empty()) throw InputError("gvo compare: expected --baseline A (see --help)");
  if (update && !baseline_arg.empty()) throw InputError("--update-baseline: takes no --baseline (it writes one)");
  if (!update && out.empty()) throw InputError("gvo compare: expected --out DIR (see --help)");
  // every input is checked before any job runs
  std::error_code ec;
  if (!candidate.empty()) {
    if (!fs::is_regular_file(candidate, ec)) throw InputError(candidate + ": no such candidate parameters file");
    LoadEstimatorParams(candidate);
    candidate = fs::absolute(candidate).lexically_normal().string();
  }
  bool stored = false;
  Baseline stored_baseline;
  std::string baseline_params;
  if (!update) {
    if (!fs::is_regular_file(baseline_arg, ec))
      throw InputError(baseline_arg + ": no such baseline (a params .yaml file, or a metrics .json written by gvo compare "
                                      "--update-baseline)");
    if (fs::path(baseline_arg).extension() == ".json") {
      stored = true;
      stored_baseline = ParseBaseline(ReadFileOrThrow(baseline_arg), baseline_arg);
      if (inputs.empty())
        for (const auto& s : stored_baseline.scenarios)
          inputs.push_back((fs::path(baseline_arg).parent_path() / s).lexically_normal().string());
      if (seeds.empty()) seeds = stored_baseline.seeds;
    } else {
      LoadEstimatorParams(baseline_arg);
      baseline_params = fs::absolute(baseline_arg).lexically_normal().string();
    }
  }
  if (inputs.empty()) {
    // the default suite: the stored gate's scenarios and seeds (scenarios/baseline.json, or
    // the --baseline-file that --update-baseline renews)
    const std::string suite = update ? c.baseline_file : std::string(GVO_SOURCE_DIR) + "/scenarios/baseline.json";
    if (!fs::is_regular_file(suite, ec))
      throw InputError(suite + ": no such baseline, whose scenarios are the default suite; name the scenarios");
    const Baseline b = ParseBaseline(ReadFileOrThrow(suite), suite);
    for (const auto& s : b.scenarios) inputs.push_back((fs::path(suite).parent_path() / s).lexically_normal().string());
    if (seeds.empty()) seeds = b.seeds;
  }
  if (seeds.empty()) seeds = SeedsUpTo("4", "--seeds");
  SweepSpec spec;
  for (const auto& in : inputs)
    for (const auto& f : ScenarioFiles(in)) spec.scenarios.push_back(fs::absolute(f).lexically_normal().string());
  spec.seeds = seeds;
  spec.methods = c.methods;
  if (!spec.IsValid(&why)) throw InputError(why);
  if (stored) {
    std::set<std::string> have;
    for (const auto& r : stored_baseline.results) have.insert(ResultKey(r.scenario_name, r.seed));
    for (const auto& f : spec.scenarios) {
      const std::string name = LoadScenario(f).name;
      for (uint64_t s : seeds)
        if (!have.count(ResultKey(name, s)))
          throw InputError(baseline_arg + ": holds no result for " + ResultKey(name, s) +
                           "; choose the baseline's scenarios and seeds or renew it with gvo compare --update-baseline");
    }
  }
  if (update && out.empty()) out = (fs::temp_directory_path() / ("gvo_baseline_" + std::to_string(::getpid()))).string();
  const OutputLock lock(out);  // a second comparison on this output is refused, not mixed in
  CheckSweepOutput(out);
  const bool tmp_out = update && out.rfind(fs::temp_directory_path().string(), 0) == 0;

  SweepSpec cand_spec = spec, base_spec = spec;
  cand_spec.params = candidate;
  base_spec.params = baseline_params;
  std::vector<Job> cand_jobs = PlanJobs(cand_spec, out + "/candidate/jobs");
  std::vector<Job> base_jobs = (stored || update) ? std::vector<Job>{} : PlanJobs(base_spec, out + "/baseline/jobs");
  std::vector<Job> all = base_jobs;
  all.insert(all.end(), cand_jobs.begin(), cand_jobs.end());
  fs::remove(out + "/compare.md", ec);
  fs::remove(out + "/compare.json", ec);
  ComparePlanFile plan;
  plan.baseline_arg = baseline_arg;
  plan.baseline_path = stored ? fs::absolute(baseline_arg).lexically_normal().string() : "";
  plan.stored = stored;
  plan.candidate = candidate;
  plan.options = copt;
  plan.base_jobs = base_jobs;
  plan.cand_jobs = cand_jobs;
  if (!update) {
    MakeDirectories(out);
    WriteFileAtomically(out + "/compare_plan.json", ComparePlanJson(plan).dump(2) + "\n");
  }
  const RunnerReport rep = RunJobs(all, out, ropt);
  if (ropt.emit_only) {
    if (!ropt.quiet) std::fprintf(stderr, "gvo compare: %zu jobs: %s; then gvo compare --gather %s\n", all.size(), rep.note.c_str(), out.c_str());
    return 0;
  }
  if (!ropt.quiet)
    std::fprintf(stderr, "gvo compare: %zu jobs through %s in %.1f s (%zu reused, %zu started)\n", all.size(),
                 ropt.runner.c_str(), rep.wall_s, rep.reused, rep.launched);
  const Side cand = Collect(GatherResults(cand_jobs));

  if (update) return WriteBaseline(c, spec, cand, out, tmp_out);
  return FinishCompare(plan, out);
}

}  // namespace gvo::tools
