// `gvo estimate --stereo DIR --method vo`: stereo visual odometry on an image
// folder (tools/dataset/stereo_folder.h) and its output folder:
//   trajectory.tum   one pose per frame: the vehicle frame v in g (g = the first
//                    frame's vehicle frame), t = the frame time (s)
//   poses_kitti.txt  the same poses as KITTI odometry rows: the left camera in the first
//                    frame's camera frame, T_c0_ck (row-major 3x4; gvo evaluate --truth KITTI)
//   vo_frames.csv    per frame: status (ok, initialised, few_features,
//                    tracking_lost, rejected_motion), keyframe, feature counts,
//                    the translation sigma of the pose against the map, timing
//   solution.json    method, the vo parameters, frame counts by status, timing
//                    (per-frame median and p95, frames per second on one core)
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimator/vo/stereo_vo.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

struct VoRun {
  std::vector<est::VoFrame> frames;
  double read_s = 0.0, estimate_s = 0.0;  // image loading, VO
};

// The p-quantile (0..1) of the per-frame VO time (VoFrame::total_us), in microseconds.
double PerFrameUs(const VoRun& run, double p);

// Runs VO over every frame of the folder. `progress` prints a line on a terminal.
VoRun RunVo(const StereoFolder& folder, const est::VoOptions& options, bool progress);

// Writes the output folder (staged, renamed into place).
// r_rv_inv: the antenna lever arm of the vehicle (from a DATASET's meta.yaml), recorded
// in solution.json so that `gvo evaluate` scores VO at the antenna as the GNSS methods.
void WriteVoEstimate(const std::string& dir, const StereoFolder& folder, const VoRun& run,
                     const est::VoOptions& options, const Eigen::Vector3d& r_rv_inv = Eigen::Vector3d::Zero());

// The `vo:` parameters as the params file names them (vo.frontend.max_features, ..., vo.qc):
// solution.json's "parameters.vo" and the base values of `gvo tune`'s vo keys.
nlohmann::ordered_json VoParamsJson(const est::VoOptions& options);

// Parses the `vo:` section of a parameters file into `o` (keys as VoOptions' fields;
// frontend keys under vo.frontend). Throws InputError naming file and key.
void ReadVoOptions(StrictMap* vo, est::VoOptions* o);

}  // namespace gvo::tools
