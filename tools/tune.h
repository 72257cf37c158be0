// `gvo tune`: a search over estimator parameters, scored by the segment drift
// on simulated scenarios, with held-out seeds for cross-validation.
//
// The sweep file (SPACE.yaml, docs/tune.md) names
//   scenarios      scenario files or folders (relative to the sweep file)
//   train_seeds    the seeds the search scores candidates on
//   heldout_seeds  seeds it never sees, scored only for the report
//   method         the estimator (spp, doppler, tdcp, tdcp_batch; vo, tdcp+vo, tdcp+vo_tight on the
//                  scenario's rendered stereo images)
//   base_params    an optional params file the candidates override (default: the in-code defaults)
//   objective      mean drift over length_m segments in % of L, plus worst_weight times the worst one
//   search         methods (grid, random, coordinate), budget (evaluations), seed, threads
//   parameters     dotted params keys (tdcp.robust_k, tdcp.qc[0], vo.frontend.max_features, ...; `keys:` ties several to
//                  one value) with `grid: [..]` or `range: [lo, hi]` (+ `log: true`, `integer: true`)
//
// Each (scenario, seed) is simulated once into a cache folder (a DATASET; camera off, or for
// the stereo methods the scenario's camera with the PNGs on disk). A
// candidate is a set of key = value overrides of the base params; its params are built by
// writing those overrides into the base params YAML and parsing the result with the params
// parser of `gvo estimate` (tools/estimate.h), so an unknown key or a value out of range is an
// error. Candidates are scored by an Evaluator: a function from a list of candidates and a list
// of datasets to their per-dataset segment drifts (ScoreInProcess: estimate + evaluate in this
// process, one thread per core; another evaluator may route the same work through a job runner).
//
// The searches, each limited to `budget` distinct candidates:
//   grid        the full factorial: each grid list as given; each range at n levels (lo..hi,
//               log-spaced with log), n the largest with the product <= budget
//   random      the base point, then uniform (log-uniform) draws from the ranges and the lists
//   coordinate  compass search (Kolda, Lewis and Torczon, SIAM Review 45(3), 2003): from the
//               base point, all 2d coordinate steps at once; move to the best if it improves,
//               else halve the steps (a list parameter steps one entry)
// The output folder (staged, renamed into place) holds best_params.yaml (readable by
// `gvo estimate --params`), evaluations.csv, report.md and sensitivity_<name>.png (one curve
// per parameter through the optimum, the others held at it).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/estimate.h"
#include "tools/evaluate.h"
#include "tools/jobs.h"

