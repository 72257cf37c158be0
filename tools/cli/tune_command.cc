// tune command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"
#include "tools/cli/runner_option.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "sensors/common/error.h"
#include "tools/config/method.h"
#include "tools/config/scenario.h"
#include "tools/dataset/dataset.h"
#include "tools/tune/report.h"
#include "tools/tune/tune.h"

namespace fs = std::filesystem;

namespace gvo::tools {

const char* const kTuneUsage =
    "usage: gvo tune SPACE.yaml --out DIR [--cache DIR] [--quiet] [--runner pool|parallel|slurm ...]\n"
    "  Searches estimator parameters on simulated scenarios (docs/tune.md). SPACE.yaml names the\n"
    "  scenarios, train and held-out seeds, the objective, the parameters and the searches.\n"
    "  --out DIR    best_params.yaml, report.md, evaluations.csv, sensitivity_<name>.png\n"
    "  --cache DIR  the simulated datasets (default: DIR.cache beside --out); reused when the\n"
    "               scenario and seed are unchanged\n"
    "  --runner R   score the candidates as `gvo job`s through a runner (each search batch one job\n"
    "               list; a job simulates its own scenario) instead of in this process; runner\n"
    "               options below\n";

int RunTuneCommand(const std::vector<std::string>& args) {
  std::string space_path, out, cache;
  bool quiet = false;
  RunnerOptions runner;
  ArgParser p("gvo tune", std::string(kTuneUsage) + kRunnerUsage);
  p.Positional(&space_path, "one sweep file").Value("--out", &out).Value("--cache", &cache).Flag("--quiet", &quiet);
  AddRunnerOptions(&p, &runner);
  if (!p.Parse(args)) return 0;
  // --fresh alone keeps the in-process evaluator
  const bool runner_given = RunnerOptionGiven(p, /*count_fresh=*/false);
  if (space_path.empty()) throw InputError("gvo tune: expected a sweep file SPACE.yaml (see --help)");
  if (out.empty()) throw InputError("gvo tune: expected --out DIR (see --help)");
  const TuneSpace space = LoadTuneSpace(space_path);
  {
    std::string o = out;
    while (o.size() > 1 && o.back() == '/') o.pop_back();
    if (cache.empty()) cache = o + ".cache";
  }
  if (runner_given) {
    std::string why;
    if (runner.emit_only)
      throw InputError("gvo tune: --emit-only: a search needs the scores of one batch before it plans the next; use "
                       "--runner parallel or slurm (which wait), or gvo sweep --emit-only for a fixed job list");
    runner.quiet = runner.quiet || quiet;
    if (!runner.IsValid(&why)) throw InputError("gvo tune: " + why);
  }
  if (runner_given && NeedsStereo(space.method))
    // a job runs the scenario's estimators of that method (tools/batch/jobs.h JobScenario)
    for (const auto& f : space.scenario_files) {
      bool listed = false;
      for (const auto& e : LoadScenario(f).estimators) listed = listed || e.method == space.method;
      if (!listed)
        throw InputError("gvo tune: --runner: a job runs the estimators its scenario lists, and " + f +
                         " lists no " + MethodName(space.method) + "; expected " + MethodName(space.method) +
                         " in its estimators (or no --runner: the in-process evaluator)");
    }
  {
    // the tune locks both; one folder for both would refuse itself
    std::error_code ec;
    const fs::path a = fs::absolute(out).lexically_normal(), b = fs::absolute(cache).lexically_normal();
    if ((b.string() + "/").rfind(a.string() + "/", 0) == 0)
      throw InputError("--cache " + cache + ": must not be --out or inside it (--out is replaced whole)");
  }
  DatasetStaging stage(out, {"report.md"});
  TuneRunOptions opt;
  opt.cache_dir = cache;
  opt.work_dir = fs::path(stage.PathOf("work/.keep")).parent_path().string();
  if (runner_given) opt.runner = runner;
  opt.quiet = quiet;
  opt.fresh = runner.fresh;
  const TuneRun run = RunTune(space, opt);
  WriteTuneReport(fs::path(stage.PathOf("report.md")).parent_path().string(), space, space_path, cache, run);
  {
    std::error_code ec;
    fs::remove_all(opt.work_dir, ec);
  }
  stage.Commit();
  if (!quiet)
    std::fprintf(stderr, "gvo tune: best objective %.4f (base %.4f); %s/best_params.yaml, %s/report.md\n",
                 run.best_train.objective, run.base_train.objective, out.c_str(), out.c_str());
  return 0;
}

}  // namespace gvo::tools
