#include "tools/eval/metrics.h"

#include "sensors/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/LU>
#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace gvo::tools {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDistanceEps_m = 1e-3;  // "reaches start + L" within 1 mm (the truth resolution)

double Horizontal(const Eigen::Vector3d& v) { return std::hypot(v.x(), v.y()); }

// First index in [from, m.size()) whose key is >= value (keys non-decreasing).
template <typename Key>
size_t FirstAtLeast(const std::vector<MatchedSample>& m, size_t from, double value, Key key) {
  size_t lo = from, hi = m.size();
  while (lo < hi) {
    const size_t mid = lo + (hi - lo) / 2;
    if (key(m[mid]) < value)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

}  // namespace

Stats ComputeStats(std::vector<double> v) {
  Stats s;
  s.count = v.size();
  if (v.empty()) {
    s.rmse = s.mean = s.median = s.std = s.min = s.max = kNaN;
    return s;
  }
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  double sum = 0, sq = 0;
  for (double x : v) sum += x, sq += x * x;
  s.mean = sum / n;
  s.rmse = std::sqrt(sq / n);
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / n);
  s.min = v.front();
  s.max = v.back();
  s.median = QuantileSorted(v, 0.5);
  return s;
}

bool UmeyamaAlignment(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                      bool with_scale, Similarity* out, std::string* why) {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (src.size() != dst.size()) return fail("the point sets differ in size");
  if (src.size() < 3) return fail("at least 3 point pairs are needed, got " + std::to_string(src.size()));
  const double n = static_cast<double>(src.size());
  // centroids, cross-covariance and the source variance
  Eigen::Vector3d mu_s = Eigen::Vector3d::Zero(), mu_d = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < src.size(); ++k) mu_s += src[k], mu_d += dst[k];
  mu_s /= n;
  mu_d /= n;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_s = 0;
  for (size_t k = 0; k < src.size(); ++k) {
    sigma += (dst[k] - mu_d) * (src[k] - mu_s).transpose();
    var_s += (src[k] - mu_s).squaredNorm();
  }
  sigma /= n;
  var_s /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  // rank 2 is enough (a planar path): the sign fix settles the third axis
  if (!(d(0) > 1e-12) || d(1) < 1e-6 * d(0))
    return fail("the points are (nearly) collinear or coincident, so the rotation is not unique");
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1.0;
  Similarity t;
  t.C = svd.matrixU() * S * svd.matrixV().transpose();
  t.scale = with_scale ? (d.asDiagonal() * S).trace() / var_s : 1.0;
  t.r = mu_d - t.scale * (t.C * mu_s);
  *out = t;
  return true;
}

std::vector<double> TravelledDistance(const std::vector<TimedPoint>& p) {
  std::vector<double> d(p.size(), 0.0);
  for (size_t k = 1; k < p.size(); ++k) d[k] = d[k - 1] + (p[k].r - p[k - 1].r).norm();
  return d;
}

MatchResult InterpolateToTruth(const std::vector<TimedPoint>& truth, const std::vector<double>& dist,
                               const std::vector<TimedPoint>& est, double max_gap_s, const Interpolator& between) {
  if (dist.size() != truth.size()) throw std::invalid_argument("InterpolateToTruth: one distance per truth sample");
  MatchResult r;
  for (size_t k = 0; k < truth.size(); ++k) {
    const double t = truth[k].t_s;
    const TimeLocation loc = LocateTime(est, t, max_gap_s);
    if (loc.kind == TimeLocation::kOutside || loc.kind == TimeLocation::kInGap) {
      ++(loc.kind == TimeLocation::kOutside ? r.outside_span : r.in_gap);
      continue;
    }
    MatchedSample m;
    m.t_s = t;
    m.truth_index = k;
    m.distance_m = dist[k];
    m.truth = truth[k].r;
    if (loc.kind == TimeLocation::kAt)
      m.est = est[loc.k].r;
    else
      m.est = between ? between(loc.k, t) : Lerp(est[loc.k], est[loc.k + 1], t);
    r.samples.push_back(m);
  }
  return r;
}

