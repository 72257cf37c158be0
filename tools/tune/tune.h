// `gvo tune` as a library: a search over estimator parameters, scored by the segment drift
// on simulated scenarios, with held-out seeds for cross-validation.
//
// The rooms of tools/tune, bottom to top:
//   space.h       the sweep file (SPACE.yaml, docs/tune.md) and the candidates it spans
//   evaluators.h  the simulated datasets and the evaluators that score candidates on them
//   search.h      the searches (grid, random, coordinate), each within a budget
//   tune.h        this file: the searches, the held-out check and the sensitivity, one run
//   report.h      the run's output folder
//
// Every point is scored once on the train datasets (shared by the searches) and once on
// the held-out ones: the scores of a (point, dataset set) are kept and never computed again.
// The base point is kept when no candidate beats it on the train seeds.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/batch/runner.h"
#include "tools/tune/search.h"

namespace gvo::tools {

struct TuneRunOptions {
  std::string cache_dir;                // the simulated datasets (reused when unchanged)
  std::string work_dir;                 // scratch folders of the evaluators (removed by the caller)
  std::optional<RunnerOptions> runner;  // score as `gvo job`s through a runner; else in this process
  bool quiet = false;                   // no progress lines on stderr
  bool fresh = false;                   // ignore the scores an earlier tune left (CACHE/scores.jsonl)
};

// One parameter moved through the optimum, the others held at it (train seeds).
struct SensitivityCurve {
  std::vector<std::string> labels;  // the values, as YAML scalars
  std::vector<double> xs;           // numeric values, or the index for a list of words
  bool numeric = true;
  std::vector<double> mean_pct, objective;  // NaN where the candidate failed
};

struct TuneRun {
  std::vector<TuneDataset> train, held;
  double simulate_s = 0.0;
  TunePoint base_point, best;
  TuneFigures base_train, best_train;
  bool kept_base = false;               // no candidate beat the base
  std::vector<SearchResult> results;    // one per search method, the first one's best is written
  std::vector<double> search_s;         // each search's wall time
  std::vector<TuneFigures> held_figs;   // held-out: the base, then each search's best
  std::vector<std::vector<DatasetScore>> train_pair, held_pair;  // base and best, per dataset
  std::vector<SensitivityCurve> curves;  // per parameter (empty with sensitivity_points 0)
  long estimates = 0;                   // estimate+evaluate runs in all
  size_t distinct_train = 0;            // distinct candidates scored on the train seeds
  size_t scores_reused = 0;             // (candidate, dataset) scores taken from an earlier tune
  size_t scores_recorded = 0;           // scores this run added to the journal
};

// Runs the searches of `space` (throws InputError when the search scored nothing). The scores
// are kept in CACHE/scores.jsonl (tools/tune/score_journal.h), which a later run reuses; one
// tune at a time on a cache folder (sensors/common/output_lock.h).
TuneRun RunTune(const TuneSpace& space, const TuneRunOptions& opt);

}  // namespace gvo::tools
