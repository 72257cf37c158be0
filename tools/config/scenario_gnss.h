// The gnss: section of a scenario file (internal to tools/config/scenario.cc): the start,
// the constellations or the navigation file, the receiver profile, the error models with
// their switches and scales, the tracking model, dropouts and the streams' seeds
// (docs/scenario.md). Throws InputError naming FILE:LINE and the key.
#pragma once

#include <string>

#include "tools/config/scenario.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

void ParseGnss(StrictMap m, const std::string& base_dir, Scenario* s);

// A path of a scenario file, relative to its folder (empty and absolute paths unchanged).
std::string ResolveScenarioPath(const std::string& base_dir, const std::string& p);

}  // namespace gvo::tools