std::vector<SegmentDrift> ComputeSegments(const std::vector<MatchedSample>& m, const std::vector<double>& lengths,
                                          double spacing, double offset_m) {
  std::vector<SegmentDrift> out;
  if (m.size() < 2 || !(spacing > 0) || !(offset_m >= 0)) return out;
  const auto dist = [](const MatchedSample& s) { return s.distance_m; };
  const double d_first = m.front().distance_m;
  const double d0 = d_first + offset_m;  // the first start
  for (double L : lengths) {
    if (!(L > 0)) continue;
    size_t from = 0;
    for (double target = d0;;) {
      const size_t i0 = FirstAtLeast(m, from, target - kDistanceEps_m, dist);
      if (i0 >= m.size()) break;
      from = i0 + 1;  // every start is a new sample
      const size_t i1 = FirstAtLeast(m, i0 + 1, m[i0].distance_m + L - kDistanceEps_m, dist);
      if (i1 >= m.size()) break;  // incomplete: this and every later segment
      SegmentDrift s;
      s.length_m = L;
      s.i0 = i0;
      s.i1 = i1;
      s.start_t_s = m[i0].t_s;
      s.end_t_s = m[i1].t_s;
      s.start_distance_m = m[i0].distance_m - d_first;
      s.travelled_m = m[i1].distance_m - m[i0].distance_m;
      for (size_t k = i0; k < i1; ++k) s.spans_gap = s.spans_gap || m[k + 1].truth_index != m[k].truth_index + 1;
      s.error = (m[i1].est - m[i0].est) - (m[i1].truth - m[i0].truth);
      s.error_m = s.error.norm();
      s.error_h_m = Horizontal(s.error);
      s.error_pct = 100.0 * s.error_m / L;
      s.error_h_pct = 100.0 * s.error_h_m / L;
      out.push_back(s);
      // the next start: the next multiple of the spacing beyond this start
      // (a jump in the truth may skip several)
      const double k = std::floor((m[i0].distance_m - d0 + kDistanceEps_m) / spacing) + 1.0;
      target = std::max(target + spacing, d0 + k * spacing);
    }
  }
  return out;
}

std::vector<DriftSummary> SummariseSegments(const std::vector<SegmentDrift>& segments,
                                            const std::vector<double>& lengths) {
  std::vector<DriftSummary> out;
  for (double L : lengths) {
    std::vector<double> m, pct, hm, hpct;
    for (const auto& s : segments) {
      if (s.length_m != L) continue;
      m.push_back(s.error_m);
      pct.push_back(s.error_pct);
      hm.push_back(s.error_h_m);
      hpct.push_back(s.error_h_pct);
    }
    DriftSummary d;
    d.length_m = L;
    d.m = ComputeStats(m);
    d.pct = ComputeStats(pct);
    d.h_m = ComputeStats(hm);
    d.h_pct = ComputeStats(hpct);
    out.push_back(d);
  }
  return out;
}

namespace {
double PairError(const MatchedSample& a, const MatchedSample& b) {
  return ((b.est - a.est) - (b.truth - a.truth)).norm();
}
}  // namespace

std::vector<double> RpeByTime(const std::vector<MatchedSample>& m, double delta_s) {
  std::vector<double> e;
  if (!(delta_s > 0)) return e;
  const double tol = 0.01 * delta_s;
  const auto time = [](const MatchedSample& s) { return s.t_s; };
  for (size_t i = 0; i + 1 < m.size();) {
    const double target = m[i].t_s + delta_s;
    const size_t j = FirstAtLeast(m, i + 1, target - tol, time);
    if (j >= m.size()) break;
    if (m[j].t_s - target <= tol) e.push_back(PairError(m[i], m[j]));  // else a gap: restart after it
    i = j;
  }
  return e;
}

