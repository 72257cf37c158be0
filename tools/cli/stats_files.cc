#include "tools/cli/stats_files.h"

#include <filesystem>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"

namespace gvo::tools {

std::string StatsJsonPath(const std::string& p) {
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return (std::filesystem::path(p) / "stats.json").string();
  return p;
}

nlohmann::json ReadStatsJson(const std::string& path, const std::string& tool) {
  const std::string text = ReadFileOrThrow(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path + ": not JSON (byte " + std::to_string(e.byte) + "); expected a " + tool + " stats.json");
  }
}

}  // namespace gvo::tools
