// The report of `gvo image-stats`: stats.json, stats.md and the PNG histograms, written whole
// or not at all (tools/dataset/dataset.h DatasetStaging).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/image_quality/image_stats.h"

namespace gvo::tools {

nlohmann::ordered_json ImageStatsJson(const ImageStats& s);
std::string ImageStatsMarkdown(const ImageStats& s, const std::vector<std::string>& plots);
// (file name, PNG bytes)
std::vector<std::pair<std::string, std::string>> RenderImageStatsPlots(const ImageStats& s);
// DIR/stats.json, DIR/stats.md and the plots.
void WriteImageStats(const std::string& out_dir, const ImageStats& s);

}  // namespace gvo::tools
