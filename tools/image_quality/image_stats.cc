#include "tools/image_quality/image_stats.h"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <limits>
#include <memory>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "sensors/common/error.h"
#include "sensors/common/statistics.h"
#include "tools/eval/timed_point.h"
#include "tools/eval/truth.h"

namespace gvo::tools {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A cohort of corners tracked from the frame where it started.
struct Cohort {
  std::vector<cv::Point2f> pts;
  std::vector<bool> alive;
  size_t started = 0;
  int age = 0;  // frames tracked
};

// What the frames add up to before the summaries.
struct Accumulator {
  std::array<double, 256> grey_counts{};
  double pixels = 0.0;
  std::vector<double> grey_mean, dark, bright, noise, sharp, exposure, gftt, orb, coverage, match_rate;
  std::vector<double> vignetting_sum;
  size_t vignetting_frames = 0;
  std::array<double, kSurvivalLags.size()> alive_at{}, started_at{};
  std::array<double, 2> alive_by_half{}, started_by_half{};  // one-frame tracks, upper and lower half
  std::vector<double> fb, speed, flow_per_m, vo_inlier_ratio;
  size_t vo_frames = 0, vo_ok = 0, vo_keyframes = 0;
  double vo_path_m = 0.0, ref_path_m = 0.0;  // over the steps between tracked frames
  std::vector<double> ncc, vo_reprojection;
  std::vector<Cohort> cohorts;
};

// The camera's (or the vehicle's) position at every frame of the folder (NaN where the truth
// does not cover the frame), and where it came from: a KITTI folder's poses.txt, or the
// truth.csv of the DATASET that holds the stereo/ folder; empty without either.
std::vector<Eigen::Vector3d> FramePositions(const StereoFolder& folder, std::string* source) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir(folder.dir);
  std::vector<Eigen::Vector3d> out;
  if (folder.layout == "kitti" && fs::exists(dir / "poses.txt", ec)) {
    for (const Eigen::Matrix4d& T : ReadKittiPoses((dir / "poses.txt").string())) out.push_back(T.block<3, 1>(0, 3));
    if (out.size() != folder.t_s.size()) return {};
    *source = "poses.txt";
    return out;
  }
  for (const fs::path& root : {dir, dir.parent_path()}) {
    if (folder.layout != "dataset" || !fs::exists(root / "truth.csv", ec)) continue;
    const Truth truth = LoadTruth(root.string());
    for (double t : folder.t_s) {
      Eigen::Vector3d r = Eigen::Vector3d::Constant(kNaN);
      PositionAtTime(truth.vehicle, t, 1.0, &r);
      out.push_back(r);
    }
    *source = "truth.csv";
    return out;
  }
  return {};
}

void Photometry(const cv::Mat& grey, const ImageStatsOptions& o, double prev_mean, Accumulator* acc) {
  size_t dark = 0, bright = 0;
  for (int y = 0; y < grey.rows; ++y) {
    const uint8_t* row = grey.ptr<uint8_t>(y);
    for (int x = 0; x < grey.cols; ++x) {
      acc->grey_counts[row[x]] += 1.0;
      if (row[x] <= 2) ++dark;
      if (row[x] >= 253) ++bright;
    }
  }
  const double n = static_cast<double>(grey.total());
  acc->pixels += n;
  const double mean = cv::mean(grey)[0];
  acc->grey_mean.push_back(mean);
  acc->dark.push_back(static_cast<double>(dark) / n);
  acc->bright.push_back(static_cast<double>(bright) / n);
  acc->noise.push_back(ImmerkaerNoiseSigma(grey));
  cv::Mat lap;
  cv::Laplacian(grey, lap, CV_64F, 1);
  cv::Scalar m, sd;
  cv::meanStdDev(lap, m, sd);
  acc->sharp.push_back(sd[0] * sd[0]);
  if (prev_mean > 0.0 && mean > 0.0) acc->exposure.push_back(std::log(mean / prev_mean));
  const std::vector<double> rings = RingMeans(grey, o.vignetting_rings);
  if (rings[0] > 0.0) {
    if (acc->vignetting_sum.empty()) acc->vignetting_sum.assign(rings.size(), 0.0);
    for (size_t i = 0; i < rings.size(); ++i) acc->vignetting_sum[i] += rings[i] / rings[0];
    ++acc->vignetting_frames;
  }
}

