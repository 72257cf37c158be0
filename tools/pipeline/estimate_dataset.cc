#include "tools/pipeline/estimate_dataset.h"

#include <optional>

#include "sensors/common/error.h"

namespace gvo::tools {

EstimateInputs DatasetInputs(const std::string& dataset_dir) {
  return {dataset_dir + "/gnss/obs.rnx", dataset_dir + "/gnss/nav.rnx", dataset_dir};
}

DatasetEstimate EstimateDataset(Method method, const std::string& dataset_dir, const Eigen::Vector3d& r_rv_inv,
                                const EstimatorParams& params, const std::string& out_dir,
                                const EstimateDatasetOptions& opt) {
  return RunEstimator(method, DatasetInputs(dataset_dir), r_rv_inv, params, out_dir, opt);
}

DatasetEstimate RunEstimator(Method method, const EstimateInputs& in, const Eigen::Vector3d& r_rv_inv,
                             const EstimatorParams& params, const std::string& out_dir,
                             const EstimateDatasetOptions& opt) {
  DatasetEstimate r;
  // vo and the fusions: VO over the pairs first (or the VO given)
  std::optional<StereoFolder> own_folder;
  VoRun own_vo;
  const StereoFolder* folder = opt.stereo;
  const VoRun* vo = opt.vo;
  if (NeedsStereo(method) && !vo) {
    own_folder = OpenStereoFolder(in.stereo);
    if (method != Method::kVo && own_folder->layout != "dataset")
      throw InputError(in.stereo + ": --method " + MethodName(method) +
                       " needs frame times in GPS time (a DATASET's stereo/frames.csv)");
    est::VoOptions vo_options = params.vo;
    vo_options.keep_observations = method == Method::kTdcpVoTight;
    own_vo = RunVo(*own_folder, vo_options, opt.progress);
    folder = &*own_folder;
    vo = &own_vo;
    r.vo_s = own_vo.estimate_s;
  }
  if (method == Method::kVo) {
    WriteVoEstimate(out_dir, *folder, *vo, params.vo, LeverArmOf(params, r_rv_inv));
    r.epochs = vo->frames.size();
    r.estimate_s = vo->estimate_s;
    r.read_s = vo->read_s;
    r.median_update_us = PerFrameUs(*vo, 0.5);
    return r;
  }
  const std::string& obs = in.obs;
  const std::string& nav = in.nav;
  est::TdcpStats stats;
  std::optional<est::VoFusion> fusion;
  if (vo) fusion = est::VoFusion{&vo->frames, folder->rig, false};
  const est::Trajectory traj =
      Estimate(method, obs, nav, r_rv_inv, params, &r.timing, &stats, fusion ? &*fusion : nullptr);
  WriteEstimate(out_dir, traj, params, r.timing, stats, opt.obs_label.empty() ? obs : opt.obs_label,
                opt.nav_label.empty() ? nav : opt.nav_label);
  r.epochs = traj.epochs.size();
  r.estimate_s = r.timing.estimate_s + r.vo_s;
  r.median_update_us = r.timing.median_update_us;
  r.read_s = r.timing.read_s;
  return r;
}

}  // namespace gvo::tools
