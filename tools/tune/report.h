// The output folder of `gvo tune`: best_params.yaml (readable by `gvo estimate --params`),
// evaluations.csv, report.md, search_trace.png and sensitivity_<name>.png (one curve per
// parameter through the optimum, the others held at it).
#pragma once

#include <string>

#include "tools/tune/tune.h"

namespace gvo::tools {

// Writes every file of the report into dir (a staging folder: the caller renames it into
// place). space_path and cache_dir are named in the report.
void WriteTuneReport(const std::string& dir, const TuneSpace& space, const std::string& space_path,
                     const std::string& cache_dir, const TuneRun& run);

}  // namespace gvo::tools
