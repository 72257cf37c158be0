// Evaluation of estimated trajectories against a ground truth (`gvo evaluate`).
//
// What is compared: the GPS ANTENNA position. Each estimate folder (written by
// `gvo estimate --out DIR`, DESIGN.md "Estimator outputs") gives it in
// DIR/antenna_ecef.csv; the truth gives it either directly (UrbanNav, static
// point) or as the vehicle pose plus the lever arm (DATASET: antenna =
// r_ve_ine + C_ev r_rv_inv). The same code therefore scores simulated and field
// data. All positions are compared in the local ENU frame g anchored at the
// FIRST truth sample (antenna position); metrics.json records that origin.
//
// Time alignment: the estimate (1 Hz) is interpolated to each truth time
// stamp (4 Hz in simulation, 1 Hz UrbanNav) inside the estimate's time span,
// with the estimator's continuous-time trajectory where it has one: when
// states.csv (body velocities, written by TDCP) lies beside trajectory.tum,
// the WNOA posterior mean on SE(3) between consecutive states
// (estimator/wnoa_interpolation.h) gives the vehicle pose T_gv(t), and the
// antenna is T_gv(t) r_rv_inv, with the lever arm and ENU origin of
// solution.json ("wnoa"). Otherwise the antenna positions are interpolated
// linearly ("linear"). metrics.json names the interpolation of each method.
// A truth sample is skipped when it lies outside that span, or when the two
// estimate epochs around it are more than max_gap_s apart (a sample that
// coincides with an estimate epoch within 1 us is always kept, and takes that
// epoch's antenna_ecef.csv row). A static truth (one point) is valid at all
// times: every estimate epoch is then compared with it, and nothing is
// interpolated ("none").
//
// Metrics (for each estimate folder, "method"):
// - Drift per segment. Segments start every segment_spacing_m of ground-truth
//   travelled distance (3-D path length of the truth antenna, counted from the
//   first matched sample), at the first matched sample at or beyond each
//   multiple of the spacing, and end at the first matched sample whose
//   distance reaches start + L (within 1 mm), for every L in
//   segment_lengths_m. A segment whose end is never reached is dropped.
//   Drift = | (est(i1) - est(i0)) - (truth(i1) - truth(i0)) |, the error of
//   the estimated displacement over the segment, in metres and in % of L (not
//   of the distance actually travelled to i1, which sparse truth can make
//   longer: it is reported as travelled_m); a horizontal (east-north) variant
//   as well. A segment that crosses a skipped truth sample (an estimate gap)
//   is kept and flagged.
// - APE (as evo_ape, translation part): |est(t) - truth(t)| over every matched
//   sample: RMSE, mean, median, std (population), min, max. No alignment by
//   default; with align = true an SE(3) Umeyama alignment of the estimate onto
//   the truth (least squares over all matched samples) is applied to the
//   estimate before EVERY metric, as evo does for ape and rpe.
// - RPE (as evo_rpe, translation part, consecutive non-overlapping pairs):
//   pairs (i, j) of matched samples with t_j - t_i = rpe_delta_s (within 1 %),
//   and pairs by truth distance (j = the first sample with d_j >= d_i +
//   rpe_delta_m, then i = j). Error = |(est_j - est_i) - (truth_j - truth_i)|.
//   The antenna has no orientation, so the error stays in g; its norm equals
//   evo's when the estimated orientation is exact.
// - Drift from start: |(est - truth)(t) - (est - truth)(t0)| at each matched
//   sample (the error_vs_distance plot), with its final value and maximum.
// - Static truth: the displacement |est(t) - est(t0)| from the first epoch
//   (final, max, RMS; 3-D and horizontal) and the APE. Segments and
//   distance-based RPE do not apply and are reported as empty with a note.
// Medians of an even count are the mean of the two middle values. Statistics
// over no values have count 0 and NaN figures (null in metrics.json).
//
// Output folder (WriteEvaluation): metrics.json (every figure, the input
// paths, the ENU origin, the parameters), overhead.png, error_vs_distance.png,
// segment_drift.png and satellites.png (only when some estimate folder holds
// satellites.csv; otherwise metrics.json says why it is missing). Everything is
// computed and rendered in memory first; each file is then written atomically,
// metrics.json last. A failed run writes nothing.
//
// Errors: bad input throws gvo::InputError naming the file, the line and the
// expected form.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <functional>

#include <Eigen/Core>

#include "estimator/wnoa_interpolation.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::tools {

// A position at a time; t_s is GPS seconds since 1980-01-06 (week * 604800 + tow).
struct TimedPoint {
  double t_s = 0.0;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
};

// ---------------------------------------------------------------- inputs

struct SatelliteCount {
  double t_s = 0.0;
  int satellites = 0;
};

// A vehicle pose T_gv (TUM: the vehicle frame in the estimate's ENU frame g).
struct TimedPose {
  double t_s = 0.0;
  Eigen::Matrix4d T_gv = Eigen::Matrix4d::Identity();
  int line = 0;  // line in the file, for messages
};

