#include "tools/tune/tune.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "sensors/common/error.h"
#include "sensors/common/output_lock.h"
#include "tools/batch/jobs.h"
#include "tools/config/method.h"
#include "tools/tune/score_journal.h"
#include "tools/io/csv.h"

namespace gvo::tools {

namespace {

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The scores of every (point, dataset set) pair, each computed once through the evaluator.
class MemoScorer {
 public:
  MemoScorer(const TuneSpace& space, const TuneEvaluator& evaluator, const std::vector<TuneDataset>& train)
      : space_(space), evaluator_(evaluator), train_(train) {}

  // The figures of pts on data (the train or the held-out datasets); raw receives the
  // per-dataset scores.
  std::vector<TuneFigures> ScoreOn(const std::vector<TunePoint>& pts, const std::vector<TuneDataset>& data,
                                   std::vector<std::vector<DatasetScore>>* raw) {
    const std::string set = &data == &train_ ? "train|" : "held|";
    std::vector<TunePoint> todo;
    std::set<std::string> queued;
    for (const auto& p : pts)
      if (!raw_memo_.count(set + PointKey(p)) && queued.insert(PointKey(p)).second) todo.push_back(p);
    if (!todo.empty()) {
      std::vector<Candidate> cands;
      for (const auto& p : todo) cands.push_back({CandidateParamsYaml(space_, p), CandidateParams(space_, p)});
      const std::vector<std::vector<DatasetScore>> fresh = evaluator_(cands, data);
      estimates_ += static_cast<long>(todo.size() * data.size());
      for (size_t i = 0; i < todo.size(); ++i) raw_memo_[set + PointKey(todo[i])] = fresh[i];
    }
    raw->clear();
    for (const auto& p : pts) raw->push_back(raw_memo_.at(set + PointKey(p)));
    std::vector<TuneFigures> figs;
    for (const auto& r : *raw) figs.push_back(Summarise(r, space_.objective));
    return figs;
  }

  // The searches' scorer: the train figures of each point.
  std::vector<TuneFigures> Train(const std::vector<TunePoint>& pts) {
    std::vector<TunePoint> todo;
    for (const auto& p : pts)
      if (!memo_.count(PointKey(p))) todo.push_back(p);
    if (!todo.empty()) {
      std::vector<std::vector<DatasetScore>> raw;
      const auto figs = ScoreOn(todo, train_, &raw);
      for (size_t i = 0; i < todo.size(); ++i) memo_[PointKey(todo[i])] = figs[i];
    }
    std::vector<TuneFigures> out;
    for (const auto& p : pts) out.push_back(memo_[PointKey(p)]);
    return out;
  }

  long estimates() const { return estimates_; }
  size_t distinct_train() const { return memo_.size(); }

