// stats.json of `gvo gnss-stats` (tools/gnss_quality/gnss_stats.h): every figure per system
// (systems.G, ...), the counts, the inputs and the options; figures over no values are null.
#pragma once

#include <string>

#include "tools/gnss_quality/gnss_stats_inputs.h"
#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools {

// The stats.json text (indented by 2, a final newline).
std::string GnssStatsJson(const GnssStats& s, const GnssStatsInputs& in);

}  // namespace gvo::tools