// A body velocity [nu; omega] of the vehicle in its own frame (m/s, rad/s).
struct TimedVelocity {
  double t_s = 0.0;
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  int line = 0;  // line in the file, for messages
};

// One `gvo estimate` output folder.
struct EstimateFolder {
  std::string dir;
  std::string method;                // solution.json "method"
  std::vector<TimedPoint> antenna;   // antenna_ecef.csv, ECEF, times strictly increasing
  bool has_trajectory_tum = false;   // trajectory.tum present (validated; scored only with states.csv)
  size_t trajectory_tum_poses = 0;
  bool has_satellites = false;       // satellites.csv present
  std::vector<SatelliteCount> satellites;
  // states.csv beside trajectory.tum: the estimator's continuous-time trajectory
  bool has_states = false;
  std::vector<est::WnoaState> states;  // one per antenna epoch, at its time; poses in `frame`
  gnss::LocalFrame frame;              // the estimate's g (solution.json enu_origin)
  Eigen::Vector3d r_rv_inv = Eigen::Vector3d::Zero();  // solution.json lever_arm_r_rv_inv_m
};

// Reads DIR/antenna_ecef.csv and DIR/solution.json (required), and
// DIR/trajectory.tum, DIR/satellites.csv and DIR/states.csv when present.
// With states.csv, trajectory.tum must be present too, both must have one
// row per antenna_ecef.csv epoch at the same times (within 10 us), solution.json
// must hold enu_origin and lever_arm_r_rv_inv_m, and every pose must put the
// antenna within 1 mm of its antenna_ecef.csv row; otherwise InputError.
EstimateFolder ReadEstimateFolder(const std::string& dir);
// Header "gps_week,tow_s,x_m,y_m,z_m", then one row per epoch ('#' lines skipped).
std::vector<TimedPoint> ReadAntennaEcefCsv(const std::string& path);
// TUM "t tx ty tz qx qy qz qw" rows ('#' lines skipped), times increasing;
// the quaternion (unit within 1e-3) is normalised.
std::vector<TimedPose> ReadTumPoses(const std::string& path);
// The same, t and the translation only.
std::vector<TimedPoint> ReadTumPositions(const std::string& path);
// Header "gps_week,tow_s,satellites", a whole number 0..999 per row.
std::vector<SatelliteCount> ReadSatellitesCsv(const std::string& path);
// Header "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z", then one row
// per epoch: velocities within +-1e4 m/s and rad/s, times increasing.
std::vector<TimedVelocity> ReadStatesCsv(const std::string& path);
// The "method" string of a solution.json.
std::string ReadSolutionMethod(const std::string& path);
// solution.json's "enu_origin" {lat_deg, lon_deg, h_m} and "lever_arm_r_rv_inv_m" [x, y, z].
void ReadSolutionFrame(const std::string& path, gnss::LocalFrame* frame, Eigen::Vector3d* r_rv_inv);

enum class TruthFormat {
  kDataset,      // DATASET/truth.csv (vehicle pose, q = C_ev) + meta.yaml lever arm
  kUrbanNav,     // "week,tow,lat_deg,lon_deg,h_m" rows, no header (UrbanNav groundTruth_*.csv)
  kStaticPoint,  // one line "lat_deg lon_deg h_m" (MatRTKLIB rover_position.txt)
};
const char* TruthFormatName(TruthFormat f);  // "dataset", "urbannav", "static_point"

struct Truth {
  TruthFormat format = TruthFormat::kDataset;
  std::string path;                 // as given
  std::vector<TimedPoint> antenna;  // ECEF antenna; kStaticPoint: one point, t_s = 0
  Eigen::Vector3d r_rv_inv = Eigen::Vector3d::Zero();  // kDataset: lever arm used
  std::string note;                 // e.g. "lever arm unknown: truth point taken as the antenna"
  bool is_static() const { return format == TruthFormat::kStaticPoint; }
};

// Detects the format: a folder (or a file with the truth.csv header) is a
// DATASET; a file whose first line has commas is UrbanNav; a single line of
// three numbers is a static point. Anything else throws InputError.
Truth LoadTruth(const std::string& path);
std::vector<TimedPoint> ReadUrbanNavTruth(const std::string& path);
gnss::Geodetic ReadStaticPointTruth(const std::string& path);
// DATASET/meta.yaml lever_arms.r_rv_inv_m.
Eigen::Vector3d ReadLeverArm(const std::string& meta_yaml_path);

// ---------------------------------------------------------------- metrics

struct Stats {
  size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;  // NaN when count == 0
};
Stats ComputeStats(std::vector<double> values);

// y = scale * C * x + r.
struct Similarity {
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Vector3d Apply(const Eigen::Vector3d& x) const { return scale * (C * x) + r; }
};
// Umeyama (1991): the rotation, translation (and scale if with_scale) that
// minimise sum |dst_k - (s C src_k + r)|^2. Returns false (and why) when the
// points are fewer than 3 or (nearly) collinear, where the rotation is not
// unique, or when the sizes differ.
bool UmeyamaAlignment(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                      bool with_scale, Similarity* out, std::string* why);

