// Another draw of a stereo log's pixel noise: a KITTI folder with zero-mean normal noise of
// sigma_grey added to every pixel of every image (rounded, clamped to 0..255), the rest copied.
// The VO variant study runs its variants on a few such copies of the one real clip to measure
// how far the clip's ranking of them is a property of the estimator and how far the draw of
// one recording's noise (its test-retest reliability, docs/camera.md). A copy is a perturbation,
// not new data: sigma should stay below the log's own noise (KITTI's Immerkaer sigma is 2.27).
//   image_l/, image_r/ (or image_0/, image_1/)  the same file names, noise added
//   calib.txt, poses.txt, times.txt              copied when present
// Each image's noise is its own stream, DeriveSeed(DeriveSeed(seed, "image_dither_left" or
// "_right"), frame index), drawn by Rng::ZigguratNormal: the same folder, sigma and seed give
// the same bytes. The folder is staged and renamed into place whole (DatasetStaging).
#pragma once

#include <cstdint>
#include <string>

namespace gvo::tools {

struct DitherOptions {
  double sigma_grey = 1.0;  // in (0, 50]
  uint64_t seed = 1;
};

// Writes the dithered copy of the KITTI folder `folder` to out_dir; returns the pairs written.
// Throws InputError for a folder that is not a KITTI folder (naming what was expected), a bad
// frame (naming its file and index, tools/dataset/stereo_folder.h) or a sigma out of range.
size_t DitherKittiFolder(const std::string& folder, const DitherOptions& options, const std::string& out_dir);

}  // namespace gvo::tools