std::vector<double> RpeByDistance(const std::vector<MatchedSample>& m, double delta_m) {
  std::vector<double> e;
  if (!(delta_m > 0)) return e;
  const auto dist = [](const MatchedSample& s) { return s.distance_m; };
  for (size_t i = 0; i + 1 < m.size();) {
    const size_t j = FirstAtLeast(m, i + 1, m[i].distance_m + delta_m - kDistanceEps_m, dist);
    if (j >= m.size()) break;
    e.push_back(PairError(m[i], m[j]));
    i = j;
  }
  return e;
}

Stats ComputeApe(const std::vector<MatchedSample>& m, bool horizontal) {
  std::vector<double> e;
  for (const auto& s : m) e.push_back(horizontal ? Horizontal(s.est - s.truth) : (s.est - s.truth).norm());
  return ComputeStats(e);
}

std::vector<double> DriftFromStart(const std::vector<MatchedSample>& m) {
  std::vector<double> d;
  if (m.empty()) return d;
  const Eigen::Vector3d e0 = m.front().est - m.front().truth;
  for (const auto& s : m) d.push_back(((s.est - s.truth) - e0).norm());
  return d;
}

StaticDisplacement ComputeStaticDisplacement(const std::vector<MatchedSample>& ms) {
  StaticDisplacement r;
  double sq = 0, sq_h = 0;
  for (const auto& m : ms) {
    const Eigen::Vector3d d = m.est - ms.front().est;
    r.max_m = std::max(r.max_m, d.norm());
    r.max_h_m = std::max(r.max_h_m, Horizontal(d));
    sq += d.squaredNorm();
    sq_h += d.head<2>().squaredNorm();
  }
  const Eigen::Vector3d last = ms.back().est - ms.front().est;
  r.final_m = last.norm();
  r.final_h_m = Horizontal(last);
  r.rms_m = std::sqrt(sq / ms.size());
  r.rms_h_m = std::sqrt(sq_h / ms.size());
  return r;
}

bool YawAlignment(const std::vector<MatchedSample>& m, size_t i0, size_t i1, double* yaw) {
  if (i1 >= m.size() || i1 < i0 + 2) return false;
  Eigen::Vector2d ce = Eigen::Vector2d::Zero(), ct = Eigen::Vector2d::Zero();
  for (size_t i = i0; i <= i1; ++i) ce += m[i].est.head<2>(), ct += m[i].truth.head<2>();
  const double n = static_cast<double>(i1 - i0 + 1);
  ce /= n;
  ct /= n;
  double dot = 0.0, cross = 0.0, extent = 0.0;
  for (size_t i = i0; i <= i1; ++i) {
    const Eigen::Vector2d e = m[i].est.head<2>() - ce, t = m[i].truth.head<2>() - ct;
    dot += e.dot(t);
    cross += e.x() * t.y() - e.y() * t.x();
    extent = std::max(extent, t.norm());
  }
  if (extent < 0.5) return false;
  *yaw = std::atan2(cross, dot);
  return true;
}

std::vector<SegmentDrift> ComputeSegmentsAligned(const std::vector<MatchedSample>& m,
                                                 const std::vector<double>& lengths_m, double spacing_m,
                                                 double align_m, double offset_m) {
  std::vector<SegmentDrift> out;
  for (SegmentDrift s : ComputeSegments(m, lengths_m, spacing_m, offset_m)) {
    const double d0 = m[s.i0].distance_m;
    if (d0 - m.front().distance_m < align_m - 1e-3) continue;
    size_t ib = s.i0;
    while (ib > 0 && m[ib - 1].distance_m >= d0 - align_m - 1e-3) --ib;
    double yaw = 0.0;
    if (!YawAlignment(m, ib, s.i0, &yaw)) continue;
    const Eigen::Matrix3d C = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.error = C * (m[s.i1].est - m[s.i0].est) - (m[s.i1].truth - m[s.i0].truth);
    s.error_m = s.error.norm();
    s.error_pct = 100.0 * s.error_m / s.length_m;
    s.error_h_m = s.error.head<2>().norm();
    s.error_h_pct = 100.0 * s.error_h_m / s.length_m;
    out.push_back(s);
  }
  return out;
}

}  // namespace gvo::tools
