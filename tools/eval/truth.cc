#include "tools/eval/truth.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/gnss/wgs84.h"
#include "tools/io/csv.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTruthCsvHeader = "gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw";
constexpr const char* kTruthForms =
    "expected a DATASET folder (truth.csv + meta.yaml), a truth.csv, UrbanNav ground truth rows "
    "'gps_week,tow_s,lat_deg,lon_deg,h_m', one line 'lat_deg lon_deg h_m' (a static point), or a KITTI "
    "folder or poses.txt (12 numbers a row)";

}  // namespace

const char* TruthFormatName(TruthFormat f) {
  switch (f) {
    case TruthFormat::kDataset:
      return "dataset";
    case TruthFormat::kUrbanNav:
      return "urbannav";
    case TruthFormat::kStaticPoint:
      return "static_point";
    case TruthFormat::kKitti:
      return "kitti";
  }
  return "?";
}

std::vector<TimedPoint> ReadUrbanNavTruth(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path, "expected UrbanNav rows 'gps_week,tow_s,lat_deg,lon_deg,h_m'");
  std::vector<TimedPoint> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int n = static_cast<int>(i) + 1;
    const std::string t = Trim(lines[i]);
    if (Skippable(t)) continue;
    const std::vector<std::string> f = SplitComma(t);
    TimedPoint p;
    gnss::Geodetic g;
    if (!(f.size() == 5 && ParseWeekTow(f[0], f[1], &p.t_s) && ParseGeodetic(f[2], f[3], f[4], &g)))
      throw InputError(Where(path, n,
                             "expected UrbanNav ground truth 'gps_week,tow_s,lat_deg,lon_deg,h_m' (no header; a "
                             "whole week, tow in [0, 604800), latitude in [-90, 90], longitude in [-180, 360], "
                             "ellipsoidal height in metres)"));
    p.r = gnss::GeodeticToEcef(g);
    if (!out.empty() && !(p.t_s > out.back().t_s)) throw InputError(Where(path, n, "times must increase"));
    out.push_back(p);
  }
  if (out.empty()) throw InputError(path + ": no rows; expected 'gps_week,tow_s,lat_deg,lon_deg,h_m'");
  return out;
}

gnss::Geodetic ReadStaticPointTruth(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path, "expected one line 'lat_deg lon_deg h_m'");
  bool have = false;
  gnss::Geodetic g;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int n = static_cast<int>(i) + 1;
    const std::string t = Trim(lines[i]);
    if (Skippable(t)) continue;
    if (have) throw InputError(Where(path, n, "expected a single line 'lat_deg lon_deg h_m' (a static point)"));
    const std::vector<std::string> f = SplitSpace(t);
    if (!(f.size() == 3 && ParseGeodetic(f[0], f[1], f[2], &g)))
      throw InputError(Where(path, n,
                             "expected 'lat_deg lon_deg h_m' (a static point: latitude in [-90, 90], longitude in "
                             "[-180, 360], ellipsoidal height in metres)"));
    have = true;
  }
  if (!have) throw InputError(path + ": empty file; expected one line 'lat_deg lon_deg h_m'");
  return g;
}

namespace {

Truth LoadDatasetTruth(const fs::path& dir, const std::string& given) {
  std::error_code ec;
  const fs::path csv = dir / "truth.csv";
  if (!fs::exists(csv, ec))
    throw InputError(given + ": a DATASET folder without truth.csv (a field log may lack it); " + kTruthForms);
  Truth t;
  t.format = TruthFormat::kDataset;
  t.path = given;
  t.r_rv_inv = ReadMetaLeverArm((dir / "meta.yaml").string());
  if (const auto origin = ReadMetaEnuOrigin((dir / "meta.yaml").string())) {
    t.enu_origin = *origin;
    t.has_enu_origin = true;
  }
  for (const TruthSample& s : ReadTruthCsv(csv.string())) {
    TimedPoint p;
    p.t_s = s.t.SecondsSinceEpoch();
    p.r = s.r_ve_ine + s.q_ev * t.r_rv_inv;
    t.antenna.push_back(p);
    t.vehicle.push_back({p.t_s, s.r_ve_ine});
  }
  t.note = "antenna = r_ve_ine + C_ev r_rv_inv with the lever arm of meta.yaml";
  return t;
}

Truth LoadKittiTruth(const std::string& poses_path, const std::string& given) {
  Truth t;
  t.format = TruthFormat::kKitti;
  t.path = given;
  const std::vector<Eigen::Matrix4d> poses = ReadKittiPoses(poses_path);
  if (poses.empty()) throw InputError(poses_path + ": no poses; expected 12 numbers a row (KITTI T_c0_ck)");
  std::string times_note;
  const std::vector<double> times = KittiPoseTimes(poses_path, poses.size(), &times_note);
  for (size_t k = 0; k < poses.size(); ++k)
    t.antenna.push_back({times[k], KittiCameraToEcef(poses[k].topRightCorner<3, 1>())});
  t.note = "KITTI camera poses (the left camera is the scored point), " + times_note;
  return t;
}

}  // namespace