namespace gvo::tools {

// One searched dimension: one value given to one or more params keys.
struct TuneParameter {
  std::string name;               // for plots and tables (the key by default)
  std::vector<std::string> keys;  // dotted params keys, "section.key" or "section.key[i]"
  std::vector<std::string> grid;  // the listed values (YAML scalars), or empty for a range
  double lo = 0.0, hi = 0.0;      // the range
  bool log = false;               // range sampled in log space (lo > 0)
  bool integer = false;           // range values rounded to whole numbers
  std::string where;              // "FILE:LINE" for messages
  bool is_range() const { return grid.empty(); }
};

struct TuneObjective {
  double length_m = 50.0;     // segment length L
  double worst_weight = 0.0;  // objective = mean % + worst_weight * max %
  bool IsValid(std::string* why) const;
};

struct TuneSearch {
  std::vector<std::string> methods = {"coordinate"};  // the first one's best is written
  int budget = 30;          // distinct candidates per search
  uint64_t seed = 1;        // random search
  int threads = 0;          // 0: one per core
  int sensitivity_points = 7;  // per range parameter; 0: no sensitivity curves
  bool IsValid(std::string* why) const;
};

struct TuneSpace {
  std::string file;
  std::vector<std::string> scenario_files;  // resolved, in order
  std::vector<uint64_t> train_seeds, heldout_seeds;
  std::string method = "tdcp";
  std::string base_params_file;  // resolved, or empty
  std::string base_params_yaml;  // its text (or "")
  TuneObjective objective;
  TuneSearch search;
  std::vector<TuneParameter> parameters;
};

// Reads and checks a sweep file: every key known, every value of the
// parameters accepted by the params parser. Throws InputError naming
// FILE:LINE, the key and what was expected.
TuneSpace ParseTuneSpace(const std::string& text, const std::string& file, const std::string& base_dir);
TuneSpace LoadTuneSpace(const std::string& path);

// A candidate: one value per parameter (in TuneSpace::parameters order), as YAML scalars.
using TunePoint = std::vector<std::string>;

// The params YAML of a candidate: the base params with the point's overrides.
std::string CandidateParamsYaml(const TuneSpace& space, const TunePoint& point);
// Builds the params through the params parser. Throws InputError.
EstimatorParams CandidateParams(const TuneSpace& space, const TunePoint& point);
// The base params' own values of the parameters (the first key of each).
TunePoint BasePoint(const TuneSpace& space);

// A simulated dataset to score on.
struct TuneDataset {
  std::string scenario;  // the scenario file (absolute), for a job runner
  std::string name;     // "<scenario>_seed<N>"
  std::string dir;      // the DATASET folder
  uint64_t seed = 0;
  Eigen::Vector3d r_rv_inv = Eigen::Vector3d::Zero();
  EvaluateOptions evaluation;  // the scenario's, with the objective's length
};
// Simulates each (scenario, seed) into cache_dir unless already there (same
// scenario bytes, seed and camera). Camera off, except for the stereo methods (vo, tdcp+vo,
// tdcp+vo_tight): then the scenario's camera renders stereo/ (PNGs), with the world's textures
// derived from the seed as `gvo job` derives them.
std::vector<TuneDataset> PrepareDatasets(const TuneSpace& space, const std::vector<uint64_t>& seeds,
                                         const std::string& cache_dir, bool quiet);

struct Candidate {
  std::string params_yaml;  // what `gvo estimate --params` would read
  EstimatorParams params;
};
struct DatasetScore {
  bool ok = false;
  std::string error;              // why not ok
  std::vector<double> drift_m;    // per segment of the objective's length
  std::vector<double> drift_pct;
};
// scores[c][d]: candidate c on dataset d.
using TuneEvaluator = std::function<std::vector<std::vector<DatasetScore>>(
    const std::vector<Candidate>& candidates, const std::vector<TuneDataset>& datasets)>;
// Estimate + evaluate in this process, `threads` threads (0: one per core) over
// the (candidate, dataset) pairs; scratch folders under work_dir. vo runs as `gvo estimate
// --dataset D --method vo` (RunVo on the stereo folder, WriteVoEstimate) and the fusions as
// `gvo estimate --method tdcp+vo`; every estimate is scored by Evaluate with the scenario's
// evaluation options, as `gvo run` scores it (VO: aligned over evaluation.vo_align_m before
// each section, sections from evaluation.segment_offset_m).
TuneEvaluator InProcessEvaluator(const std::string& method, double length_m, int threads,
                                 const std::string& work_dir);
// The same scores through a job runner (tools/jobs.h: a local process pool, GNU parallel or
// a Slurm array): one `gvo job` per (candidate, dataset), each simulating its scenario at the
// dataset's seed (so a cluster needs no shared cache), its params file under work_dir (a
// stereo method must be among the scenario's estimators: the job runs those). Each
// batch the search asks for is one job list. The scores equal InProcessEvaluator's when the
// scenario's evaluation already holds length_m (tune_test).
TuneEvaluator JobRunnerEvaluator(const std::string& method, double length_m, const RunnerOptions& runner,
                                 const std::string& work_dir);

// Pooled over datasets: the figures of one candidate.
struct TuneFigures {
  bool ok = false;
  size_t segments = 0;
  double mean_m = 0.0, mean_pct = 0.0, max_m = 0.0, max_pct = 0.0;
  double objective = 0.0;  // +inf when a dataset failed
};
TuneFigures Summarise(const std::vector<DatasetScore>& per_dataset, const TuneObjective& objective);

struct TuneEvaluation {
  std::string search;  // which search asked for it ("grid", ..., "base", "sensitivity")
  int index = 0;       // within that search
  TunePoint point;
  TuneFigures figures;
  std::string error;
};
struct SearchResult {
  std::string method;
  std::vector<TuneEvaluation> trace;  // in evaluation order
  size_t best = 0;                    // index into trace
};
// Runs one search. score() is called with batches of points and returns
// their figures.
using PointScorer = std::function<std::vector<TuneFigures>(const std::vector<TunePoint>&)>;
SearchResult RunSearch(const TuneSpace& space, const std::string& method, const PointScorer& score);

// `gvo tune SPACE.yaml --out DIR [--cache DIR] [--quiet]`.
int RunTuneCommand(const std::vector<std::string>& args);
extern const char* const kTuneUsage;

}  // namespace gvo::tools
