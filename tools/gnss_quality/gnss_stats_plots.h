// The PNG histograms of `gvo gnss-stats` (tools/gnss_quality/gnss_stats.h): per scored system,
// C/N0, log10 arc length, DD residual in mm and CMC first difference in cm.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools {

// {file name, PNG bytes}: cn0_G.png, arcs_G.png, dd_G.png, cmc_G.png per system with scored
// sat-epochs.
std::vector<std::pair<std::string, std::string>> RenderGnssStatsPlots(const GnssStats& s);

}  // namespace gvo::tools
