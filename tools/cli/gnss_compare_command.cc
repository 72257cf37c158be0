// gnss compare command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"

#include <nlohmann/json.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>

#include "tools/cli/stats_files.h"
#include "tools/gnss_quality/gnss_compare.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/dataset/dataset.h"
#include "tools/io/csv.h"

using nlohmann::json;

namespace gvo::tools {

const char* const kGnssCompareUsage =
    "usage: gvo gnss-compare --real STATS.json --sim STATS.json[,STATS.json...] [--system G|E|C]\n"
    "                        [--tolerance X] --out DIR [--quiet]\n"
    "\n"
    "Lists the statistics of simulated logs (gvo gnss-stats of one or more runs of a receiver\n"
    "profile) beside those of a real log: the real value, the runs' mean (least-largest), the\n"
    "relative difference and whether it is within the tolerance; then the DD bins, pooled.\n"
    "Writes DIR/compare.md and DIR/compare.json; DIR appears whole or not at all.\n"
    "  --real FILE    stats.json of the real log (or its folder)\n"
    "  --sim FILES    stats.json of the simulated runs (or their folders), comma-separated\n"
    "  --system S     G (default), E or C\n"
    "  --tolerance X  relative tolerance, a fraction (default 0.3)\n"
    "  --out DIR      output folder (required)\n"
    "  --quiet        print nothing on success\n";

int RunGnssCompareCommand(const std::vector<std::string>& args) {
  std::string real_arg, sim_arg, system = "G", tol_text, out;
  bool quiet = false;
  ArgParser p("gvo gnss-compare", kGnssCompareUsage);
  p.Value("--real", &real_arg).Value("--sim", &sim_arg).Value("--system", &system);
  p.Value("--tolerance", &tol_text).Value("--out", &out).Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  if (real_arg.empty()) throw InputError("--real: required (a gvo gnss-stats stats.json)");
  if (sim_arg.empty()) throw InputError("--sim: required (one or more gvo gnss-stats stats.json, comma-separated)");
  if (out.empty()) throw InputError("--out: required");
  if (system != "G" && system != "E" && system != "C") throw InputError("--system: expected G, E or C, not '" + system + "'");
  double tol = 0.3;
  if (!tol_text.empty()) {
    if (!ParseFinite(tol_text, &tol) || !(tol > 0.0 && tol < 10.0))
      throw InputError("--tolerance: expected a fraction in (0, 10), not '" + tol_text + "'");
  }
  const std::string real_path = StatsJsonPath(real_arg);
  const json real = ReadStatsJson(real_path, "gvo gnss-stats");
  std::vector<json> sims;
  std::vector<std::string> names;
  for (size_t start = 0;;) {
    const size_t comma = sim_arg.find(',', start);
    const std::string p = sim_arg.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (p.empty()) throw InputError("--sim: an empty file name in '" + sim_arg + "'");
    names.push_back(StatsJsonPath(p));
    sims.push_back(ReadStatsJson(names.back(), "gvo gnss-stats"));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const GnssCompare c = CompareGnssStats(real, sims, system, tol, real_path, names);
  const std::string md = GnssCompareMarkdown(c, real_path, names);
  const std::string js = GnssCompareJson(c, real_path, names);
  DatasetStaging stage(out, {"compare.json"});
  WriteFileAtomically(stage.PathOf("compare.md"), md);
  WriteFileAtomically(stage.PathOf("compare.json"), js);
  stage.Commit();
  if (!quiet)
    std::cout << "gvo gnss-compare: " << c.within << " of " << c.compared << " statistics within +-"
              << FormatFixed(100.0 * tol, 0) << " %; " << out << "/compare.md\n";
  return 0;
}

}  // namespace gvo::tools
