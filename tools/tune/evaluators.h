// The scoring of tuning candidates: the simulated datasets they are scored on, and the
// evaluators (in this process, or as `gvo job`s through a runner) that turn a batch of
// candidates into per-dataset segment drifts, pooled by Summarise into one figure each.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/batch/runner.h"
#include "tools/eval/evaluate.h"
#include "tools/tune/space.h"

namespace gvo::tools {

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
TuneEvaluator InProcessEvaluator(Method method, double length_m, int threads,
                                 const std::string& work_dir);
// The same scores through a job runner (tools/batch/jobs.h: a local process pool, GNU parallel or
// a Slurm array): one `gvo job` per (candidate, dataset), each simulating its scenario at the
// dataset's seed (so a cluster needs no shared cache), its params file under work_dir (a
// stereo method must be among the scenario's estimators: the job runs those). Each
// batch the search asks for is one job list. The scores equal InProcessEvaluator's when the
// scenario's evaluation already holds length_m (tune_test).
// `label`: the estimator's label in the scenarios (an own estimator's; "" for a method's name).
TuneEvaluator JobRunnerEvaluator(Method method, double length_m, const RunnerOptions& runner,
                                 const std::string& work_dir, const std::string& label = "");

// Pooled over datasets: the figures of one candidate.
struct TuneFigures {
  bool ok = false;
  size_t segments = 0;
  double mean_m = 0.0, mean_pct = 0.0, max_m = 0.0, max_pct = 0.0;
  double objective = 0.0;  // +inf when a dataset failed
};
TuneFigures Summarise(const std::vector<DatasetScore>& per_dataset, const TuneObjective& objective);

}  // namespace gvo::tools
