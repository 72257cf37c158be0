// gvo_stereo_scale_check: does a stereo log's calibration agree with its reference poses?
// For frame pairs (k, k+1) of a KITTI folder with poses.txt, the VO front end's stereo points
// of frame k (triangulated with calib.txt) are moved by the reference motion T_{k+1,k} and
// projected into frame k+1, where KLT (seeded by that projection) finds them. The depth scale s
// that minimises the median reprojection error (s in [0.7, 1.3], steps of 0.0025) is 1 when
// the calibration's depths agree with the poses' translations; a stereo VO's scale error on
// the log is about 1 / s. Points with a disparity under 3 px are left out (their depth is
// too uncertain). It also compares the stereo disparities with a KLT refinement of them
// (an independent sub-pixel estimate) on the same frames. No VO is involved.
// Two dense checks use OpenCV's semi-global matcher (SGBM) instead of the front end:
// - the camera's height above the road: on the rows below the horizon of the central fifth of
//   the image, the median disparity of each row is fitted with a line, d = a v + b (the road
//   plane in v-disparity), and the height is baseline fx / (fy a). It checks the calibration's metric
//   scale against a published mounting height (KITTI: 1.65 m) without the poses;
// - the photometric translation scale: frame k's SGBM depths (textured pixels, disparity over
//   3 px) are moved by the reference motion with its translation times s and sampled in frame
//   k+1; the s in [0.8, 1.25] (steps of 0.01) with the least mean absolute grey difference is
//   1 when the images move as far as the poses say (so about 1 / the depth scale above); a
//   minimum at either end of the scan prints nan.
//   gvo_stereo_scale_check KITTI_FOLDER [--every N]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "estimator/vo/stereo_frontend.h"
#include "sensors/common/error.h"
#include "sensors/common/statistics.h"
#include "tools/dataset/stereo_folder.h"

using namespace gvo;

