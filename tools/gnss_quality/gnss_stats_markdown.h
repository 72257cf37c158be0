// stats.md of `gvo gnss-stats` (tools/gnss_quality/gnss_stats.h): the summary table of
// MEASURED.md, population/arcs/LLI, CMC and Doppler, the tables by elevation and by C/N0, the DD
// tables and, with a truth, the route, the slow error, the tracking by motion and the gap DDs.
#pragma once

#include <string>
#include <vector>

#include "tools/gnss_quality/gnss_stats_inputs.h"
#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools {

// The stats.md text; plots: the PNG file names it shows.
std::string GnssStatsMarkdown(const GnssStats& s, const GnssStatsInputs& in,
                              const std::vector<std::string>& plots);

}  // namespace gvo::tools
