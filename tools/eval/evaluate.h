// Evaluation of estimated trajectories against a ground truth (`gvo evaluate`).
//
// What is compared: the GPS ANTENNA position. Each estimate folder (written by
// `gvo estimate --out DIR`, tools/eval/estimate_folder.h) gives it in
// DIR/antenna_ecef.csv; the truth (tools/eval/truth.h) gives it either
// directly (UrbanNav, static point) or as the vehicle pose plus the lever arm
// (DATASET: antenna = r_ve_ine + C_ev r_rv_inv). The same code therefore
// scores simulated and field data. All positions are compared in the local ENU
// frame g anchored at the FIRST truth sample (antenna position); metrics.json
// records that origin.
//
// The evaluation library:
//   tools/eval/truth.h            the ground truth readers
//   tools/eval/estimate_folder.h  the estimate folder readers
//   tools/eval/metrics.h          matching, alignment, APE, RPE, segment drift
//                                 (the definitions of every figure)
//   tools/eval/report.h           metrics.json and the plots
// This header includes them all, and holds Evaluate(), which joins them, and
// the command.
//
// Interpolation to the truth time stamps (metrics.h, InterpolateToTruth):
// with the estimator's continuous-time trajectory where it has one: when
// states.csv (body velocities, written by TDCP) lies beside trajectory.tum,
// the WNOA posterior mean on SE(3) between consecutive states
// (estimator/graph/wnoa_interpolation.h) gives the vehicle pose T_gv(t), and the
// antenna is T_gv(t) r_rv_inv, with the lever arm and ENU origin of
// solution.json ("wnoa"). Otherwise the antenna positions are interpolated
// linearly ("linear"). metrics.json names the interpolation of each method.
// A static truth (one point) is valid at all times: every estimate epoch is
// then compared with it, and nothing is interpolated ("none").
//
// Metrics (for each estimate folder, "method"; defined in metrics.h): drift
// per segment, APE, RPE by time and by distance, drift from the start, and for
// a static truth the displacement from the first epoch and the APE. No
// alignment by default; with align = true an SE(3) Umeyama alignment of the
// estimate onto the truth is applied before EVERY metric. For a static truth,
// segments and distance-based RPE do not apply and are reported as empty with
// a note.
//
// Errors: bad input throws gvo::InputError naming the file, the line and the
// expected form.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sensors/common/validation.h"
#include "sensors/gnss/wgs84.h"
#include "tools/eval/estimate_folder.h"
#include "tools/eval/metrics.h"
#include "tools/eval/report.h"
#include "tools/eval/timed_point.h"
#include "tools/eval/truth.h"

namespace gvo::tools {

struct EvaluateOptions {
  std::vector<double> segment_lengths_m = {25.0, 50.0};  // drift segment lengths L
  double segment_spacing_m = 25.0;  // distance between segment starts
  double segment_offset_m = 0.0;    // truth distance before the first start (e.g. VO's alignment run-up)
  bool align = false;               // SE(3) Umeyama alignment before the metrics
  double max_gap_s = 1.5;           // larger estimate gaps are not interpolated across
  double rpe_delta_s = 1.0;         // RPE pair spacing in time
  double rpe_delta_m = 10.0;        // RPE pair spacing in truth distance
  // VO (an estimate in its own frame): heading alignment over this much truth before each
  // segment (and before the first sample, for the other metrics), as the paper's 10 m
  double vo_align_m = 10.0;
  // The ranges, each key by its scenario name under evaluation: (sensors/common/validation.h).
  void Check(Checker c) const;
  // True if usable; otherwise says why ("evaluation.KEY: ...").
  bool IsValid(std::string* why) const;
};

struct MethodResult {
  std::string method, label, dir;  // label: method, made unique among the folders
  size_t epochs = 0;
  size_t trajectory_tum_poses = 0;
  bool has_trajectory_tum = false;
  std::string interpolation;  // "wnoa", "linear", or "none" (static truth)
  std::string format;         // "folder" (gvo estimate's) or a trajectory file's (trajectory_file.h)
  std::string point_note;     // what a trajectory file's points are
  MatchResult match;
  std::vector<TimedPoint> est_enu;  // every estimate epoch in g (aligned if align)
  bool aligned = false;
  Similarity alignment;
  Stats ape, ape_h;
  Stats rpe_time, rpe_distance;
  std::vector<SegmentDrift> segments;
  std::vector<DriftSummary> drift;
  // The same segments scored at the vehicle origin instead of the antenna (DATASET truth, an
  // estimate with states.csv, no alignment): the antenna is what GNSS observes, so an estimator
  // that puts the antenna right and the vehicle wrong (a lever-arm error) shows here only.
  std::vector<DriftSummary> vehicle_drift;
  std::vector<double> drift_from_start_m;  // per matched sample
  double drift_from_start_final_m = 0.0, drift_from_start_max_m = 0.0;
  double truth_distance_m = 0.0;           // truth distance over the matched span
  // static truth only: displacement from the first epoch
  double static_final_m = 0.0, static_max_m = 0.0, static_rms_m = 0.0;
  double static_final_h_m = 0.0, static_max_h_m = 0.0, static_rms_h_m = 0.0;
  bool has_satellites = false;
  std::vector<SatelliteCount> satellites;
};

struct Evaluation {
  EvaluateOptions options;
  Truth truth;
  gnss::LocalFrame frame;                 // g: ENU at the first truth sample
  std::vector<TimedPoint> truth_enu;      // truth antenna in g
  std::vector<TimedPoint> truth_vehicle_enu;  // truth vehicle origin in g (DATASET truths)
  std::vector<double> truth_distance_m;   // travelled distance per truth sample
  std::vector<MethodResult> methods;
  std::vector<std::string> notes;
};

// Scores every estimate against the truth. Throws InputError on invalid
// options, when an estimate shares no epoch with the truth, or when align is
// asked for but the alignment is degenerate.
Evaluation Evaluate(const Truth& truth, const std::vector<EstimateFolder>& estimates, const EvaluateOptions& options);

// The usage text printed by --help.
extern const char* const kEvaluateUsage;

}  // namespace gvo::tools
