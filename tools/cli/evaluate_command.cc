// evaluate command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <set>

#include "tools/eval/evaluate.h"
#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "sensors/common/validation.h"
#include "tools/io/csv.h"
#include "tools/eval/report.h"
#include "tools/eval/trajectory_file.h"

namespace fs = std::filesystem;

namespace gvo::tools {

const char* const kEvaluateUsage =
    "usage: gvo evaluate --estimate PATH [--estimate PATH ...] --truth (DATASET|FILE) --out DIR\n"
    "                    [--format tum|kitti|rtklib_pos|ecef_csv] [--point vehicle|antenna]\n"
    "                    [--segments 25,50] [--spacing 25] [--offset 0] [--align] [--max-gap 1.5]\n"
    "                    [--lever-arm X,Y,Z] [--quiet]\n"
    "\n"
    "Scores the antenna positions of each estimate (a folder written by 'gvo estimate', or a\n"
    "trajectory file of any estimator: docs/own_estimator.md) against a ground truth, in the\n"
    "ENU frame at the first truth sample, and writes DIR/metrics.json and PNG plots (overhead,\n"
    "error_vs_distance, segment_drift, satellites). Estimates are interpolated to the truth time stamps along the\n"
    "estimator's continuous-time trajectory when the folder has states.csv (TDCP: the WNOA\n"
    "posterior mean between states), otherwise linearly; metrics.json says which.\n"
    "  --estimate PATH  an estimate folder or a trajectory file (its name's stem is its label);\n"
    "                   repeat for several methods on the same plots\n"
    "  --format F       the trajectory files' format (default: from the content): tum (vehicle\n"
    "                   poses in the DATASET's ENU frame, meta.yaml enu_origin), kitti (left\n"
    "                   camera poses, against a KITTI truth), rtklib_pos (RTKLIB .pos) or\n"
    "                   ecef_csv (gps_week,tow_s,x_m,y_m,z_m); both antenna positions\n"
    "  --point P        what the files locate: vehicle (tum's default: the antenna at the truth's\n"
    "                   lever arm; for position files, scored against the truth's vehicle origin)\n"
    "                   or antenna (the default of position files)\n"
    "  --truth PATH     a DATASET folder (truth.csv + meta.yaml lever arm), UrbanNav ground truth\n"
    "                   'week,tow,lat,lon,h' rows, a static point file 'lat lon h', or a KITTI\n"
    "                   folder or poses.txt (times.txt beside it, else 10 Hz)\n"
    "  --out DIR        output folder (created if needed)\n"
    "  --segments LIST  drift segment lengths in metres, comma-separated (default 25,50)\n"
    "  --spacing M      distance between segment starts in metres (default 25)\n"
    "  --offset M       truth distance before the first start in metres (default 0; VO needs\n"
    "                   vo_align_m of truth before a segment to score it)\n"
    "  --align          SE(3) Umeyama alignment of each estimate onto the truth first\n"
    "  --max-gap S      do not interpolate across estimate gaps longer than S seconds (default 1.5)\n"
    "  --lever-arm XYZ  UrbanNav truth only (a DATASET has its own in meta.yaml): the antenna at this\n"
    "                   offset from the truth point, in a level frame along the track (x forward, y\n"
    "                   left, z up; m). Default: the truth point is the antenna\n"
    "  --quiet          print nothing on success\n";

int RunEvaluateCommand(const std::vector<std::string>& args) {
  std::vector<std::string> estimate_dirs;
  std::string truth_path, out;
  EvaluateOptions opt;
  bool quiet = false;
  std::optional<Eigen::Vector3d> lever_arm;
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  TrajectoryPoint point = TrajectoryPoint::kDefault;
  ArgParser p("gvo evaluate", kEvaluateUsage);
  p.Value("--format", [&format](const std::string& as, const std::string& text) { format = ParseTrajectoryFormat(text, as); });
  p.Value("--point", [&point](const std::string& as, const std::string& text) { point = ParseTrajectoryPoint(text, as); });
  p.Repeated("--estimate", &estimate_dirs).ValueOnce("--truth", &truth_path, "one ground truth").Value("--out", &out);
  p.Value("--segments", [&opt](const std::string& as, const std::string& text) {
    opt.segment_lengths_m.clear();
    for (const std::string& f : SplitComma(text)) opt.segment_lengths_m.push_back(ParseNumberArg(as, f));
  });
  p.Number("--spacing", &opt.segment_spacing_m).Number("--offset", &opt.segment_offset_m);
  p.Number("--max-gap", &opt.max_gap_s);
  p.Value("--lever-arm", [&lever_arm](const std::string&, const std::string& text) { lever_arm = ParseLeverArmArg(text); });
  p.Flag("--align", &opt.align).Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  if (estimate_dirs.empty()) throw InputError("gvo evaluate: expected --estimate PATH (see --help)");
  if (truth_path.empty()) throw InputError("gvo evaluate: expected --truth DATASET or --truth FILE (see --help)");
  if (out.empty()) throw InputError("gvo evaluate: expected --out DIR (see --help)");
  {
    // the options' ranges, named by the flag that set the value
    Checker check;
    opt.Check(check);
    if (!check.ok()) {
      const std::string& key = check.first().key;
      const std::pair<const char*, const char*> flags[] = {{"segment_lengths_m", "--segments"},
                                                           {"segment_spacing_m", "--spacing"},
                                                           {"segment_offset_m", "--offset"},
                                                           {"max_gap_s", "--max-gap"}};
      std::string name = "evaluation." + key;
      for (const auto& [k, flag] : flags)
        if (key.rfind(k, 0) == 0) name = flag;
      throw InputError("gvo evaluate: " + name + ": " + check.first().message);
    }
  }

  Truth truth = LoadTruth(truth_path);
  if (lever_arm) ApplyAlongTrackLeverArm(&truth, *lever_arm, "--lever-arm");
  std::vector<EstimateFolder> estimates;
  const TrajectoryContext context = ContextOfTruth(truth);
  for (const auto& d : estimate_dirs) {
    std::error_code ec;
    estimates.push_back(fs::is_directory(d, ec) ? ReadEstimateFolder(d) : ReadTrajectoryFile(d, format, point, context));
  }
  const Evaluation ev = Evaluate(truth, estimates, opt);
  WriteEvaluation(out, ev);

  if (!quiet) {
    for (const auto& m : ev.methods) {
      std::string line = "gvo evaluate: " + m.label + ": " + std::to_string(m.match.samples.size()) +
                         " samples, APE RMSE " + FormatFixed(m.ape.rmse, 3) + " m";
      if (ev.truth.is_static()) line += ", final displacement " + FormatFixed(m.static_final_m, 3) + " m";
      for (const auto& d : m.drift)
        if (d.m.count > 0)
          line += ", " + FormatFixed(d.length_m, 0) + " m drift mean " + FormatFixed(d.m.mean, 3) + " m (" + FormatFixed(d.pct.mean, 2) +
                  " %) over " + std::to_string(d.m.count);
      std::cerr << line << "\n";
    }
    std::cerr << "gvo evaluate: wrote " << out << "/metrics.json\n";
  }
  return 0;
}

}  // namespace gvo::tools
