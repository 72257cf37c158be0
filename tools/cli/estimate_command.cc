// estimate command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "estimator/gnss/baselines.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/gnss/rinex/rinex.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/truth.h"
#include "tools/io/csv.h"
#include "tools/io/yaml_util.h"
#include "tools/pipeline/estimate.h"
#include "tools/pipeline/estimate_dataset.h"
#include "tools/pipeline/estimate_vo.h"

namespace fs = std::filesystem;

namespace gvo::tools {

namespace {

constexpr const char* kUsage =
    "usage: gvo estimate (--dataset DIR | --obs FILE --nav FILE) --method spp|doppler|tdcp|tdcp_batch|tdcp+vo|tdcp+vo_tight\n"
    "                    [--params FILE] [--lever-arm X,Y,Z] --out DIR [--quiet]\n"
    "       gvo estimate --stereo DIR --method vo [--params FILE] --out DIR [--quiet]\n"
    "\n"
    "Runs one estimator and writes DIR/trajectory.tum, antenna_ecef.csv, satellites.csv and\n"
    "solution.json, and for tdcp and tdcp_batch states.csv (the body velocity of every epoch).\n"
    "--nav takes a comma-separated list of files (e.g. GPS and BeiDou navigation).\n"
    "With --dataset the lever arm comes from DIR/meta.yaml; with field files give\n"
    "--lever-arm (the antenna relative to the vehicle centre, vehicle frame, metres; default 0).\n"
    "--stereo DIR: a stereo image folder (KITTI layout: image_0/ image_1/ or image_l/ image_r/,\n"
    "calib.txt with P0 and P1, optional times.txt); writes trajectory.tum, poses_kitti.txt (the\n"
    "left camera's KITTI poses), vo_frames.csv and solution.json.\n";

// The DATASET's lever arm, or zero for a field log without meta.yaml.
Eigen::Vector3d LeverArmFromMeta(const std::string& meta_path) {
  std::error_code ec;
  if (!fs::exists(meta_path, ec)) return Eigen::Vector3d::Zero();
  return ReadMetaLeverArm(meta_path);
}

}  // namespace

int RunEstimateCommand(const std::vector<std::string>& args) {
  std::string dataset, obs, nav, method, params_path, out, arm_text, stereo;
  bool quiet = false;
  ArgParser p("gvo estimate", kUsage);
  p.Value("--dataset", &dataset).Value("--obs", &obs).Value("--nav", &nav).Value("--method", &method);
  p.Value("--stereo", &stereo).Value("--params", &params_path).Value("--out", &out).Value("--lever-arm", &arm_text);
  p.Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  if (method.empty()) throw InputError("gvo estimate: expected --method spp|doppler|tdcp|tdcp_batch|vo|tdcp+vo|tdcp+vo_tight");
  if (out.empty()) throw InputError("gvo estimate: expected --out DIR");
  Method m;
  if (!ParseMethod(method, &m)) throw InputError("--method: '" + method + "' is not one of: " + MethodList());
  if (m == Method::kVo && stereo.empty() && !dataset.empty()) stereo = dataset;
  if (!stereo.empty() && !NeedsStereo(m))
    throw InputError("--stereo: method '" + method + "' does not take stereo images; expected vo, tdcp+vo or tdcp+vo_tight");
  EstimateInputs in;
  Eigen::Vector3d arm = Eigen::Vector3d::Zero();
  if (m == Method::kVo) {
    if (stereo.empty()) throw InputError("gvo estimate: --method vo expects --stereo DIR (or --dataset DIR)");
    if (!obs.empty() || !nav.empty()) throw InputError("gvo estimate: --method vo takes no GNSS input (--obs, --nav)");
    in.stereo = stereo;
    // a DATASET's lever arm, so that VO is scored at the antenna as the GNSS methods
    for (const fs::path& meta : {fs::path(stereo) / "meta.yaml", fs::path(stereo).parent_path() / "meta.yaml"})
      if (fs::exists(meta)) {
        arm = LeverArmFromMeta(meta.string());
        break;
      }
  } else {
    if (dataset.empty() == (obs.empty() && nav.empty()))
      throw InputError("gvo estimate: expected either --dataset DIR or both --obs FILE and --nav FILE");
    if (!dataset.empty()) {
      in = DatasetInputs(dataset);
      arm = LeverArmFromMeta(dataset + "/meta.yaml");
    } else if (obs.empty() || nav.empty()) {
      throw InputError("gvo estimate: --obs and --nav go together");
    } else {
      in.obs = obs, in.nav = nav;
    }
    // the fusions run VO over the images first
    if (NeedsStereo(m)) {
      if (!stereo.empty()) in.stereo = stereo;
      if (in.stereo.empty()) throw InputError("gvo estimate: --method " + method + " expects --dataset DIR or --stereo DIR");
    }
  }
  if (!arm_text.empty()) arm = ParseLeverArmArg(arm_text);
  const EstimatorParams params = params_path.empty() ? EstimatorParams{} : LoadEstimatorParams(params_path);
  EstimateDatasetOptions opt;
  opt.progress = !quiet;
  const DatasetEstimate r = RunEstimator(m, in, arm, params, out, opt);
  if (quiet) return 0;
  if (m == Method::kVo)
    std::fprintf(stderr, "gvo estimate: vo: %zu frames in %.3f s (read %.3f s, vo %.3f s: %.1f frames/s) -> %s\n",
                 r.epochs, r.read_s + r.estimate_s, r.read_s, r.estimate_s,
                 r.estimate_s > 0 ? r.epochs / r.estimate_s : 0.0, out.c_str());
  else
    std::fprintf(stderr,
                 "gvo estimate: %s: %zu epochs in %.3f s (read %.3f s, estimate %.3f s; per epoch median %.0f us, "
                 "p95 %.0f us) -> %s\n",
                 method.c_str(), r.epochs, r.timing.total_s, r.timing.read_s, r.timing.estimate_s,
                 r.timing.median_update_us, r.timing.p95_update_us, out.c_str());
  return 0;
}

}  // namespace gvo::tools
