// The output folder of `gvo evaluate`: metrics.json and the PNG plots.
//
// WriteEvaluation() writes metrics.json (every figure, the input paths, the
// ENU origin, the parameters), overhead.png, error_vs_distance.png,
// segment_drift.png and satellites.png (only when some estimate folder holds
// satellites.csv; otherwise metrics.json says why it is missing). Statistics
// over no values (NaN) are null in metrics.json. Everything is computed and
// rendered in memory first; each file is then written atomically,
// metrics.json last. A failed run writes nothing.
//
// Evaluation is the result of Evaluate() (tools/eval/evaluate.h, which includes
// this header).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace gvo::tools {

struct Evaluation;

// The PNG files of an evaluation, rendered in memory: {file name, bytes}.
// A plot that does not apply is absent; `notes` receives the reason.
std::vector<std::pair<std::string, std::string>> RenderEvaluationPlots(const Evaluation& ev,
                                                                       std::vector<std::string>* notes);
// The metrics.json text; `plots` lists the PNGs written and `plot_notes` why others are missing.
std::string MetricsJson(const Evaluation& ev, const std::vector<std::string>& plots,
                        const std::vector<std::string>& plot_notes);
// Renders everything, then writes OUT_DIR/metrics.json and the PNGs (created
// if needed; stale PNGs of plots that no longer apply are removed).
void WriteEvaluation(const std::string& out_dir, const Evaluation& ev);

}  // namespace gvo::tools
