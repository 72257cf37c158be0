#include "tools/dataset/kitti_export.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <Eigen/Geometry>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/dataset/stereo_folder.h"

namespace gvo::tools {

namespace {

Eigen::Matrix4d VehicleAt(const std::vector<TruthSample>& truth, double t, const std::string& what) {
  auto seconds = [](const TruthSample& s) { return s.t.SecondsSinceEpoch(); };
  if (truth.empty() || t < seconds(truth.front()) - 1e-6 || t > seconds(truth.back()) + 1e-6) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "the frame at %.4f s (GPS) lies outside the truth", t);
    throw InputError(what + ": " + buf);
  }
  // the sample pair around t: i is one before the first sample at or after t, within [0, size - 2]
  const auto first = std::lower_bound(truth.begin(), truth.end(), t,
                                      [&](const TruthSample& s, double x) { return seconds(s) < x; });
  const size_t j = static_cast<size_t>(first - truth.begin());
  const size_t i = truth.size() < 2 ? 0 : std::min(j > 0 ? j - 1 : 0, truth.size() - 2);
  const TruthSample& a = truth[i];
  const TruthSample& b = truth.size() > 1 ? truth[i + 1] : truth[i];
  const double span = seconds(b) - seconds(a);
  const double f = span > 0.0 ? std::clamp((t - seconds(a)) / span, 0.0, 1.0) : 0.0;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = a.q_ev.normalized().slerp(f, b.q_ev.normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = a.r_ve_ine + f * (b.r_ve_ine - a.r_ve_ine);
  return T;  // T_ev: vehicle v -> ECEF
}

std::string Row(const Eigen::Matrix<double, 3, 4>& P) {
  std::ostringstream s;
  s.precision(12);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) s << (r || c ? " " : "") << P(r, c);
  return s.str();
}

}  // namespace

std::vector<Eigen::Matrix4d> CameraPosesFromTruth(const std::vector<TruthSample>& truth, const std::vector<double>& t_s,
                                                  const Eigen::Matrix4d& T_cv, const std::string& what) {
  std::vector<Eigen::Matrix4d> out;
  if (t_s.empty()) return out;
  const Eigen::Matrix4d T_vc = T_cv.inverse();
  // T_e c_k = T_ev(t_k) T_vc; T_c0_ck = T_e c0^-1 T_e ck, with the ECEF translation taken out
  // first so that the 6e6 m coordinates do not eat the digits
  const Eigen::Vector3d origin = VehicleAt(truth, t_s.front(), what).topRightCorner<3, 1>();
  auto camera = [&](double t) {
    Eigen::Matrix4d T = VehicleAt(truth, t, what);
    T.topRightCorner<3, 1>() -= origin;
    return Eigen::Matrix4d(T * T_vc);
  };
  const Eigen::Matrix4d T_c0_e = camera(t_s.front()).inverse();
  for (double t : t_s) out.push_back(T_c0_e * camera(t));
  return out;
}

size_t ExportKitti(const std::string& dataset_dir, int stride, const std::string& out_dir, size_t* dropped) {
  namespace fs = std::filesystem;
  if (stride < 1) throw InputError("export: --stride must be at least 1");
  const StereoFolder f = OpenStereoFolder(dataset_dir);
  if (f.layout != "dataset") throw InputError(dataset_dir + ": expected a DATASET (stereo/ and truth.csv)");
  fs::path truth_path = fs::path(dataset_dir) / "truth.csv";
  if (!fs::exists(truth_path)) truth_path = fs::path(dataset_dir).parent_path() / "truth.csv";
  if (!fs::exists(truth_path)) throw InputError(dataset_dir + ": no truth.csv beside its stereo/ folder");
  const std::vector<TruthSample> truth = ReadTruthCsv(truth_path.string());
  // the pairs that the truth covers (a drive's last frames can follow its last truth sample)
  std::vector<size_t> pick;
  std::vector<double> t;
  const double t_lo = truth.empty() ? 0.0 : truth.front().t.SecondsSinceEpoch() - 1e-6;
  const double t_hi = truth.empty() ? -1.0 : truth.back().t.SecondsSinceEpoch() + 1e-6;
  for (size_t i = 0; i < f.left.size(); i += static_cast<size_t>(stride))
    if (f.t_s[i] >= t_lo && f.t_s[i] <= t_hi) pick.push_back(i), t.push_back(f.t_s[i]);
  if (pick.empty()) throw InputError(truth_path.string() + ": covers none of the stereo pairs' times");
  if (dropped) *dropped = (f.left.size() + static_cast<size_t>(stride) - 1) / static_cast<size_t>(stride) - pick.size();
  const std::vector<Eigen::Matrix4d> poses = CameraPosesFromTruth(truth, t, f.rig.T_cv, truth_path.string());
  DatasetStaging stage(out_dir, {"calib.txt"});
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
  P << f.rig.fx, 0.0, f.rig.cx, 0.0, 0.0, f.rig.fy, f.rig.cy, 0.0, 0.0, 0.0, 1.0, 0.0;
  std::string calib = "P0: " + Row(P) + "\n";
  P(0, 3) = -f.rig.fx * f.rig.baseline_m;
  calib += "P1: " + Row(P) + "\n";
  WriteFileAtomically(stage.PathOf("calib.txt"), calib);
  std::ostringstream times, pose_rows;
  times.precision(6);
  times << std::fixed;
  for (size_t k = 0; k < pick.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.png", k);
    fs::copy_file(f.left[pick[k]], stage.PathOf(std::string("image_l/") + name));
    fs::copy_file(f.right[pick[k]], stage.PathOf(std::string("image_r/") + name));
    times << t[k] - t.front() << "\n";
    pose_rows << Row(poses[k].topRows<3>()) << "\n";
  }
  WriteFileAtomically(stage.PathOf("times.txt"), times.str());
  WriteFileAtomically(stage.PathOf("poses.txt"), pose_rows.str());
  stage.Commit();
  return pick.size();
}

}  // namespace gvo::tools
