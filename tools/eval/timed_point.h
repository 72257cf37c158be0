// A position at a time, the sample type that the evaluation modules share, and the one
// interpolation of such samples in time (the truth for gnss-stats, an estimate at the truth's
// times for the metrics).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace gvo::tools {

// A position at a time; t_s is GPS seconds since 1980-01-06 (week * 604800 + tow).
struct TimedPoint {
  double t_s = 0.0;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
};

// Two times within this are one time: a time this close to a sample takes the sample.
constexpr double kCoincident_s = 1e-6;

// Where a time falls among samples whose times strictly increase.
struct TimeLocation {
  enum Kind {
    kOutside,  // before the first sample or after the last (beyond kCoincident_s)
    kInGap,    // strictly between samples k and k + 1, which are more than max_gap_s apart
    kAt,       // on sample k
    kBetween,  // strictly between samples k and k + 1, at most max_gap_s apart
  };
  Kind kind = kOutside;
  size_t k = 0;
};
TimeLocation LocateTime(const std::vector<TimedPoint>& points, double t_s, double max_gap_s);

// The position at t_s: the sample's on a sample, linear between two samples; false outside
// the samples or inside a gap.
bool PositionAtTime(const std::vector<TimedPoint>& points, double t_s, double max_gap_s, Eigen::Vector3d* r);

// The straight line from a to b at t_s.
Eigen::Vector3d Lerp(const TimedPoint& a, const TimedPoint& b, double t_s);

}  // namespace gvo::tools