std::vector<cv::Point2f> Features(const cv::Mat& grey, const ImageStatsOptions& o, Accumulator* acc,
                                  std::vector<double>* strength) {
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(grey, corners, o.gftt_max, o.frontend.gftt_quality, o.frontend.min_distance_px);
  acc->gftt.push_back(static_cast<double>(corners.size()));
  std::vector<bool> cell(static_cast<size_t>(o.grid_cols * o.grid_rows), false);
  cv::Mat eig;
  cv::cornerMinEigenVal(grey, eig, 3);
  for (const auto& p : corners) {
    const int cx = std::min(o.grid_cols - 1, static_cast<int>(p.x * o.grid_cols / grey.cols));
    const int cy = std::min(o.grid_rows - 1, static_cast<int>(p.y * o.grid_rows / grey.rows));
    cell[static_cast<size_t>(cy * o.grid_cols + cx)] = true;
    strength->push_back(eig.at<float>(cvRound(p.y), cvRound(p.x)));
  }
  acc->coverage.push_back(static_cast<double>(std::count(cell.begin(), cell.end(), true)) /
                          static_cast<double>(cell.size()));
  std::vector<cv::KeyPoint> kps;
  cv::ORB::create(o.orb_max)->detect(grey, kps);
  acc->orb.push_back(static_cast<double>(kps.size()));
  return corners;
}

// One frame step of every cohort from prev to cur; the one-frame tracks' flow and
// forward-backward errors, and the survivors at each lag.
void Track(const cv::Mat& prev, const cv::Mat& cur, const ImageStatsOptions& o, Accumulator* acc,
           std::vector<double>* flow) {
  const cv::Size win(o.frontend.klt_window_px, o.frontend.klt_window_px);
  for (Cohort& c : acc->cohorts) {
    std::vector<cv::Point2f> next, back;
    std::vector<uchar> st, st_back;
    std::vector<float> err;
    if (!c.pts.empty()) {
      cv::calcOpticalFlowPyrLK(prev, cur, c.pts, next, st, err, win, o.frontend.klt_levels);
      cv::calcOpticalFlowPyrLK(cur, prev, next, back, st_back, err, win, o.frontend.klt_levels);
    }
    for (size_t i = 0; i < c.pts.size(); ++i) {
      if (!c.alive[i]) continue;
      const double fb = std::hypot(back[i].x - c.pts[i].x, back[i].y - c.pts[i].y);
      const bool inside = next[i].x >= 0 && next[i].y >= 0 && next[i].x < cur.cols && next[i].y < cur.rows;
      c.alive[i] = st[i] && st_back[i] && inside && fb <= o.frontend.fb_max_px;
      if (c.age == 0) {
        const size_t half = c.pts[i].y < 0.5 * prev.rows ? 0 : 1;
        ++acc->started_by_half[half];
        if (c.alive[i]) ++acc->alive_by_half[half];
      }
      if (c.age == 0 && st[i] && st_back[i]) acc->fb.push_back(fb);
      if (c.age == 0 && c.alive[i]) flow->push_back(std::hypot(next[i].x - c.pts[i].x, next[i].y - c.pts[i].y));
    }
    c.pts = next.empty() ? c.pts : next;
    ++c.age;
    for (size_t l = 0; l < kSurvivalLags.size(); ++l)
      if (c.age == kSurvivalLags[l]) {
        acc->alive_at[l] += static_cast<double>(std::count(c.alive.begin(), c.alive.end(), true));
        acc->started_at[l] += static_cast<double>(c.started);
      }
  }
  acc->cohorts.erase(std::remove_if(acc->cohorts.begin(), acc->cohorts.end(),
                                    [](const Cohort& c) { return c.age >= kSurvivalLags.back(); }),
                     acc->cohorts.end());
}

void Stereo(const StereoFolder& folder, const cv::Mat& left, const cv::Mat& right, const ImageStatsOptions& o,
            Accumulator* acc, std::vector<double>* disparity) {
  est::StereoFrontEnd fe(folder.rig, o.frontend);
  fe.Track(left, right);
  fe.Detect();
  size_t matched = 0;
  for (const est::Feature& f : fe.features())
    if (f.has_stereo) ++matched, disparity->push_back(f.uv.x() - f.u_right), acc->ncc.push_back(f.ncc);
  if (!fe.features().empty())
    acc->match_rate.push_back(static_cast<double>(matched) / static_cast<double>(fe.features().size()));
}