 private:
  const TuneSpace& space_;
  const TuneEvaluator& evaluator_;
  const std::vector<TuneDataset>& train_;
  std::map<std::string, TuneFigures> memo_;
  std::map<std::string, std::vector<DatasetScore>> raw_memo_;  // "train|" or "held|" + PointKey
  long estimates_ = 0;
};

// Parameter i moved through `best`, the others held at it.
SensitivityCurve Sensitivity(const TuneSpace& space, size_t i, const TunePoint& best, MemoScorer* scorer) {
  const auto& p = space.parameters[i];
  std::vector<std::string> vals = p.grid;
  if (p.is_range()) {
    for (int k = 0; k < space.search.sensitivity_points; ++k)
      vals.push_back(FormatNumber(RangeValue(p, k / (space.search.sensitivity_points - 1.0)), p.integer));
    vals.push_back(best[i]);
    std::sort(vals.begin(), vals.end(), [](const std::string& a, const std::string& b) {
      return std::stod(a) < std::stod(b);
    });
    vals.erase(std::unique(vals.begin(), vals.end()), vals.end());
  }
  std::vector<TunePoint> pts;
  for (const auto& v : vals) {
    TunePoint pt = best;
    pt[i] = v;
    pts.push_back(pt);
  }
  const auto figs = scorer->Train(pts);
  SensitivityCurve c;
  double tmp;
  for (const auto& v : vals) c.numeric = c.numeric && ParseFinite(v, &tmp);
  for (size_t k = 0; k < vals.size(); ++k) {
    double x = static_cast<double>(k);
    if (c.numeric) ParseFinite(vals[k], &x);
    c.xs.push_back(x);
    c.labels.push_back(vals[k]);
    c.mean_pct.push_back(figs[k].ok ? figs[k].mean_pct : std::nan(""));
    c.objective.push_back(figs[k].ok ? figs[k].objective : std::nan(""));
  }
  return c;
}

}  // namespace

TuneRun RunTune(const TuneSpace& space, const TuneRunOptions& opt) {
  TuneRun run;
  const OutputLock cache_lock(opt.cache_dir);  // its datasets and scores are this tune's alone
  const auto t0 = std::chrono::steady_clock::now();
  run.train = PrepareDatasets(space, space.train_seeds, opt.cache_dir, opt.quiet);
  run.held = PrepareDatasets(space, space.heldout_seeds, opt.cache_dir, opt.quiet);
  run.simulate_s = SecondsSince(t0);
  // an own estimator runs inside `gvo job`s: through the given runner, else a local pool
  std::optional<RunnerOptions> runner = opt.runner;
  if (!runner && space.method == Method::kExternal) {
    runner = RunnerOptions{};
    runner->jobs = space.search.threads;
    runner->quiet = true;
  }
  // the scores of an earlier tune with this build, method and objective are reused
  const std::string build = runner && !runner->gvo_exe.empty() ? BuildHash(runner->gvo_exe) : SelfBuildHash();
  const std::string identity = build + "|" + MethodName(space.method) + "|" + space.estimator + "|" +
                               std::to_string(space.objective.length_m) + "|" + (runner ? "jobs" : "in-process");
  ScoreJournal journal(opt.cache_dir + "/scores.jsonl", identity, opt.fresh, opt.quiet);
  if (!opt.quiet && journal.loaded() > 0)
    std::fprintf(stderr, "gvo tune: %zu scores of an earlier tune in %s (reused where the key matches)\n",
                 journal.loaded(), journal.path().c_str());
  const TuneEvaluator evaluator = journal.Wrap(
      runner ? JobRunnerEvaluator(space.method, space.objective.length_m, *runner, opt.work_dir, space.estimator)
             : InProcessEvaluator(space.method, space.objective.length_m, space.search.threads, opt.work_dir));
  MemoScorer scorer(space, evaluator, run.train);
  const PointScorer train_scorer = [&](const std::vector<TunePoint>& pts) { return scorer.Train(pts); };

  // the searches from the base point
  run.base_point = BasePoint(space);
  run.base_train = train_scorer({run.base_point}).front();
  for (const auto& m : space.search.methods) {
    const auto ts = std::chrono::steady_clock::now();
    run.results.push_back(RunSearch(space, m, train_scorer));
    run.search_s.push_back(SecondsSince(ts));
    if (!opt.quiet) {
      const auto& r = run.results.back();
      std::fprintf(stderr, "gvo tune: %s: %zu evaluations, best objective %.4f (base %.4f)\n", m.c_str(),
                   r.trace.size(), r.trace.empty() ? kInf : r.trace[r.best].figures.objective,
                   run.base_train.objective);
    }
  }
  const SearchResult& primary = run.results.front();
  if (primary.trace.empty()) throw InputError(space.file + ": the search scored no candidate");
  run.best = primary.trace[primary.best].point;
  run.best_train = primary.trace[primary.best].figures;
  run.kept_base = !(run.best_train.objective < run.base_train.objective);
  if (run.kept_base) run.best = run.base_point, run.best_train = run.base_train;

  // held-out seeds: the base, and each search's best
  std::vector<TunePoint> held_points = {run.base_point};
  for (const auto& r : run.results) held_points.push_back(r.trace[r.best].point);
  std::vector<std::vector<DatasetScore>> held_raw;
  if (!run.held.empty()) run.held_figs = scorer.ScoreOn(held_points, run.held, &held_raw);
  scorer.ScoreOn({run.base_point, run.best}, run.train, &run.train_pair);
  if (!run.held.empty()) scorer.ScoreOn({run.base_point, run.best}, run.held, &run.held_pair);

  // sensitivity: one parameter at a time through the optimum (0 points: none; each costs a scoring)
  if (space.search.sensitivity_points > 0)
    for (size_t i = 0; i < space.parameters.size(); ++i) run.curves.push_back(Sensitivity(space, i, run.best, &scorer));
  run.estimates = scorer.estimates();
  run.distinct_train = scorer.distinct_train();
  run.scores_reused = journal.reused();
  run.scores_recorded = journal.recorded();
  if (!opt.quiet)
    std::fprintf(stderr, "gvo tune: %zu scores reused from %s, %zu computed\n", run.scores_reused,
                 journal.path().c_str(), run.scores_recorded);
  return run;
}

}  // namespace gvo::tools