Truth LoadTruth(const std::string& path) {
  std::error_code ec;
  if (path.empty()) throw InputError("--truth: empty path; " + std::string(kTruthForms));
  if (fs::is_directory(path, ec)) {
    const fs::path d(path);
    if (!fs::exists(d / "truth.csv", ec) && fs::exists(d / "poses.txt", ec))
      return LoadKittiTruth((d / "poses.txt").string(), path);
    return LoadDatasetTruth(d, path);
  }
  const std::vector<std::string> lines = ReadLines(path, kTruthForms);
  // the first line with content decides the format
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = Trim(lines[i]);
    if (Skippable(t)) continue;
    if (t == kTruthCsvHeader) {
      const fs::path parent = fs::path(path).parent_path();
      return LoadDatasetTruth(parent.empty() ? fs::path(".") : parent, path);
    }
    if (SplitSpace(t).size() == 12) return LoadKittiTruth(path, path);
    Truth truth;
    truth.path = path;
    if (t.find(',') != std::string::npos) {
      truth.format = TruthFormat::kUrbanNav;
      truth.antenna = ReadUrbanNavTruth(path);
      truth.note = "lever arm to the antenna unknown: the truth point is taken as the antenna";
      return truth;
    }
    if (SplitSpace(t).size() == 3) {
      truth.format = TruthFormat::kStaticPoint;
      TimedPoint p;
      p.r = gnss::GeodeticToEcef(ReadStaticPointTruth(path));
      truth.antenna.push_back(p);
      truth.note = "static point, valid at all times; taken as the antenna";
      return truth;
    }
    throw InputError(Where(path, static_cast<int>(i) + 1, std::string("unrecognised ground truth; ") + kTruthForms));
  }
  throw InputError(path + ": empty file; " + kTruthForms);
}

Eigen::Vector3d ParseLeverArmArg(const std::string& text) {
  double x, y, z;
  char tail;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3 || !(std::fabs(x) <= 10) ||
      !(std::fabs(y) <= 10) || !(std::fabs(z) <= 10))
    throw InputError("--lever-arm: expected X,Y,Z in metres within +-10, got '" + text + "'");
  return Eigen::Vector3d(x, y, z);
}

std::vector<TimedPoint> AntennaAlongTrack(const std::vector<TimedPoint>& reference, const Eigen::Vector3d& r_rv_inv,
                                          double min_speed_mps) {
  const size_t n = reference.size();
  std::vector<double> heading(n, std::nan(""));
  std::vector<Eigen::Matrix3d> C_ge(n);
  for (size_t i = 0; i < n; ++i) {
    C_ge[i] = gnss::RotationEnuFromEcef(gnss::EcefToGeodetic(reference[i].r));
    if (n < 2) continue;
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
    const double dt = reference[b].t_s - reference[a].t_s;
    if (!(dt > 0.0)) continue;
    const Eigen::Vector3d d = C_ge[i] * (reference[b].r - reference[a].r);
    if (d.head<2>().norm() / dt >= min_speed_mps) heading[i] = std::atan2(d.y(), d.x());
  }
  // hold the last heading through slow stretches, and the first one before it
  double held = std::nan("");
  for (size_t i = 0; i < n; ++i)
    if (std::isfinite(heading[i])) {
      held = heading[i];
      break;
    }
  if (!std::isfinite(held)) held = 0.0;
  std::vector<TimedPoint> out(n);
  for (size_t i = 0; i < n; ++i) {
    if (std::isfinite(heading[i])) held = heading[i];
    const double c = std::cos(held), s = std::sin(held);
    const Eigen::Vector3d arm_enu(c * r_rv_inv.x() - s * r_rv_inv.y(), s * r_rv_inv.x() + c * r_rv_inv.y(), r_rv_inv.z());
    out[i].t_s = reference[i].t_s;
    out[i].r = reference[i].r + C_ge[i].transpose() * arm_enu;
  }
  return out;
}

void ApplyAlongTrackLeverArm(Truth* truth, const Eigen::Vector3d& r_rv_inv, const std::string& option) {
  if (truth->format != TruthFormat::kUrbanNav)
    throw InputError(option + ": a lever arm along the track applies to an UrbanNav truth; '" + truth->path + "' is " +
                     TruthFormatName(truth->format));
  truth->antenna = AntennaAlongTrack(truth->antenna, r_rv_inv);
  truth->r_rv_inv = r_rv_inv;
  truth->along_track = true;
  truth->note = "antenna at the given lever arm from the truth point, in a level frame along the track";
}

Eigen::Vector3d KittiCameraToEcef(const Eigen::Vector3d& p_c0) {
  static const gnss::LocalFrame frame([] {
    gnss::Geodetic g;
    g.lat_rad = gnss::DegToRad(49.011);
    g.lon_rad = gnss::DegToRad(8.4236);
    g.h_m = 110.0;
    return g;
  }());
  return frame.EcefFromEnu(Eigen::Vector3d(p_c0.x(), p_c0.z(), -p_c0.y()));
}

std::vector<double> KittiPoseTimes(const std::string& poses_path, size_t n_poses, std::string* note) {
  const fs::path parent = fs::path(poses_path).parent_path();
  const std::string times = ((parent.empty() ? fs::path(".") : parent) / "times.txt").string();
  std::error_code ec;
  std::vector<double> t_s;
  if (fs::is_regular_file(times, ec)) {
    t_s = ReadKittiTimes(times);
    if (t_s.size() != n_poses)
      throw InputError(times + ": " + std::to_string(t_s.size()) + " times for the " + std::to_string(n_poses) +
                       " poses of " + poses_path + "; expected one time per pose");
    *note = "times from " + times;
  } else {
    for (size_t k = 0; k < n_poses; ++k) t_s.push_back(static_cast<double>(k) / 10.0);
    *note = "no times.txt beside " + poses_path + ": frames taken at 10 Hz";
  }
  return t_s;
}

}  // namespace gvo::tools
