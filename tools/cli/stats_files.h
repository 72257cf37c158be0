// The stats.json inputs of the compare commands (gvo gnss-compare, gvo image-compare).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace gvo::tools {

// p, or p/stats.json when p is a folder.
std::string StatsJsonPath(const std::string& p);
// The JSON document at path; InputError naming the file and the byte when it is not JSON
// ("expected a TOOL stats.json").
nlohmann::json ReadStatsJson(const std::string& path, const std::string& tool);

}  // namespace gvo::tools
