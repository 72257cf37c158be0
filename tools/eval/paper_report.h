// `gvo paper-report`: the paper's tables and figures regenerated from `gvo run`
// folders of the three experiments (scenarios/paper), beside the published
// numbers (Congram and Barfoot; ../shared/PAPER.md):
//   Fig. 1  error against distance travelled in the 50 m sections, TDCP and VO
//           (and the other methods of the runs), mean over the sections;
//   Fig. 6  the 250 m GPS-only runs: error from the start against distance,
//           TDCP and Doppler, and the error at 250 m;
//   Fig. 7  the overhead trajectories of each comparison and GPS-only run;
//   Fig. 8  satellites against the TDCP 50 m section error, with Pearson's r;
//   Fig. 9  the dropout runs: error from the start against time, with and without VO.
// The runs are found under the given folders (any depth): a folder holding
// run.json, dataset/ and the estimate folders. A run's experiment comes from its
// scenario name (comparison_*, gps_only_*, dropout_*); several seeds of one
// scenario pool their sections. Every figure is recomputed from the estimates
// and the truth with the evaluation library (tools/eval/evaluate.h), so the report
// does not depend on the scenarios' own evaluation settings.
#pragma once

#include <string>
#include <vector>

namespace gvo::tools {

struct PaperReportOptions {
  double section_m = 50.0;     // the comparison sections (paper: 15 of 50 m)
  double step_m = 5.0;         // Fig. 1: error every step_m into a section
  double vo_align_m = 10.0;    // VO aligned on the truth before each section (paper: 10 m)
  double long_run_m = 250.0;   // the GPS-only runs (paper: 4 of 250 m)
};

struct PaperReportSummary {
  int comparison_runs = 0, gps_only_runs = 0, dropout_runs = 0;
  int sections = 0;             // 50 m sections with a TDCP error
  double tdcp_50m_mean_pct = 0.0, vo_50m_mean_pct = 0.0;
  int vo_sections = 0, tdcp_beats_vo = 0;
  double satellites_r = 0.0;    // Pearson r, satellites against the TDCP 50 m error
  std::vector<std::string> files;  // written into the output folder
};

// Writes OUT/report.md and the PNGs (staged, renamed into place). Throws
// InputError when no run is found or a run folder is broken (naming it).
PaperReportSummary WritePaperReport(const std::vector<std::string>& run_roots, const std::string& out_dir,
                                    const PaperReportOptions& options = {});

}  // namespace gvo::tools
