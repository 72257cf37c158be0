#include "tools/eval/estimate_folder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "tools/io/csv.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

constexpr const char* kAntennaHeader = "gps_week,tow_s,x_m,y_m,z_m";
constexpr const char* kSatellitesHeader = "gps_week,tow_s,satellites";
constexpr const char* kStatesHeader = "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z";
constexpr double kSameEpoch_s = 1e-5;      // rows of the estimate files at one epoch (printed to 1 us)
constexpr double kSameAntenna_m = 1e-3;    // trajectory.tum + lever arm against antenna_ecef.csv

}  // namespace

std::vector<TimedPoint> ReadAntennaEcefCsv(const std::string& path) {
  std::vector<TimedPoint> out;
  ReadHeaderCsv(path, kAntennaHeader, [&](const std::vector<std::string>& f, int n) {
    TimedPoint p;
    double v[3];
    bool ok = f.size() == 5 && ParseWeekTow(f[0], f[1], &p.t_s);
    for (int k = 0; ok && k < 3; ++k) ok = ParseFinite(f[2 + k], &v[k]) && std::fabs(v[k]) <= 1e8;
    if (!ok)
      throw InputError(Where(path, n,
                             "expected 'gps_week,tow_s,x_m,y_m,z_m': a whole week in [0, 10000], tow in "
                             "[0, 604800) and ECEF metres within +-1e8"));
    p.r = Eigen::Vector3d(v[0], v[1], v[2]);
    if (!out.empty() && !(p.t_s > out.back().t_s)) throw InputError(Where(path, n, "times must increase"));
    out.push_back(p);
  });
  if (out.empty()) throw InputError(path + ": no epochs after the header '" + std::string(kAntennaHeader) + "'");
  return out;
}

std::vector<TimedPose> ReadTumPoses(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path, "expected TUM rows 't tx ty tz qx qy qz qw'");
  std::vector<TimedPose> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int n = static_cast<int>(i) + 1;
    const std::string t = Trim(lines[i]);
    if (Skippable(t)) continue;
    const std::vector<std::string> f = SplitSpace(t);
    double v[8];
    bool ok = f.size() == 8;
    for (int k = 0; ok && k < 8; ++k) ok = ParseFinite(f[k], &v[k]);
    const double qn = ok ? std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]) : 0.0;
    if (!ok || v[0] < 0 || std::fabs(qn - 1.0) > 1e-3)
      throw InputError(Where(path, n,
                             "expected 8 numbers 't tx ty tz qx qy qz qw' (t in GPS seconds, a unit quaternion)"));
    TimedPose p;
    p.t_s = v[0];
    p.line = n;
    const Eigen::Quaterniond q(v[7] / qn, v[4] / qn, v[5] / qn, v[6] / qn);
    p.T_gv.topLeftCorner<3, 3>() = q.toRotationMatrix();
    p.T_gv.topRightCorner<3, 1>() = Eigen::Vector3d(v[1], v[2], v[3]);
    if (!out.empty() && !(p.t_s > out.back().t_s)) throw InputError(Where(path, n, "times must increase"));
    out.push_back(p);
  }
  return out;
}

std::vector<TimedPoint> ReadTumPositions(const std::string& path) {
  std::vector<TimedPoint> out;
  for (const TimedPose& p : ReadTumPoses(path)) out.push_back({p.t_s, p.T_gv.topRightCorner<3, 1>()});
  return out;
}

std::vector<TimedVelocity> ReadStatesCsv(const std::string& path) {
  std::vector<TimedVelocity> out;
  ReadHeaderCsv(path, kStatesHeader, [&](const std::vector<std::string>& f, int n) {
    TimedVelocity s;
    s.line = n;
    bool ok = f.size() == 8 && ParseWeekTow(f[0], f[1], &s.t_s);
    for (int k = 0; ok && k < 6; ++k) ok = ParseFinite(f[2 + k], &s.w[k]) && std::fabs(s.w[k]) <= 1e4;
    if (!ok)
      throw InputError(Where(path, n,
                             "expected 'gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z': a whole week in "
                             "[0, 10000], tow in [0, 604800) and the body velocity in m/s and rad/s within +-1e4"));
    if (!out.empty() && !(s.t_s > out.back().t_s)) throw InputError(Where(path, n, "times must increase"));
    out.push_back(s);
  });
  if (out.empty()) throw InputError(path + ": no epochs after the header '" + std::string(kStatesHeader) + "'");
  return out;
}

