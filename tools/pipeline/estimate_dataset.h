// One estimator on a DATASET folder, as `gvo estimate --dataset DIR --method M` runs it:
// the GNSS methods on gnss/obs.rnx and gnss/nav.rnx, vo on stereo/, and the fusions
// (tdcp+vo, tdcp+vo_tight) on both, VO first. `gvo estimate`, `gvo run` and the tuning
// evaluator all dispatch here, so a method runs the same way wherever it is scored.
#pragma once

#include <string>

#include <Eigen/Core>

#include "tools/config/method.h"
#include "tools/pipeline/estimate.h"
#include "tools/pipeline/estimate_vo.h"

namespace gvo::tools {

// What an estimator reads: RINEX observations and navigation (the GNSS methods and the
// fusions) and a stereo folder (vo and the fusions: a DATASET or its stereo/; vo also a
// KITTI folder).
struct EstimateInputs {
  std::string obs, nav, stereo;
};
// A DATASET's files: gnss/obs.rnx, gnss/nav.rnx and the folder itself for stereo/.
EstimateInputs DatasetInputs(const std::string& dataset_dir);

struct EstimateDatasetOptions {
  // VO already run on the dataset's pairs (with keep_observations, and the parameters'
  // vo: options) and its folder, reused by vo and the fusions instead of running VO again;
  // both null: VO runs here on stereo/.
  const VoRun* vo = nullptr;
  const StereoFolder* stereo = nullptr;
  // the RINEX paths written into solution.json (empty: the files read)
  std::string obs_label, nav_label;
  bool progress = false;  // VO's progress line on a terminal
};

// What the method did: epochs (frames for vo), its time (VO included when it ran here) and
// the per-epoch (per-frame) median, in microseconds.
struct DatasetEstimate {
  size_t epochs = 0;
  double estimate_s = 0.0, median_update_us = 0.0;
  double read_s = 0.0;    // reading the inputs (the images for vo)
  EstimateTiming timing;  // the GNSS methods' timing (zero for vo)
  double vo_s = 0.0;      // the VO run here (0 when reused)
};

// Runs `method` on its inputs with the lever arm r_rv_inv (the parameters' own lever_arm_m
// first) and writes its output folder out_dir (staged, renamed into place). Throws
// InputError for inputs that lack what the method needs (a fusion needs the frame times
// of a DATASET's stereo/frames.csv).
DatasetEstimate RunEstimator(Method method, const EstimateInputs& in, const Eigen::Vector3d& r_rv_inv,
                             const EstimatorParams& params, const std::string& out_dir,
                             const EstimateDatasetOptions& opt = {});
// RunEstimator on DatasetInputs(dataset_dir).
DatasetEstimate EstimateDataset(Method method, const std::string& dataset_dir, const Eigen::Vector3d& r_rv_inv,
                                const EstimatorParams& params, const std::string& out_dir,
                                const EstimateDatasetOptions& opt = {});

}  // namespace gvo::tools
