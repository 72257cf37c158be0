#include "tools/dataset/image_dither.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/png_io.h"
#include "sensors/common/rng.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/stereo_folder.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

void AddNoise(double sigma_grey, uint64_t stream_seed, cv::Mat* grey) {
  Rng rng(stream_seed);
  for (int r = 0; r < grey->rows; ++r) {
    uint8_t* row = grey->ptr<uint8_t>(r);
    for (int c = 0; c < grey->cols; ++c) {
      const double v = std::round(row[c] + sigma_grey * rng.ZigguratNormal());
      row[c] = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
    }
  }
}

}  // namespace

size_t DitherKittiFolder(const std::string& folder, const DitherOptions& o, const std::string& out_dir) {
  if (!(o.sigma_grey > 0.0 && o.sigma_grey <= 50.0))
    throw InputError("--sigma: expected a noise sigma in (0, 50] grey levels");
  const StereoFolder f = OpenStereoFolder(folder);
  if (f.layout != "kitti")
    throw InputError(folder + ": expected a KITTI folder (image_l/ and image_r/, or image_0/ and image_1/, with calib.txt)");
  std::error_code ec;
  if (fs::exists(out_dir) && fs::equivalent(fs::path(folder), fs::path(out_dir), ec))
    throw InputError(out_dir + ": --out is the input folder; expected a new folder");
  DatasetStaging stage(out_dir, {"calib.txt"});
  for (const char* name : {"calib.txt", "poses.txt", "times.txt"}) {
    const fs::path p = fs::path(folder) / name;
    if (fs::exists(p)) fs::copy_file(p, stage.PathOf(name));
  }
  const std::string left_dir = fs::path(f.left.front()).parent_path().filename().string();
  const std::string right_dir = fs::path(f.right.front()).parent_path().filename().string();
  const uint64_t left_seed = DeriveSeed(o.seed, "image_dither_left"), right_seed = DeriveSeed(o.seed, "image_dither_right");
  for (size_t i = 0; i < f.left.size(); ++i)
    for (bool right : {false, true}) {
      cv::Mat grey = LoadStereoImage(f, i, right);
      AddNoise(o.sigma_grey, DeriveSeed(right ? right_seed : left_seed, static_cast<uint64_t>(i)), &grey);
      const std::string& src = right ? f.right[i] : f.left[i];
      const std::string out = stage.PathOf((right ? right_dir : left_dir) + "/" + fs::path(src).filename().string());
      const std::vector<uint8_t> png = EncodePng(grey.data, grey.cols, grey.rows, 1, grey.step, 6);
      WriteFileAtomically(out, std::string(png.begin(), png.end()));
    }
  stage.Commit();
  return f.left.size();
}

}  // namespace gvo::tools
