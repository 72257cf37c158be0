// gvo image-compare: the image statistics of simulated runs against a real folder's, side by
// side (tools/eval/side_by_side.h), as gvo gnss-compare does for receivers. The inputs are
// stats.json files of `gvo image-stats`: one of a real folder (the KITTI clip, say) and one or
// more of simulated runs of a camera profile. Every statistic both sides have is listed with
// the real value, the runs' mean (least-largest), the relative difference and whether it is
// within the tolerance (30 % by default).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/eval/side_by_side.h"

namespace gvo::tools {

struct ImageCompare {
  double tolerance = 0.3;
  std::vector<CompareRow> rows;
  size_t compared = 0, within = 0;
};

// Throws InputError (naming the file in `real_what` / `sim_what`) for a document that is not an
// image-stats stats.json, and for a tolerance outside (0, 10).
ImageCompare CompareImageStats(const nlohmann::json& real, const std::vector<nlohmann::json>& sims, double tolerance,
                               const std::string& real_what, const std::vector<std::string>& sim_what);

std::string ImageCompareMarkdown(const ImageCompare& c, const std::string& real_name,
                                 const std::vector<std::string>& sim_names);
std::string ImageCompareJson(const ImageCompare& c, const std::string& real_name,
                             const std::vector<std::string>& sim_names);

}  // namespace gvo::tools