// The summaries of the accumulated frames.
void SummariseFrames(const Accumulator& acc, const std::vector<double>& times, ImageStats* out) {
  for (size_t k = 0; k < 256; ++k) out->grey_histogram[k] = acc.pixels > 0 ? acc.grey_counts[k] / acc.pixels : 0.0;
  out->grey_mean = Summarise(acc.grey_mean);
  out->dark_share = Summarise(acc.dark);
  out->bright_share = Summarise(acc.bright);
  out->noise_sigma = Summarise(acc.noise);
  out->sharpness = Summarise(acc.sharp);
  out->exposure_change = Summarise(acc.exposure);
  for (double v : acc.vignetting_sum) out->vignetting.push_back(v / static_cast<double>(acc.vignetting_frames));
  out->gftt_count = Summarise(acc.gftt);
  out->orb_count = Summarise(acc.orb);
  out->cell_coverage = Summarise(acc.coverage);
  out->corner_strength = Summarise(out->corner_strength_values);
  for (size_t l = 0; l < kSurvivalLags.size(); ++l) {
    out->survival_started[l] = static_cast<size_t>(acc.started_at[l]);
    out->survival[l] = acc.started_at[l] > 0 ? acc.alive_at[l] / acc.started_at[l] : kNaN;
  }
  for (size_t h = 0; h < 2; ++h)
    out->survival_by_half[h] = acc.started_by_half[h] > 0 ? acc.alive_by_half[h] / acc.started_by_half[h] : kNaN;
  out->fb_error_px = Summarise(acc.fb);
  out->flow_px = Summarise(out->flow_values_px);
  out->speed_mps = Summarise(acc.speed);
  out->flow_per_m = Summarise(acc.flow_per_m);
  out->stereo_match_rate = Summarise(acc.match_rate);
  out->vo_ok_share = acc.vo_frames ? static_cast<double>(acc.vo_ok) / acc.vo_frames : kNaN;
  out->vo_keyframe_share = acc.vo_frames ? static_cast<double>(acc.vo_keyframes) / acc.vo_frames : kNaN;
  out->vo_inlier_ratio = Summarise(acc.vo_inlier_ratio);
  out->vo_reprojection_px = Summarise(acc.vo_reprojection);
  out->stereo_ncc = Summarise(acc.ncc);
  out->vo_scale = acc.ref_path_m > 0.0 ? acc.vo_path_m / acc.ref_path_m : kNaN;
  out->disparity_px = Summarise(out->disparity_values_px);
  std::vector<double> dt;
  for (size_t k = 1; k < times.size(); ++k) dt.push_back(times[k] - times[k - 1]);
  out->frame_interval_s = dt.empty() ? kNaN : Median(dt);
  if (times.size() <= static_cast<size_t>(kSurvivalLags.back()))
    out->notes.push_back("fewer than " + std::to_string(kSurvivalLags.back() + 1) +
                         " frames scored: no track survival over " + std::to_string(kSurvivalLags.back()) + " frames");
}

}  // namespace

void ImageStatsOptions::Check(Checker c) const {
  c.Range("max_frames", max_frames, "[0, 1e7]");
  c.Range("stride", stride, "[1, 1000]");
  c.Range("grid_cols", grid_cols, "[1, 100]");
  c.Range("grid_rows", grid_rows, "[1, 100]");
  c.Range("gftt_max", gftt_max, "[1, 100000]");
  c.Range("orb_max", orb_max, "[1, 100000]");
  c.Range("vignetting_rings", vignetting_rings, "[2, 100]");
  c.Range("cohort_every_frames", cohort_every_frames, "[1, 1000]");
  frontend.Check(c.Scope("frontend"));
}

bool ImageStatsOptions::IsValid(std::string* why) const { return IsValidBy(*this, "", why); }