std::vector<SatelliteCount> ReadSatellitesCsv(const std::string& path) {
  std::vector<SatelliteCount> out;
  ReadHeaderCsv(path, kSatellitesHeader, [&](const std::vector<std::string>& f, int n) {
    SatelliteCount s;
    if (!(f.size() == 3 && ParseWeekTow(f[0], f[1], &s.t_s) && ParseWhole(f[2], 3, &s.satellites)))
      throw InputError(Where(path, n,
                             "expected 'gps_week,tow_s,satellites': a whole week, tow in [0, 604800) and a "
                             "whole number of satellites"));
    if (!out.empty() && !(s.t_s > out.back().t_s)) throw InputError(Where(path, n, "times must increase"));
    out.push_back(s);
  });
  return out;
}

namespace {

nlohmann::json ParseSolutionJson(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": no such file; expected solution.json of gvo estimate");
  const std::string text = ReadFileOrThrow(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const size_t end = std::min(text.size(), static_cast<size_t>(e.byte > 0 ? e.byte - 1 : 0));
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + end, '\n'));
    throw InputError(Where(path, line, std::string("JSON syntax error (") + e.what() + ")"));
  }
}

}  // namespace

std::string ReadSolutionMethod(const std::string& path) {
  const nlohmann::json j = ParseSolutionJson(path);
  if (!j.is_object() || !j.contains("method") || !j["method"].is_string() ||
      j["method"].get<std::string>().empty())
    throw InputError(path + ": expected a JSON object with a non-empty string \"method\"");
  return j["method"].get<std::string>();
}

void ReadSolutionFrame(const std::string& path, gnss::LocalFrame* frame, Eigen::Vector3d* r_rv_inv) {
  const nlohmann::json j = ParseSolutionJson(path);
  auto number = [](const nlohmann::json& o, const char* key, double lo, double hi, double* v) {
    if (!o.is_object() || !o.contains(key) || !o[key].is_number()) return false;
    *v = o[key].get<double>();
    return std::isfinite(*v) && *v >= lo && *v <= hi;
  };
  gnss::Geodetic g;
  double lat = 0, lon = 0;
  const bool origin_ok = j.is_object() && j.contains("enu_origin") &&
                         number(j["enu_origin"], "lat_deg", -90, 90, &lat) &&
                         number(j["enu_origin"], "lon_deg", -180, 360, &lon) &&
                         number(j["enu_origin"], "h_m", -1e4, 1e6, &g.h_m);
  bool arm_ok = origin_ok && j.contains("lever_arm_r_rv_inv_m") && j["lever_arm_r_rv_inv_m"].is_array() &&
                j["lever_arm_r_rv_inv_m"].size() == 3;
  for (int k = 0; arm_ok && k < 3; ++k) {
    const nlohmann::json& x = j["lever_arm_r_rv_inv_m"][static_cast<size_t>(k)];
    arm_ok = x.is_number() && std::isfinite(x.get<double>()) && std::fabs(x.get<double>()) <= 100.0;
    if (arm_ok) (*r_rv_inv)[k] = x.get<double>();
  }
  if (!arm_ok)
    throw InputError(path + ": expected \"enu_origin\": {\"lat_deg\", \"lon_deg\", \"h_m\"} and "
                            "\"lever_arm_r_rv_inv_m\": [x, y, z] (metres within +-100), as gvo estimate writes them; "
                            "the WNOA interpolation of states.csv needs the frame of trajectory.tum");
  g.lat_rad = gnss::DegToRad(lat);
  g.lon_rad = gnss::DegToRad(lon);
  *frame = gnss::LocalFrame(g);
}

