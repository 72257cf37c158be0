// paper report command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "tools/eval/paper_report.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/io/csv.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/evaluate.h"
#include "tools/eval/plot.h"
#include "tools/io/yaml_util.h"

namespace fs = std::filesystem;

namespace gvo::tools {

int RunPaperReportCommand(const std::vector<std::string>& args) {
  static const char* kUsage =
      "usage: gvo paper-report RUNS [RUNS ...] --out DIR [--quiet]\n"
      "\n"
      "The paper's tables and figures (Fig. 1, 6, 7, 8 and 9) from `gvo run` output folders of\n"
      "scenarios/paper (found at any depth under RUNS), beside the published numbers:\n"
      "DIR/report.md and DIR/fig*.png. DIR is replaced whole, or left untouched on error.\n";
  std::vector<std::string> roots;
  std::string out;
  bool quiet = false;
  ArgParser p("gvo paper-report", kUsage);
  p.Positionals(&roots).Value("--out", &out).Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  if (roots.empty()) throw InputError("gvo paper-report: expected one or more `gvo run` output folders (see --help)");
  if (out.empty()) throw InputError("gvo paper-report: expected --out DIR (see --help)");
  const PaperReportSummary s = WritePaperReport(roots, out);
  if (!quiet)
    std::fprintf(stderr,
                 "gvo paper-report: %d comparison, %d GPS-only, %d dropout runs; TDCP %.2f %% (%d sections), VO "
                 "%.2f %% (%d); TDCP better on %d; r = %.2f; wrote %s/report.md\n",
                 s.comparison_runs, s.gps_only_runs, s.dropout_runs, s.tdcp_50m_mean_pct, s.sections,
                 s.vo_50m_mean_pct, s.vo_sections, s.tdcp_beats_vo, s.satellites_r, out.c_str());
  return 0;
}

}  // namespace gvo::tools
