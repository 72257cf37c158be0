// run command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"
#include "tools/cli/runner_option.h"

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "tools/pipeline/run.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/io/csv.h"
#include "tools/dataset/dataset.h"
#include "tools/pipeline/estimate.h"
#include "tools/pipeline/estimate_vo.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/batch/sweep.h"
#include "tools/eval/evaluate.h"
#include "tools/simulate/simulate.h"

namespace fs = std::filesystem;

namespace gvo::tools {

namespace {

const char* const kRunUsage =
    "usage: gvo run [SCENARIO.yaml | FOLDER ...] [--out DIR] [--quiet] [--seeds N [runner options]]\n"
    "\n"
    "Runs scenarios end to end: simulate, every estimator the scenario lists (default spp,\n"
    "doppler, tdcp), evaluate, and a report. With no scenario it runs scenarios/default.yaml.\n"
    "One scenario writes DIR/dataset, DIR/<estimator>/, DIR/evaluation/, DIR/report.md and\n"
    "DIR/run.json. A folder (its *.yaml files) or several files write DIR/<name>/ for each and\n"
    "DIR/summary.md + DIR/summary.json, one table over all runs. DIR defaults to out/<name>\n"
    "(one scenario) or out/<folder name> (several).\n"
    "  --out DIR   output folder (replaced whole on success, untouched on error)\n"
    "  --quiet     print nothing on success\n"
    "A progress line shows when stderr is a terminal and CI is unset.\n"
    "\n"
    "Monte Carlo (docs/scale_out.md): --seeds N (seeds 1..N) or --seed-list a,b,c runs every\n"
    "scenario at each seed as an independent job (GNSS estimators; --methods a,b to choose)\n"
    "through a runner, and writes DIR/summary.md: mean and 95 % confidence interval per\n"
    "scenario, method and metric; DIR/jobs/<name>/seed_<N>/result.json per job. Exit 1 when\n"
    "a job failed (it is listed and left out).\n"
    "  --params P  a 'gvo estimate --params' file for every estimator (with --seeds)\n";

}  // namespace

namespace {

// Prints every failed gate and every own estimator that failed (even with --quiet: it is the
// result); 1 if any did.
int ReportGates(const std::vector<RunFigures>& runs) {
  int failed = 0;
  for (const auto& f : runs)
    for (const auto& x : f.externals)
      if (!x.ok) {
        ++failed;
        std::fprintf(stderr, "gvo run: ESTIMATOR FAILED: %s: %s: %s (left out; the others are kept)\n", f.name.c_str(),
                     x.label.c_str(), x.failure.c_str());
      }
  for (const auto& f : runs)
    for (const auto& g : f.gates)
      if (!g.pass) {
        ++failed;
        std::fprintf(stderr, "gvo run: GATE FAILED: %s: %s: %s = %s, largest passing %g\n", f.name.c_str(),
                     g.gate.where.c_str(), g.gate.metric.c_str(),
                     std::isfinite(g.value) ? std::to_string(g.value).c_str() : "not measured", g.gate.max);
      }
  return failed > 0 ? 1 : 0;
}

}  // namespace

int RunRunCommand(const std::vector<std::string>& args) {
  std::vector<std::string> inputs;
  std::string out, params;
  RunOptions opt;
  RunnerOptions ropt;
  std::vector<uint64_t> seeds;
  std::vector<std::string> methods;
  const auto seeds_arg = [&seeds](const std::string& as, const std::string& text) {
    seeds = as == "--seeds" ? SeedsUpTo(text, as) : ParseSeedList(text, as);
  };
  ArgParser p("gvo run", std::string(kRunUsage) + kRunnerUsage);
  p.Positionals(&inputs).Value("--seeds", seeds_arg).Value("--seed-list", seeds_arg).List("--methods", &methods);
  p.Value("--params", &params).Value("--out", &out).Flag("--quiet", &opt.quiet);
  AddRunnerOptions(&p, &ropt);
  if (!p.Parse(args)) return 0;
  const bool runner_given = RunnerOptionGiven(p);
  const bool default_run = inputs.empty();
  if (default_run) inputs.push_back(std::string(GVO_SOURCE_DIR) + "/scenarios/default.yaml");
  if (seeds.empty() && (runner_given || !methods.empty() || !params.empty()))
    throw InputError("--runner, -j, --methods and --params go with --seeds N or --seed-list (a Monte Carlo run)");
  if (!seeds.empty()) {
    SweepSpec spec;
    for (const auto& in : inputs)
      for (const auto& f : ScenarioFiles(in)) spec.scenarios.push_back(fs::absolute(f).lexically_normal().string());
    spec.seeds = seeds;
    spec.methods = methods;
    if (!params.empty()) {
      std::error_code ec;
      if (!fs::is_regular_file(params, ec)) throw InputError(params + ": no such parameters file (--params)");
      LoadEstimatorParams(params);
      spec.params = fs::absolute(params).lexically_normal().string();
    }
    if (out.empty()) out = "out/" + fs::path(inputs.front()).stem().string() + "_mc";
    ropt.quiet = ropt.quiet || opt.quiet;
    return RunSweep(spec, out, ropt) == 0 ? 0 : 1;
  }
  std::vector<std::string> files, file_groups;
  for (const auto& in : inputs)
    for (const auto& f : ScenarioFiles(in)) {
      files.push_back(f);
      const fs::path p = fs::path(in).lexically_normal();
      file_groups.push_back(fs::is_directory(p) ? (p.filename().empty() ? p.parent_path().filename() : p.filename()).string()
                                                : "files");
    }
  const bool many = files.size() > 1 || fs::is_directory(inputs.front());
  // read every scenario before running any: a typo fails in a second, not after an hour
  std::vector<Scenario> scenarios;
  std::set<std::string> names;
  for (const auto& f : files) {
    scenarios.push_back(LoadScenario(f));
    if (many && !names.insert(scenarios.back().name).second)
      throw InputError(f + ": name '" + scenarios.back().name +
                       "' is used by another scenario of this run; each needs its own output folder");
  }
  if (out.empty())
    out = "out/" + (many ? fs::path(inputs.front()).filename().string() : scenarios.front().name);
  opt.progress = !opt.quiet && isatty(STDERR_FILENO) && std::getenv("CI") == nullptr;

  if (!many) {
    const RunFigures f = RunScenario(scenarios.front(), out, opt);
    if (!opt.quiet) {
      std::fprintf(stderr, "gvo run: %s: %.0f m, %.1f s; report %s/report.md\n", f.name.c_str(), f.distance_m, f.total_s,
                   out.c_str());
      for (const auto& w : f.warnings) std::fprintf(stderr, "gvo run: WARNING: %s: %s\n", f.name.c_str(), w.c_str());
    }
    return ReportGates({f});
  }
  DatasetStaging stage(out, {"summary.md", "summary.json"});
  std::vector<RunFigures> runs;
  nlohmann::json summary;
  for (size_t i = 0; i < scenarios.size(); ++i) {
    const std::string dir = fs::path(stage.PathOf(scenarios[i].name + "/report.md")).parent_path().string();
    fs::remove_all(dir);
    runs.push_back(RunScenario(scenarios[i], dir, opt));
    runs.back().dir = scenarios[i].name;
    runs.back().group = file_groups[i];
    summary["runs"].push_back(FiguresJson(runs.back(), false));
    if (!opt.quiet) {
      std::fprintf(stderr, "gvo run: [%zu/%zu] %s: %.0f m, %.1f s\n", i + 1, scenarios.size(), runs.back().name.c_str(),
                   runs.back().distance_m, runs.back().total_s);
      for (const auto& w : runs.back().warnings)
        std::fprintf(stderr, "gvo run: WARNING: %s: %s\n", runs.back().name.c_str(), w.c_str());
    }
  }
  WriteFileAtomically(stage.PathOf("summary.md"), SummaryMarkdown(runs));
  WriteFileAtomically(stage.PathOf("summary.json"), summary.dump(2) + "\n");
  stage.Commit();
  if (!opt.quiet) std::fprintf(stderr, "gvo run: %zu runs; summary %s/summary.md\n", runs.size(), out.c_str());
  return ReportGates(runs);
}

}  // namespace gvo::tools