namespace {

// The states of an estimate folder: trajectory.tum poses and states.csv
// velocities, one per antenna epoch and at its time, checked against antenna_ecef.csv.
// `poses`: trajectory.tum, read once by the caller.
void ReadStates(const fs::path& d, const std::vector<TimedPose>& poses, EstimateFolder* e) {
  const std::string tum = (d / "trajectory.tum").string(), csv = (d / "states.csv").string();
  if (!e->has_trajectory_tum)
    throw InputError(csv + ": expected trajectory.tum beside it (states.csv holds the velocities of its poses)");
  const std::vector<TimedVelocity> vel = ReadStatesCsv(csv);
  ReadSolutionFrame((d / "solution.json").string(), &e->frame, &e->r_rv_inv);
  const size_t n = e->antenna.size();
  if (poses.size() != n || vel.size() != n)
    throw InputError(csv + ": " + std::to_string(vel.size()) + " rows, trajectory.tum " + std::to_string(poses.size()) +
                     " poses, antenna_ecef.csv " + std::to_string(n) +
                     " epochs; expected one row per epoch in each, at the same times");
  for (size_t k = 0; k < n; ++k) {
    const double t = e->antenna[k].t_s;
    char buf[160];
    std::snprintf(buf, sizeof(buf), " is not that of antenna_ecef.csv epoch %zu (GPS seconds %.6f)", k + 1, t);
    if (std::fabs(vel[k].t_s - t) > kSameEpoch_s)
      throw InputError(Where(csv, vel[k].line, std::string("the time") + buf + "; expected one row per epoch"));
    if (std::fabs(poses[k].t_s - t) > kSameEpoch_s)
      throw InputError(Where(tum, poses[k].line, std::string("the time") + buf + "; expected one pose per epoch"));
    const Eigen::Matrix4d& T_gv = poses[k].T_gv;
    const Eigen::Vector3d antenna_g = T_gv.topLeftCorner<3, 3>() * e->r_rv_inv + T_gv.topRightCorner<3, 1>();
    const double off = (e->frame.EcefFromEnu(antenna_g) - e->antenna[k].r).norm();
    if (!(off <= kSameAntenna_m))
      throw InputError(Where(tum, poses[k].line,
                             "this pose puts the antenna (lever arm and ENU origin of solution.json) " + FormatFixed(off, 4) +
                                 " m from antenna_ecef.csv epoch " + std::to_string(k + 1) +
                                 "; expected the poses of the same estimate"));
    est::WnoaState s;
    s.t_s = t;
    s.T_vg = Se3Inverse(T_gv);
    s.w = vel[k].w;
    e->states.push_back(s);
  }
  e->has_states = true;
}

}  // namespace

EstimateFolder ReadEstimateFolder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir + ": not a folder; expected an estimate folder written by 'gvo estimate --out DIR' "
                           "(antenna_ecef.csv, solution.json)");
  const fs::path d(dir);
  EstimateFolder e;
  e.dir = dir;
  if (!fs::exists(d / "antenna_ecef.csv", ec) && fs::exists(d / "solution.json", ec) &&
      ReadSolutionMethod((d / "solution.json").string()) == "vo") {
    e.method = "vo";
    // VO: poses in its own frame; the antenna at the lever arm it was given
    const nlohmann::json j = ParseSolutionJson((d / "solution.json").string());
    if (j.contains("lever_arm_r_rv_inv_m") && j["lever_arm_r_rv_inv_m"].is_array() &&
        j["lever_arm_r_rv_inv_m"].size() == 3)
      for (int k = 0; k < 3; ++k) {
        const nlohmann::json& x = j["lever_arm_r_rv_inv_m"][static_cast<size_t>(k)];
        if (!x.is_number() || !std::isfinite(x.get<double>()) || std::fabs(x.get<double>()) > 100.0)
          throw InputError((d / "solution.json").string() + ": lever_arm_r_rv_inv_m: expected 3 numbers within +-100 m");
        e.r_rv_inv[k] = x.get<double>();
      }
    const std::vector<TimedPose> poses = ReadTumPoses((d / "trajectory.tum").string());
    e.has_trajectory_tum = true;
    e.trajectory_tum_poses = poses.size();
    e.local_frame = true;
    e.source = (d / "trajectory.tum").string();
    for (const auto& p : poses)
      e.antenna.push_back({p.t_s, p.T_gv.topLeftCorner<3, 3>() * e.r_rv_inv + p.T_gv.topRightCorner<3, 1>()});
    return e;
  }
  e.source = (d / "antenna_ecef.csv").string();
  e.antenna = ReadAntennaEcefCsv((d / "antenna_ecef.csv").string());
  e.method = ReadSolutionMethod((d / "solution.json").string());
  std::vector<TimedPose> poses;
  if (fs::exists(d / "trajectory.tum", ec)) {
    e.has_trajectory_tum = true;
    poses = ReadTumPoses((d / "trajectory.tum").string());
    e.trajectory_tum_poses = poses.size();
  }
  if (fs::exists(d / "satellites.csv", ec)) {
    e.has_satellites = true;
    e.satellites = ReadSatellitesCsv((d / "satellites.csv").string());
  }
  if (fs::exists(d / "states.csv", ec)) ReadStates(d, poses, &e);
  return e;
}

}  // namespace gvo::tools