// A truth sample with the estimate interpolated to its time (both in g).
struct MatchedSample {
  double t_s = 0.0;
  size_t truth_index = 0;   // index into the truth samples
  double distance_m = 0.0;  // truth travelled distance at this sample
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d est = Eigen::Vector3d::Zero();
};
struct MatchResult {
  std::vector<MatchedSample> samples;
  size_t outside_span = 0;  // truth samples before or after the estimate
  size_t in_gap = 0;        // truth samples inside an estimate gap > max_gap_s
};
// The estimate's position at t_s, strictly between its epochs k and k + 1.
using Interpolator = std::function<Eigen::Vector3d(size_t k, double t_s)>;
// Interpolates `est` (times strictly increasing) to each truth time: with
// `between` when given, else linearly in position. At an estimate epoch
// (within 1 us) the epoch's position is taken as it is.
// truth_distance_m[k] is the travelled distance at truth[k].
MatchResult InterpolateToTruth(const std::vector<TimedPoint>& truth, const std::vector<double>& truth_distance_m,
                               const std::vector<TimedPoint>& est, double max_gap_s,
                               const Interpolator& between = nullptr);
// Cumulative 3-D path length along the points.
std::vector<double> TravelledDistance(const std::vector<TimedPoint>& points);

struct SegmentDrift {
  double length_m = 0.0;          // nominal L
  size_t i0 = 0, i1 = 0;          // indices into the matched samples
  double start_t_s = 0.0, end_t_s = 0.0;
  double start_distance_m = 0.0;  // truth distance at i0 (from the first matched sample)
  double travelled_m = 0.0;       // truth distance i0 -> i1 (>= L)
  bool spans_gap = false;         // a truth sample between i0 and i1 was skipped
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // displacement error in g
  double error_m = 0.0, error_pct = 0.0;            // |error|, 100 |error| / L
  double error_h_m = 0.0, error_h_pct = 0.0;        // east-north part
};
std::vector<SegmentDrift> ComputeSegments(const std::vector<MatchedSample>& m, const std::vector<double>& lengths_m,
                                          double spacing_m);

struct DriftSummary {
  double length_m = 0.0;
  Stats m, pct;      // 3-D drift in metres and in % of L
  Stats h_m, h_pct;  // horizontal
};
std::vector<DriftSummary> SummariseSegments(const std::vector<SegmentDrift>& segments,
                                            const std::vector<double>& lengths_m);

// RPE errors for consecutive pairs by time and by truth distance (see above).
std::vector<double> RpeByTime(const std::vector<MatchedSample>& m, double delta_s);
std::vector<double> RpeByDistance(const std::vector<MatchedSample>& m, double delta_m);

// ---------------------------------------------------------------- the whole evaluation

struct EvaluateOptions {
  std::vector<double> segment_lengths_m = {25.0, 50.0};  // drift segment lengths L
  double segment_spacing_m = 25.0;  // distance between segment starts
  bool align = false;               // SE(3) Umeyama alignment before the metrics
  double max_gap_s = 1.5;           // larger estimate gaps are not interpolated across
  double rpe_delta_s = 1.0;         // RPE pair spacing in time
  double rpe_delta_m = 10.0;        // RPE pair spacing in truth distance
  // True if usable; otherwise says why.
  bool IsValid(std::string* why) const;
};

struct MethodResult {
  std::string method, label, dir;  // label: method, made unique among the folders
  size_t epochs = 0;
  size_t trajectory_tum_poses = 0;
  bool has_trajectory_tum = false;
  std::string interpolation;  // "wnoa", "linear", or "none" (static truth)
  MatchResult match;
  std::vector<TimedPoint> est_enu;  // every estimate epoch in g (aligned if align)
  bool aligned = false;
  Similarity alignment;
  Stats ape, ape_h;
  Stats rpe_time, rpe_distance;
  std::vector<SegmentDrift> segments;
  std::vector<DriftSummary> drift;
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
  std::vector<double> truth_distance_m;   // travelled distance per truth sample
  std::vector<MethodResult> methods;
  std::vector<std::string> notes;
};

// Scores every estimate against the truth. Throws InputError on invalid
// options, when an estimate shares no epoch with the truth, or when align is
// asked for but the alignment is degenerate.
Evaluation Evaluate(const Truth& truth, const std::vector<EstimateFolder>& estimates, const EvaluateOptions& options);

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

// `gvo evaluate --estimate DIR [--estimate DIR ...] --truth (DATASET|FILE) --out DIR
//  [--segments 25,50] [--spacing 25] [--align] [--quiet]`. Returns the exit status
// (0; 0 for --help). Throws InputError on bad arguments or input, which the
// CLI maps to exit status 2, and other exceptions for internal failures.
int RunEvaluateCommand(const std::vector<std::string>& args);
// The usage text printed by --help.
extern const char* const kEvaluateUsage;

}  // namespace gvo::tools
