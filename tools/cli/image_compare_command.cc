// image-compare command (tools/cli)
#include "tools/cli/args.h"
#include "tools/cli/commands.h"

#include <cstdio>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/cli/stats_files.h"
#include "tools/dataset/dataset.h"
#include "tools/image_quality/image_compare.h"

namespace gvo::tools {

namespace {

constexpr const char* kImageCompareUsage =
    "usage: gvo image-compare --real STATS.json --sim STATS.json[,STATS.json...] [--tolerance X]\n"
    "                         --out DIR [--quiet]\n"
    "\n"
    "Lists the image statistics of simulated runs (gvo image-stats of one or more runs of a\n"
    "camera profile) beside those of a real stereo folder: the real value, the runs' mean\n"
    "(least-largest), the relative difference and whether it is within the tolerance.\n"
    "Writes DIR/compare.md and DIR/compare.json; DIR appears whole or not at all.\n"
    "  --real FILE    stats.json of the real folder (or its folder)\n"
    "  --sim FILES    stats.json of the simulated runs (or their folders), comma-separated\n"
    "  --tolerance X  relative tolerance, a fraction in (0, 10) (default 0.3)\n"
    "  --out DIR      output folder (required)\n"
    "  --quiet        print nothing on success\n";

}  // namespace

int RunImageCompareCommand(const std::vector<std::string>& args) {
  std::string real_arg, out;
  std::vector<std::string> sim_args;
  double tol = 0.3;
  bool quiet = false;
  ArgParser p("gvo image-compare", kImageCompareUsage);
  p.Value("--real", &real_arg).List("--sim", &sim_args).Number("--tolerance", &tol, "(0, 10)");
  p.Value("--out", &out).Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  if (real_arg.empty()) throw InputError("--real: required (a gvo image-stats stats.json)");
  if (sim_args.empty()) throw InputError("--sim: required (one or more gvo image-stats stats.json, comma-separated)");
  if (out.empty()) throw InputError("--out: required");
  const std::string real_path = StatsJsonPath(real_arg);
  const nlohmann::json real = ReadStatsJson(real_path, "gvo image-stats");
  std::vector<nlohmann::json> sims;
  std::vector<std::string> names;
  for (const auto& a : sim_args) {
    if (a.empty()) throw InputError("--sim: an empty file name");
    names.push_back(StatsJsonPath(a));
    sims.push_back(ReadStatsJson(names.back(), "gvo image-stats"));
  }
  const ImageCompare c = CompareImageStats(real, sims, tol, real_path, names);
  const std::string md = ImageCompareMarkdown(c, real_path, names);
  const std::string js = ImageCompareJson(c, real_path, names);
  DatasetStaging stage(out, {"compare.json"});
  WriteFileAtomically(stage.PathOf("compare.md"), md);
  WriteFileAtomically(stage.PathOf("compare.json"), js);
  stage.Commit();
  if (!quiet)
    std::printf("gvo image-compare: %zu of %zu statistics within +-%.0f %%; %s/compare.md\n", c.within, c.compared,
                100.0 * tol, out.c_str());
  return 0;
}

}  // namespace gvo::tools