double ImmerkaerNoiseSigma(const cv::Mat& grey) {
  if (grey.cols < 3 || grey.rows < 3) return kNaN;
  const cv::Mat kernel = (cv::Mat_<double>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat conv;
  cv::filter2D(grey, conv, CV_64F, kernel);
  const cv::Mat inner = conv(cv::Rect(1, 1, grey.cols - 2, grey.rows - 2));
  const double sum = cv::sum(cv::abs(inner))[0];
  return std::sqrt(M_PI / 2.0) * sum / (6.0 * (grey.cols - 2) * (grey.rows - 2));
}

std::vector<double> RingMeans(const cv::Mat& grey, int rings) {
  std::vector<double> sum(static_cast<size_t>(rings), 0.0), count(static_cast<size_t>(rings), 0.0);
  const double cx = 0.5 * (grey.cols - 1), cy = 0.5 * (grey.rows - 1), r_max = std::hypot(cx, cy);
  for (int y = 0; y < grey.rows; ++y) {
    const uint8_t* row = grey.ptr<uint8_t>(y);
    for (int x = 0; x < grey.cols; ++x) {
      const double r = std::hypot(x - cx, y - cy) / r_max;
      const size_t k = std::min(static_cast<size_t>(rings - 1), static_cast<size_t>(r * rings));
      sum[k] += row[x];
      count[k] += 1.0;
    }
  }
  for (size_t k = 0; k < sum.size(); ++k) sum[k] = count[k] > 0 ? sum[k] / count[k] : kNaN;
  return sum;
}

ImageStats ComputeImageStats(const StereoFolder& folder, const ImageStatsOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw InputError("image-stats options: " + why);
  if (folder.left.empty()) throw InputError(folder.dir + ": no stereo frames");
  ImageStats out;
  out.options = o;
  out.folder = folder.dir;
  out.layout = folder.layout;
  out.frames_total = folder.left.size();
  Accumulator acc;
  const std::vector<Eigen::Vector3d> positions = FramePositions(folder, &out.motion_source);
  est::StereoVo vo(folder.rig, est::VoOptions{}, Eigen::Matrix4d::Identity());
  size_t i_prev = 0, i_vo = 0;
  Eigen::Vector3d prev_vo_at = Eigen::Vector3d::Zero();
  bool prev_vo_ok = false;
  std::vector<double> times;
  cv::Mat prev;
  double prev_mean = 0.0;
  for (size_t i = 0, j = 0; i < folder.left.size(); i += static_cast<size_t>(o.stride), ++j) {
    if (o.max_frames > 0 && j >= static_cast<size_t>(o.max_frames)) break;
    const cv::Mat left = LoadStereoImage(folder, i, false);
    const cv::Mat right = LoadStereoImage(folder, i, true);
    out.width_px = left.cols;
    out.height_px = left.rows;
    times.push_back(folder.t_s[i]);
    Photometry(left, o, prev_mean, &acc);
    prev_mean = acc.grey_mean.back();
    const std::vector<cv::Point2f> corners = Features(left, o, &acc, &out.corner_strength_values);
    if (!prev.empty()) {
      const size_t before = out.flow_values_px.size();
      Track(prev, left, o, &acc, &out.flow_values_px);
      if (!positions.empty() && out.flow_values_px.size() > before) {
        const double d_m = (positions[i] - positions[i_prev]).norm(), dt_s = folder.t_s[i] - folder.t_s[i_prev];
        if (std::isfinite(d_m) && dt_s > 0) acc.speed.push_back(d_m / dt_s);
        const std::vector<double> step(out.flow_values_px.begin() + static_cast<long>(before), out.flow_values_px.end());
        if (std::isfinite(d_m) && d_m >= 0.01) acc.flow_per_m.push_back(Median(step) / d_m);
      }
    }
    i_prev = i;
    if (j % static_cast<size_t>(o.cohort_every_frames) == 0 && !corners.empty()) {
      Cohort c;
      c.pts = corners;
      c.alive.assign(corners.size(), true);
      c.started = corners.size();
      acc.cohorts.push_back(c);
    }
    Stereo(folder, left, right, o, &acc, &out.disparity_values_px);
    const est::VoFrame& f = vo.AddFrame(folder.t_s[i], left, right);
    const Eigen::Vector3d vo_at = f.T_vg.inverse().block<3, 1>(0, 3);
    const bool vo_ok = f.status == est::VoStatus::kOk;
    if (j > 0) {  // the first frame only starts the map
      ++acc.vo_frames;
      acc.vo_keyframes += f.keyframe;
      if (vo_ok) {
        ++acc.vo_ok;
        if (f.tracked > 0) acc.vo_inlier_ratio.push_back(static_cast<double>(f.inliers) / f.tracked);
        if (std::isfinite(f.reprojection_px)) acc.vo_reprojection.push_back(f.reprojection_px);
      }
      const double ref_m = positions.empty() ? kNaN : (positions[i] - positions[i_vo]).norm();
      if (vo_ok && prev_vo_ok && std::isfinite(ref_m)) {
        acc.vo_path_m += (vo_at - prev_vo_at).norm();
        acc.ref_path_m += ref_m;
      }
    }
    prev_vo_at = vo_at;
    prev_vo_ok = j == 0 || vo_ok;
    i_vo = i;
    prev = left;
    ++out.frames_scored;
  }
  SummariseFrames(acc, times, &out);
  return out;
}

}  // namespace gvo::tools
