// image-stats command (tools/cli)
#include "tools/cli/args.h"
#include "tools/cli/commands.h"

#include <cstdio>

#include "sensors/common/error.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/image_quality/image_stats.h"
#include "tools/image_quality/image_stats_report.h"

namespace gvo::tools {

namespace {

constexpr const char* kImageStatsUsage =
    "usage: gvo image-stats --stereo DIR [--frames N] [--stride K] --out DIR [--quiet]\n"
    "\n"
    "Scores the images of a stereo folder as the visual odometry sees them: photometry (grey\n"
    "histogram, saturation, noise, sharpness, exposure change, vignetting), features (GFTT and\n"
    "ORB counts, grid coverage, corner strength), KLT track survival over 1, 2, 5 and 10 frames\n"
    "with the forward-backward error and the flow, and the stereo match rate and disparities.\n"
    "The same code scores simulated and real folders (docs/image_stats.md). Writes\n"
    "DIR/stats.json, DIR/stats.md and PNG histograms; DIR appears whole or not at all.\n"
    "  --stereo DIR  a DATASET (its stereo/), a DATASET's stereo/ folder, or a KITTI folder\n"
    "                (image_0/ image_1/ or image_l/ image_r/, calib.txt, optional times.txt)\n"
    "  --frames N    score at most N frames (default: all)\n"
    "  --stride K    score every K-th frame (default 1)\n"
    "  --out DIR     output folder (required)\n"
    "  --quiet       print nothing on success\n";

}  // namespace

int RunImageStatsCommand(const std::vector<std::string>& args) {
  std::string stereo, out;
  bool quiet = false;
  ImageStatsOptions o;
  ArgParser p("gvo image-stats", kImageStatsUsage);
  p.Value("--stereo", &stereo).Value("--out", &out).Flag("--quiet", &quiet);
  p.WholeNumber("--frames", &o.max_frames, 1, 10000000).WholeNumber("--stride", &o.stride, 1, 1000);
  if (!p.Parse(args)) return 0;
  if (stereo.empty()) throw InputError("gvo image-stats: expected --stereo DIR (see --help)");
  if (out.empty()) throw InputError("gvo image-stats: expected --out DIR (see --help)");
  const StereoFolder folder = OpenStereoFolder(stereo);
  const ImageStats s = ComputeImageStats(folder, o);
  WriteImageStats(out, s);
  if (!quiet)
    std::printf("image-stats: %zu of %zu frames of %s: GFTT %.0f, stereo match %.2f, 1-frame survival %.3f -> %s\n",
                s.frames_scored, s.frames_total, stereo.c_str(), s.gftt_count.median, s.stereo_match_rate.median,
                s.survival[0], out.c_str());
  return 0;
}

}  // namespace gvo::tools
