// Trajectory metrics of `gvo evaluate`: matching an estimate to the truth
// time stamps, alignment, APE, RPE, drift per segment, drift from the start
// and the displacement against a static truth. Everything is in the local ENU
// frame g of the evaluation; nothing here reads or writes files.
//
// Time alignment: the estimate (1 Hz) is interpolated to each truth time
// stamp (4 Hz in simulation, 1 Hz UrbanNav) inside the estimate's time span,
// by an Interpolator when the estimator has a continuous-time trajectory
// (the WNOA posterior mean, see tools/eval/evaluate.h), otherwise linearly in
// position. A truth sample is skipped when it lies outside that span, or when
// the two estimate epochs around it are more than max_gap_s apart (a sample
// that coincides with an estimate epoch within 1 us is always kept, and takes
// that epoch's position).
//
// Metrics:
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
//   sample: RMSE, mean, median, std (population), min, max. An SE(3) Umeyama
//   alignment of the estimate onto the truth (least squares over all matched
//   samples) may be applied to the estimate before EVERY metric, as evo does
//   for ape and rpe.
// - RPE (as evo_rpe, translation part, consecutive non-overlapping pairs):
//   pairs (i, j) of matched samples with t_j - t_i = rpe_delta_s (within 1 %),
//   and pairs by truth distance (j = the first sample with d_j >= d_i +
//   rpe_delta_m, then i = j). Error = |(est_j - est_i) - (truth_j - truth_i)|.
//   The antenna has no orientation, so the error stays in g; its norm equals
//   evo's when the estimated orientation is exact.
// - Drift from start: |(est - truth)(t) - (est - truth)(t0)| at each matched
//   sample.
// - Static truth: the displacement |est(t) - est(t0)| from the first epoch
//   (final, max, RMS; 3-D and horizontal).
// Medians of an even count are the mean of the two middle values. Statistics
// over no values have count 0 and NaN figures.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/eval/timed_point.h"

namespace gvo::tools {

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
// offset_m: the first start lies this much truth distance after the first matched sample
// (then every spacing_m); start_distance_m still counts from the first matched sample.
std::vector<SegmentDrift> ComputeSegments(const std::vector<MatchedSample>& m, const std::vector<double>& lengths_m,
                                          double spacing_m, double offset_m = 0.0);

// The heading that best turns the estimate's horizontal displacements onto the
// truth's over the samples [i_begin, i_end] (2-D Umeyama: the rotation about g's
// vertical). False with fewer than 3 samples or a horizontal extent under 1 m.
bool YawAlignment(const std::vector<MatchedSample>& m, size_t i_begin, size_t i_end, double* yaw_rad);
// Drift per segment for an estimate in a frame of its own (VO): as ComputeSegments,
// with each segment's estimated displacement first turned by the YawAlignment over
// the align_m of truth travelled before the segment's start (Congram and Barfoot:
// "VO aligned to ENU using the 10 m of trajectory before each section"). Segments with
// less than align_m before them are dropped. The estimate's frame must be level (VO's
// first vehicle frame on level ground): pitch and roll are not aligned.
std::vector<SegmentDrift> ComputeSegmentsAligned(const std::vector<MatchedSample>& m,
                                                 const std::vector<double>& lengths_m, double spacing_m,
                                                 double align_m, double offset_m = 0.0);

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

// APE: the statistics of |est - truth| over the matched samples, or of its
// east-north part when `horizontal`.
Stats ComputeApe(const std::vector<MatchedSample>& m, bool horizontal);

// |(est - truth)(t) - (est - truth)(t0)| at each matched sample (t0: the first).
std::vector<double> DriftFromStart(const std::vector<MatchedSample>& m);

// The displacement est(t) - est(t0) from the first matched sample, for a
// static truth: 3-D and horizontal (east-north).
struct StaticDisplacement {
  double final_m = 0.0, max_m = 0.0, rms_m = 0.0;
  double final_h_m = 0.0, max_h_m = 0.0, rms_h_m = 0.0;
};
// m must not be empty.
StaticDisplacement ComputeStaticDisplacement(const std::vector<MatchedSample>& m);

}  // namespace gvo::tools