namespace {

struct PairFit {
  size_t points = 0;
  double scale = 0.0, median_px = 0.0, klt_minus_ncc_px = 0.0;
};

// Frame k's left and right images and frame k+1's left one.
PairFit FitPair(const tools::StereoFolder& f, const est::FrontEndOptions& fo, const cv::Mat& left, const cv::Mat& right,
                const cv::Mat& next, const Eigen::Matrix4d& T_next_k) {
  est::StereoFrontEnd fe(f.rig, fo);
  fe.Track(left, right);
  fe.Detect();
  std::vector<cv::Point2f> p0, p1, pl, pr;
  std::vector<Eigen::Vector3d> X;
  for (const est::Feature& ft : fe.features()) {
    if (!ft.has_stereo) continue;
    pl.emplace_back(static_cast<float>(ft.uv.x()), static_cast<float>(ft.uv.y()));
    pr.emplace_back(static_cast<float>(ft.u_right), static_cast<float>(ft.uv.y()));
    if (ft.uv.x() - ft.u_right < 3.0) continue;
    const Eigen::Vector3d p = f.rig.Triangulate(ft.Obs());
    const Eigen::Vector3d q = T_next_k.topLeftCorner<3, 3>() * p + T_next_k.topRightCorner<3, 1>();
    if (q.z() < 1.0) continue;
    X.push_back(p);
    p0.push_back(pl.back());
    p1.emplace_back(static_cast<float>(f.rig.fx * q.x() / q.z() + f.rig.cx), static_cast<float>(f.rig.fy * q.y() / q.z() + f.rig.cy));
  }
  PairFit out;
  std::vector<uchar> st;
  std::vector<float> err;
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  if (!p0.empty())
    cv::calcOpticalFlowPyrLK(left, next, p0, p1, st, err, cv::Size(21, 21), 3, term, cv::OPTFLOW_USE_INITIAL_FLOW);
  double best = 1e300;
  for (double s = 0.7; s <= 1.3 + 1e-9; s += 0.0025) {
    std::vector<double> e;
    for (size_t i = 0; i < X.size(); ++i) {
      if (!st[i]) continue;
      const Eigen::Vector3d q = T_next_k.topLeftCorner<3, 3>() * (s * X[i]) + T_next_k.topRightCorner<3, 1>();
      if (q.z() < 1.0) continue;
      e.push_back(std::hypot(f.rig.fx * q.x() / q.z() + f.rig.cx - p1[i].x, f.rig.fy * q.y() / q.z() + f.rig.cy - p1[i].y));
    }
    const double m = Median(e);
    if (!e.empty() && m < best) best = m, out.scale = s, out.points = e.size();
  }
  out.median_px = best;
  // the disparities against a KLT refinement from left to right, seeded by them
  std::vector<cv::Point2f> refined = pr;
  std::vector<uchar> st2;
  if (!pl.empty())
    cv::calcOpticalFlowPyrLK(left, right, pl, refined, st2, err, cv::Size(15, 15), 0, term, cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<double> d;
  for (size_t i = 0; i < pl.size(); ++i)
    if (st2[i] && std::abs(refined[i].y - pl[i].y) < 1.0) d.push_back((pl[i].x - refined[i].x) - (pl[i].x - pr[i].x));
  out.klt_minus_ncc_px = Median(d);
  return out;
}

// OpenCV's SGBM disparity of a rectified pair, px (negative where none was found).
cv::Mat SgbmDisparity(const cv::Mat& left, const cv::Mat& right) {
  constexpr int kBlock = 7;
  const cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, 128, kBlock, 8 * kBlock * kBlock,
                                                              32 * kBlock * kBlock, 1, 0, 10, 100, 2);
  cv::Mat d16, d;
  sgbm->compute(left, right, d16);
  d16.convertTo(d, CV_32F, 1.0 / 16.0);
  return d;
}

// The camera's height above the road plane (m) from the v-disparity line of the central fifth
// of the image below the horizon; NaN when too few rows have disparities.
double RoadHeight(const cv::Mat& disparity, const est::StereoRig& rig) {
  std::vector<double> v, d;
  const int u0 = disparity.cols * 2 / 5, u1 = disparity.cols * 3 / 5;
  const int first_row = static_cast<int>(std::clamp(rig.cy + 40.0, 0.0, static_cast<double>(disparity.rows)));
  for (int r = first_row; r < disparity.rows - 5; ++r) {
    std::vector<double> row;
    for (int u = u0; u < u1; ++u)
      if (disparity.at<float>(r, u) > 0.0f) row.push_back(disparity.at<float>(r, u));
    if (row.size() * 2 < static_cast<size_t>(u1 - u0)) continue;
    v.push_back(r);
    d.push_back(Median(row));
  }
  if (v.size() < 20) return std::nan("");
  double sv = 0, sd = 0, svv = 0, svd = 0;
  const double n = static_cast<double>(v.size());
  for (size_t i = 0; i < v.size(); ++i) sv += v[i], sd += d[i], svv += v[i] * v[i], svd += v[i] * d[i];
  const double slope = (n * svd - sv * sd) / (n * svv - sv * sv);  // px of disparity per row
  // d = fx b / z and v - v0 = fy h / z on the road, so d = (fx b / (fy h)) (v - v0)
  return slope > 0.0 ? rig.baseline_m * rig.fx / rig.fy / slope : std::nan("");
}

// The translation scale s at which frame k's SGBM depths, moved by T_next_k with its
// translation times s, best match frame k+1's grey values (mean absolute difference).
double PhotometricScale(const cv::Mat& left, const cv::Mat& disparity, const cv::Mat& next,
                        const est::StereoRig& rig, const Eigen::Matrix4d& T_next_k) {
  cv::Mat gx, gy, next_f;
  cv::Sobel(left, gx, CV_32F, 1, 0);
  cv::Sobel(left, gy, CV_32F, 0, 1);
  next.convertTo(next_f, CV_32F);
  std::vector<Eigen::Vector3d> X;
  std::vector<float> grey;
  for (int r = 5; r < left.rows - 5; r += 2)
    for (int u = 5; u < left.cols - 5; u += 2) {
      const float dp = disparity.at<float>(r, u);
      if (dp <= 3.0f || std::hypot(gx.at<float>(r, u), gy.at<float>(r, u)) < 60.0f) continue;
      X.push_back(rig.Triangulate(Eigen::Vector3d(u, r, u - dp)));
      grey.push_back(left.at<uchar>(r, u));
    }
  const Eigen::Matrix3d R = T_next_k.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_next_k.topRightCorner<3, 1>();
  double best = 1e300, best_s = std::nan("");
  for (int i = 0; i <= 45; ++i) {
    const double s = 0.8 + 0.01 * i;
    double sum = 0.0;
    long n = 0;
    for (size_t j = 0; j < X.size(); ++j) {
      const Eigen::Vector3d q = R * X[j] + s * t;
      if (!(q.z() >= 1.0)) continue;
      const float u = static_cast<float>(rig.fx * q.x() / q.z() + rig.cx), r = static_cast<float>(rig.fy * q.y() / q.z() + rig.cy);
      if (!(u >= 1.0f && r >= 1.0f && u <= next.cols - 2.0f && r <= next.rows - 2.0f)) continue;
      const int u0 = static_cast<int>(u), r0 = static_cast<int>(r);
      const float a = u - u0, b = r - r0;
      const float g = (1 - a) * (1 - b) * next_f.at<float>(r0, u0) + a * (1 - b) * next_f.at<float>(r0, u0 + 1) +
                      (1 - a) * b * next_f.at<float>(r0 + 1, u0) + a * b * next_f.at<float>(r0 + 1, u0 + 1);
      sum += std::abs(g - grey[j]);
      ++n;
    }
    if (n > 100 && sum / n < best) best = sum / n, best_s = s;
  }
  // a minimum at either end of the scan is no fit
  return best_s <= 0.8 + 1e-9 || best_s >= 1.25 - 1e-9 ? std::nan("") : best_s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: gvo_stereo_scale_check KITTI_FOLDER [--every N]\n");
    return argc < 2 ? 2 : 0;
  }
  int every = 2;
  if (argc == 4 && std::string(argv[2]) == "--every") {
    char* end = nullptr;
    const long v = std::strtol(argv[3], &end, 10);
    if (*end != '\0' || v < 1 || v > 100000) {
      std::fprintf(stderr, "gvo_stereo_scale_check: --every: expected a whole number in [1, 100000], got '%s'\n", argv[3]);
      return 2;
    }
    every = static_cast<int>(v);
  } else if (argc != 2) {
    std::fprintf(stderr, "usage: gvo_stereo_scale_check KITTI_FOLDER [--every N]\n");
    return 2;
  }
  try {
    const tools::StereoFolder f = tools::OpenStereoFolder(argv[1]);
    const std::string poses_path = (std::filesystem::path(argv[1]) / "poses.txt").string();
    if (f.layout != "kitti" || !std::filesystem::exists(poses_path))
      throw InputError(std::string(argv[1]) + ": expected a KITTI folder with poses.txt");
    const std::vector<Eigen::Matrix4d> T = tools::ReadKittiPoses(poses_path);
    if (T.size() != f.left.size()) throw InputError(poses_path + ": expected one pose per frame");
    est::FrontEndOptions fo;
    fo.max_features = 1000;
    std::vector<double> scales, klt, heights, photometric;
    std::printf("pair, points, depth scale, median reprojection (px), KLT - NCC disparity (px), "
                "SGBM road height (m), photometric translation scale\n");
    for (size_t k = 0; k + 1 < f.left.size(); k += static_cast<size_t>(every)) {
      const Eigen::Matrix4d T_next_k = T[k + 1].inverse() * T[k];
      const cv::Mat left = tools::LoadStereoImage(f, k, false), right = tools::LoadStereoImage(f, k, true);
      const cv::Mat next = tools::LoadStereoImage(f, k + 1, false);
      const cv::Mat disparity = SgbmDisparity(left, right);
      const double h = RoadHeight(disparity, f.rig);
      const double ps = PhotometricScale(left, disparity, next, f.rig, T_next_k);
      if (std::isfinite(h)) heights.push_back(h);
      if (std::isfinite(ps)) photometric.push_back(ps);
      const PairFit p = FitPair(f, fo, left, right, next, T_next_k);
      if (p.points == 0) {  // nothing to fit (no stereo points, or none found in the next frame)
        std::printf("%zu-%zu, 0, nan, nan, nan, %.3f, %.2f\n", k, k + 1, h, ps);
        continue;
      }
      std::printf("%zu-%zu, %zu, %.4f, %.2f, %.3f, %.3f, %.2f\n", k, k + 1, p.points, p.scale, p.median_px,
                  p.klt_minus_ncc_px, h, ps);
      scales.push_back(p.scale);
      if (std::isfinite(p.klt_minus_ncc_px)) klt.push_back(p.klt_minus_ncc_px);
    }
    if (scales.empty()) throw InputError(std::string(argv[1]) + ": no frame pair had stereo points to fit");
    std::printf("median depth scale that fits the reference motion: %.4f over %zu pairs (a VO on this log: about %.3f "
                "times too long); median KLT - NCC disparity %.3f px\n",
                Median(scales), scales.size(), 1.0 / Median(scales), Median(klt));
    std::printf("SGBM road plane: camera %.3f m above the road (median of %zu frames); photometric translation "
                "scale %.3f (median of %zu pairs: the images move that many times as far as the poses)\n",
                Median(heights), heights.size(), Median(photometric), photometric.size());
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "gvo_stereo_scale_check: %s\n", e.what());
    return 2;
  }
}
