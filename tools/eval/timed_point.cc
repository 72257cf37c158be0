#include "tools/eval/timed_point.h"

#include <algorithm>

namespace gvo::tools {

TimeLocation LocateTime(const std::vector<TimedPoint>& points, double t_s, double max_gap_s) {
  TimeLocation loc;
  if (points.empty() || t_s < points.front().t_s - kCoincident_s || t_s > points.back().t_s + kCoincident_s)
    return loc;
  // points[hi] is the first sample after t_s, points[hi - 1] the last at or before it
  const size_t hi = std::upper_bound(points.begin(), points.end(), t_s,
                                     [](double v, const TimedPoint& p) { return v < p.t_s; }) -
                    points.begin();
  if (hi > 0 && t_s - points[hi - 1].t_s <= kCoincident_s) {
    loc.kind = TimeLocation::kAt;
    loc.k = hi - 1;
  } else if (hi < points.size() && points[hi].t_s - t_s <= kCoincident_s) {
    loc.kind = TimeLocation::kAt;
    loc.k = hi;
  } else {
    // inside the span and on no sample: 0 < hi < size
    loc.k = hi - 1;
    loc.kind = points[hi].t_s - points[hi - 1].t_s <= max_gap_s ? TimeLocation::kBetween : TimeLocation::kInGap;
  }
  return loc;
}

bool PositionAtTime(const std::vector<TimedPoint>& points, double t_s, double max_gap_s, Eigen::Vector3d* r) {
  const TimeLocation loc = LocateTime(points, t_s, max_gap_s);
  if (loc.kind == TimeLocation::kAt) *r = points[loc.k].r;
  if (loc.kind == TimeLocation::kBetween) *r = Lerp(points[loc.k], points[loc.k + 1], t_s);
  return loc.kind == TimeLocation::kAt || loc.kind == TimeLocation::kBetween;
}

Eigen::Vector3d Lerp(const TimedPoint& a, const TimedPoint& b, double t_s) {
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.r + u * (b.r - a.r);
}

}  // namespace gvo::tools
