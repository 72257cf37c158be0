#include "tools/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "sensors/gnss/gps_time.h"
#include "tools/csv.h"
#include "tools/dataset.h"
#include "tools/plot.h"
#include "tools/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kCoincident_s = 1e-6;  // an estimate epoch this close to a truth time is that time
constexpr double kDistanceEps_m = 1e-3;  // "reaches start + L" within 1 mm (the truth resolution)
constexpr const char* kAntennaHeader = "gps_week,tow_s,x_m,y_m,z_m";
constexpr const char* kSatellitesHeader = "gps_week,tow_s,satellites";
constexpr const char* kStatesHeader = "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z";
constexpr double kSameEpoch_s = 1e-5;      // rows of the estimate files at one epoch (printed to 1 us)
constexpr double kSameAntenna_m = 1e-3;    // trajectory.tum + lever arm against antenna_ecef.csv
constexpr const char* kTruthCsvHeader = "gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw";
constexpr const char* kTruthForms =
    "expected a DATASET folder (truth.csv + meta.yaml), a truth.csv, UrbanNav ground truth rows "
    "'gps_week,tow_s,lat_deg,lon_deg,h_m', or one line 'lat_deg lon_deg h_m' (a static point)";
const char* const kPlotNames[] = {"overhead.png", "error_vs_distance.png", "segment_drift.png", "satellites.png"};

// ---------------------------------------------------------------- text parsing


std::vector<std::string> SplitSpace(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> f;
  for (std::string w; in >> w;) f.push_back(w);
  return f;
}

// A whole field as a finite number (strtod syntax, nothing left over).
bool ParseFinite(const std::string& field, double* v) {
  if (field.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size() && std::isfinite(*v);
}

// A whole non-negative number of at most `digits` digits.
bool ParseWhole(const std::string& field, size_t digits, int* v) {
  if (field.empty() || field.size() > digits) return false;
  for (char c : field)
    if (c < '0' || c > '9') return false;
  *v = std::stoi(field);
  return true;
}

// gps_week and tow_s fields -> GPS seconds since the epoch.
bool ParseWeekTow(const std::string& week_field, const std::string& tow_field, double* t_s) {
  int week = 0;
  double tow = 0;
  if (!ParseWhole(week_field, 5, &week) || week > 10000 || !ParseFinite(tow_field, &tow) || tow < 0 ||
      tow >= gnss::kSecondsPerWeek)
    return false;
  *t_s = week * gnss::kSecondsPerWeek + tow;
  return true;
}

// The lines of a regular file (a folder or a missing file is an InputError).
std::vector<std::string> ReadLines(const std::string& path, const std::string& expected) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file; " + expected);
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": not a regular file; " + expected);
  std::istringstream in(ReadFileOrThrow(path));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
  }
  return lines;
}

bool Skippable(const std::string& trimmed) { return trimmed.empty() || trimmed[0] == '#'; }

// A CSV with an exact header line and rows parsed by `row` (which throws on bad rows).
template <typename RowFn>
void ReadHeaderCsv(const std::string& path, const std::string& header, RowFn row) {
  const std::vector<std::string> lines = ReadLines(path, "expected a CSV file with the header '" + header + "'");
  bool have_header = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int n = static_cast<int>(i) + 1;
    const std::string t = Trim(lines[i]);
    if (Skippable(t)) continue;
    if (!have_header) {
      if (t != header) throw InputError(Where(path, n, "expected the header '" + header + "'"));
      have_header = true;
      continue;
    }
    row(SplitComma(t), n);
  }
  if (!have_header) throw InputError(path + ": empty file; expected the header '" + header + "'");
}

// ---------------------------------------------------------------- small maths

double Horizontal(const Eigen::Vector3d& v) { return std::hypot(v.x(), v.y()); }

std::string Num(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

Eigen::Vector3d Lerp(const TimedPoint& a, const TimedPoint& b, double t) {
  const double u = (t - a.t_s) / (b.t_s - a.t_s);
  return a.r + u * (b.r - a.r);
}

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

// The time origin of the time axes: the first truth sample, or for a static
// truth the earliest estimate epoch.
double TimeReference(const Evaluation& ev) {
  if (!ev.truth.is_static() && !ev.truth_enu.empty()) return ev.truth_enu.front().t_s;
  double t = std::numeric_limits<double>::infinity();
  for (const auto& m : ev.methods)
    if (!m.est_enu.empty()) t = std::min(t, m.est_enu.front().t_s);
  return std::isfinite(t) ? t : 0.0;
}

std::string TimeAxisLabel(double t_ref) {
  const gnss::GpsTime t = gnss::GpsTime::FromSecondsSinceEpoch(t_ref);
  return "time since GPS week " + std::to_string(t.week()) + " tow " + Num(t.tow_s(), 1) + " (s)";
}

}  // namespace

// ---------------------------------------------------------------- estimate folder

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
                             "this pose puts the antenna (lever arm and ENU origin of solution.json) " + Num(off, 4) +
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

// ---------------------------------------------------------------- truth

const char* TruthFormatName(TruthFormat f) {
  switch (f) {
    case TruthFormat::kDataset:
      return "dataset";
    case TruthFormat::kUrbanNav:
      return "urbannav";
    case TruthFormat::kStaticPoint:
      return "static_point";
  }
  return "?";
}

namespace {

bool ParseGeodetic(const std::string& lat_f, const std::string& lon_f, const std::string& h_f, gnss::Geodetic* g) {
  double lat, lon, h;
  if (!ParseFinite(lat_f, &lat) || !ParseFinite(lon_f, &lon) || !ParseFinite(h_f, &h)) return false;
  if (lat < -90 || lat > 90 || lon < -180 || lon > 360 || h < -1e4 || h > 1e6) return false;
  g->lat_rad = gnss::DegToRad(lat);
  g->lon_rad = gnss::DegToRad(lon);
  g->h_m = h;
  return true;
}

}  // namespace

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

Eigen::Vector3d ReadLeverArm(const std::string& meta) {
  std::error_code ec;
  if (!fs::is_regular_file(meta, ec))
    throw InputError(meta + ": no such file; a DATASET needs meta.yaml with lever_arms: r_rv_inv_m: [x, y, z]");
  const YAML::Node root_node = ParseYaml(ReadFileOrThrow(meta), meta);
  StrictMap root(root_node, meta, "");
  if (!root.Has("lever_arms"))
    throw InputError(root.Error("lever_arms", "missing; expected lever_arms: r_rv_inv_m: [x, y, z] (metres)"));
  StrictMap arms = root.Map("lever_arms");
  if (!arms.Has("r_rv_inv_m"))
    throw InputError(arms.Error("r_rv_inv_m", "missing; expected [x, y, z]: the antenna in the vehicle frame (m)"));
  std::vector<double> v;
  arms.ReadVector("r_rv_inv_m", &v, 3, -100.0, 100.0);
  return Eigen::Vector3d(v[0], v[1], v[2]);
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
  t.r_rv_inv = ReadLeverArm((dir / "meta.yaml").string());
  for (const TruthSample& s : ReadTruthCsv(csv.string())) {
    TimedPoint p;
    p.t_s = s.t.SecondsSinceEpoch();
    p.r = s.r_ve_ine + s.q_ev * t.r_rv_inv;
    t.antenna.push_back(p);
  }
  t.note = "antenna = r_ve_ine + C_ev r_rv_inv with the lever arm of meta.yaml";
  return t;
}

}  // namespace

Truth LoadTruth(const std::string& path) {
  std::error_code ec;
  if (path.empty()) throw InputError("--truth: empty path; " + std::string(kTruthForms));
  if (fs::is_directory(path, ec)) return LoadDatasetTruth(fs::path(path), path);
  const std::vector<std::string> lines = ReadLines(path, kTruthForms);
  // the first line with content decides the format
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = Trim(lines[i]);
    if (Skippable(t)) continue;
    if (t == kTruthCsvHeader) {
      const fs::path parent = fs::path(path).parent_path();
      return LoadDatasetTruth(parent.empty() ? fs::path(".") : parent, path);
    }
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

// ---------------------------------------------------------------- metrics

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
  const size_t h = v.size() / 2;
  s.median = v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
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
    if (est.empty() || t < est.front().t_s - kCoincident_s || t > est.back().t_s + kCoincident_s) {
      ++r.outside_span;
      continue;
    }
    // est[hi] is the first epoch after t, est[hi - 1] the last at or before it
    const size_t hi = std::upper_bound(est.begin(), est.end(), t,
                                       [](double v, const TimedPoint& p) { return v < p.t_s; }) -
                      est.begin();
    MatchedSample m;
    m.t_s = t;
    m.truth_index = k;
    m.distance_m = dist[k];
    m.truth = truth[k].r;
    if (hi > 0 && t - est[hi - 1].t_s <= kCoincident_s) {
      m.est = est[hi - 1].r;
    } else if (hi < est.size() && est[hi].t_s - t <= kCoincident_s) {
      m.est = est[hi].r;
    } else if (hi > 0 && hi < est.size() && est[hi].t_s - est[hi - 1].t_s <= max_gap_s) {
      m.est = between ? between(hi - 1, t) : Lerp(est[hi - 1], est[hi], t);
    } else {
      ++r.in_gap;
      continue;
    }
    r.samples.push_back(m);
  }
  return r;
}

std::vector<SegmentDrift> ComputeSegments(const std::vector<MatchedSample>& m, const std::vector<double>& lengths,
                                          double spacing) {
  std::vector<SegmentDrift> out;
  if (m.size() < 2 || !(spacing > 0)) return out;
  const auto dist = [](const MatchedSample& s) { return s.distance_m; };
  const double d0 = m.front().distance_m;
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
      s.start_distance_m = m[i0].distance_m - d0;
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

// ---------------------------------------------------------------- evaluation

bool EvaluateOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (segment_lengths_m.empty()) return fail("segment lengths: expected at least one length");
  for (double L : segment_lengths_m)
    if (!(L > 0 && L <= 1e6)) return fail("segment lengths: each must be in (0, 1e6] m, got " + Num(L, 3));
  if (std::set<double>(segment_lengths_m.begin(), segment_lengths_m.end()).size() != segment_lengths_m.size())
    return fail("segment lengths: a length is given twice");
  if (!(segment_spacing_m >= 0.1 && segment_spacing_m <= 1e6))
    return fail("segment spacing: expected a value in [0.1, 1e6] m, got " + Num(segment_spacing_m, 3));
  if (!(max_gap_s > 0 && max_gap_s <= 3600)) return fail("max gap: expected a value in (0, 3600] s");
  if (!(rpe_delta_s > 0 && rpe_delta_s <= 1e5)) return fail("RPE delta: expected a time in (0, 1e5] s");
  if (!(rpe_delta_m > 0 && rpe_delta_m <= 1e6)) return fail("RPE delta: expected a distance in (0, 1e6] m");
  return true;
}

Evaluation Evaluate(const Truth& truth, const std::vector<EstimateFolder>& estimates, const EvaluateOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError("gvo evaluate: " + why);
  if (estimates.empty()) throw InputError("gvo evaluate: expected at least one estimate folder (--estimate DIR)");
  if (truth.antenna.empty()) throw InputError(truth.path + ": no truth samples");

  Evaluation ev;
  ev.options = opt;
  ev.truth = truth;
  ev.frame = gnss::LocalFrame(gnss::EcefToGeodetic(truth.antenna.front().r));
  for (const auto& p : truth.antenna) ev.truth_enu.push_back({p.t_s, ev.frame.EnuFromEcef(p.r)});
  ev.truth_distance_m = TravelledDistance(ev.truth_enu);
  if (truth.is_static())
    ev.notes.push_back("static truth: every estimate epoch is compared with the point; drift segments and "
                       "distance-based RPE do not apply");
  if (!truth.note.empty()) ev.notes.push_back("truth: " + truth.note);

  // labels: the method, made unique by the folder name (then a counter)
  std::map<std::string, int> uses;
  for (const auto& e : estimates) ++uses[e.method];
  std::set<std::string> taken;

  for (const EstimateFolder& e : estimates) {
    MethodResult r;
    r.method = e.method;
    r.dir = e.dir;
    r.label = e.method;
    if (uses[e.method] > 1) {
      std::string leaf = fs::path(e.dir).lexically_normal().filename().string();
      if (leaf.empty()) leaf = fs::path(e.dir).lexically_normal().parent_path().filename().string();
      r.label = e.method + " [" + leaf + "]";
    }
    for (int k = 2; taken.count(r.label); ++k) r.label = e.method + " #" + std::to_string(k);
    taken.insert(r.label);
    r.epochs = e.antenna.size();
    r.has_trajectory_tum = e.has_trajectory_tum;
    r.trajectory_tum_poses = e.trajectory_tum_poses;
    r.has_satellites = e.has_satellites;
    r.satellites = e.satellites;
    for (const auto& p : e.antenna) r.est_enu.push_back({p.t_s, ev.frame.EnuFromEcef(p.r)});

    // pair the estimate with the truth
    r.interpolation = truth.is_static() ? "none" : e.has_states ? "wnoa" : "linear";
    if (truth.is_static()) {
      for (size_t k = 0; k < r.est_enu.size(); ++k) {
        MatchedSample m;
        m.t_s = r.est_enu[k].t_s;
        m.truth_index = k;
        m.truth = ev.truth_enu.front().r;
        m.est = r.est_enu[k].r;
        r.match.samples.push_back(m);
      }
    } else {
      Interpolator wnoa;
      if (e.has_states)
        // the vehicle pose between the states, the antenna at its lever arm, into g of the evaluation
        wnoa = [&](size_t k, double t) {
          const Eigen::Matrix4d T_gv = Se3Inverse(est::InterpolateWnoa(e.states[k], e.states[k + 1], t).T_vg);
          const Eigen::Vector3d antenna = T_gv.topLeftCorner<3, 3>() * e.r_rv_inv + T_gv.topRightCorner<3, 1>();
          return ev.frame.EnuFromEcef(e.frame.EcefFromEnu(antenna));
        };
      r.match = InterpolateToTruth(ev.truth_enu, ev.truth_distance_m, r.est_enu, opt.max_gap_s, wnoa);
    }
    std::vector<MatchedSample>& ms = r.match.samples;
    if (ms.empty()) {
      char buf[256];
      std::snprintf(buf, sizeof(buf), " (estimate GPS seconds %.3f..%.3f, truth %.3f..%.3f)", r.est_enu.front().t_s,
                    r.est_enu.back().t_s, ev.truth_enu.front().t_s, ev.truth_enu.back().t_s);
      throw InputError(e.dir + "/antenna_ecef.csv: no epoch in common with the truth " + truth.path + buf);
    }

    // optional SE(3) alignment of the estimate onto the truth
    if (opt.align) {
      if (truth.is_static())
        throw InputError("--align: the truth " + truth.path + " is a static point; an SE(3) alignment is not defined");
      std::vector<Eigen::Vector3d> src, dst;
      for (const auto& m : ms) src.push_back(m.est), dst.push_back(m.truth);
      if (!UmeyamaAlignment(src, dst, false, &r.alignment, &why))
        throw InputError("--align: " + e.dir + ": cannot align the estimate to the truth: " + why);
      r.aligned = true;
      for (auto& m : ms) m.est = r.alignment.Apply(m.est);
      for (auto& p : r.est_enu) p.r = r.alignment.Apply(p.r);
    }

    // APE
    std::vector<double> ape, ape_h;
    for (const auto& m : ms) ape.push_back((m.est - m.truth).norm()), ape_h.push_back(Horizontal(m.est - m.truth));
    r.ape = ComputeStats(ape);
    r.ape_h = ComputeStats(ape_h);

    // RPE, segments
    r.rpe_time = ComputeStats(RpeByTime(ms, opt.rpe_delta_s));
    if (!truth.is_static()) {
      r.rpe_distance = ComputeStats(RpeByDistance(ms, opt.rpe_delta_m));
      r.segments = ComputeSegments(ms, opt.segment_lengths_m, opt.segment_spacing_m);
    } else {
      r.rpe_distance = ComputeStats({});
    }
    r.drift = SummariseSegments(r.segments, opt.segment_lengths_m);

    // drift from the start
    const Eigen::Vector3d e0 = ms.front().est - ms.front().truth;
    for (const auto& m : ms) {
      const double d = ((m.est - m.truth) - e0).norm();
      r.drift_from_start_m.push_back(d);
      r.drift_from_start_max_m = std::max(r.drift_from_start_max_m, d);
    }
    r.drift_from_start_final_m = r.drift_from_start_m.back();
    r.truth_distance_m = ms.back().distance_m - ms.front().distance_m;

    // static truth: displacement from the first epoch
    if (truth.is_static()) {
      double sq = 0, sq_h = 0;
      for (const auto& m : ms) {
        const Eigen::Vector3d d = m.est - ms.front().est;
        r.static_max_m = std::max(r.static_max_m, d.norm());
        r.static_max_h_m = std::max(r.static_max_h_m, Horizontal(d));
        sq += d.squaredNorm();
        sq_h += d.head<2>().squaredNorm();
      }
      const Eigen::Vector3d last = ms.back().est - ms.front().est;
      r.static_final_m = last.norm();
      r.static_final_h_m = Horizontal(last);
      r.static_rms_m = std::sqrt(sq / ms.size());
      r.static_rms_h_m = std::sqrt(sq_h / ms.size());
    }
    ev.methods.push_back(std::move(r));
  }
  return ev;
}

// ---------------------------------------------------------------- plots

std::vector<std::pair<std::string, std::string>> RenderEvaluationPlots(const Evaluation& ev,
                                                                       std::vector<std::string>* notes) {
  using plot::Series;
  std::vector<std::pair<std::string, std::string>> out;
  const double t_ref = TimeReference(ev);
  const plot::Color kTruthColor{0, 0, 0};

  // overhead: truth and every estimate, east vs north, equal aspect
  {
    std::vector<Series> s;
    Series truth;
    truth.name = ev.truth.is_static() ? "truth (static point)" : "truth";
    truth.color = kTruthColor;
    for (const auto& p : ev.truth_enu) truth.xs.push_back(p.r.x()), truth.ys.push_back(p.r.y());
    if (ev.truth.is_static()) truth.line = false, truth.marker = plot::Marker::kCross;
    s.push_back(truth);
    for (size_t i = 0; i < ev.methods.size(); ++i) {
      const MethodResult& m = ev.methods[i];
      Series e;
      e.name = m.label;
      e.color = plot::PaletteColor(static_cast<int>(i));
      for (size_t k = 0; k < m.est_enu.size(); ++k) {
        if (k > 0 && m.est_enu[k].t_s - m.est_enu[k - 1].t_s > ev.options.max_gap_s)
          e.xs.push_back(kNaN), e.ys.push_back(kNaN);  // break the line at a gap
        e.xs.push_back(m.est_enu[k].r.x());
        e.ys.push_back(m.est_enu[k].r.y());
      }
      s.push_back(e);
    }
    if (!ev.truth.is_static()) {
      Series start;
      start.name = "start";
      start.color = kTruthColor;
      start.line = false;
      start.marker = plot::Marker::kCircle;
      start.xs = {ev.truth_enu.front().r.x()};
      start.ys = {ev.truth_enu.front().r.y()};
      s.push_back(start);
    }
    plot::PlotOptions o;
    o.equal_aspect = true;
    o.height = 800;
    out.emplace_back("overhead.png", plot::RenderLinePlotPng("Overhead view: antenna, truth and estimates" +
                                                                 std::string(ev.options.align ? " (aligned)" : ""),
                                                             "east (m)", "north (m)", s, o));
  }

  // error from the start vs travelled distance (vs time for a static truth)
  {
    std::vector<Series> s;
    for (size_t i = 0; i < ev.methods.size(); ++i) {
      const MethodResult& m = ev.methods[i];
      const auto& ms = m.match.samples;
      Series e;
      e.name = m.label;
      e.color = plot::PaletteColor(static_cast<int>(i));
      for (size_t k = 0; k < ms.size(); ++k) {
        if (k > 0 && ms[k].truth_index != ms[k - 1].truth_index + 1) e.xs.push_back(kNaN), e.ys.push_back(kNaN);
        e.xs.push_back(ev.truth.is_static() ? ms[k].t_s - t_ref : ms[k].distance_m - ms.front().distance_m);
        e.ys.push_back(m.drift_from_start_m[k]);
      }
      s.push_back(e);
    }
    plot::PlotOptions o;
    o.y_from_zero = true;
    o.x_from_zero = true;
    if (ev.truth.is_static())
      out.emplace_back("error_vs_distance.png",
                       plot::RenderLinePlotPng("Displacement from the first epoch (static truth)", TimeAxisLabel(t_ref),
                                               "|displacement| (m)", s, o));
    else
      out.emplace_back("error_vs_distance.png",
                       plot::RenderLinePlotPng("Position error from the start vs travelled distance",
                                               "travelled distance of the truth (m)",
                                               "|error - error at start| (m)", s, o));
  }

  // drift of every segment
  {
    std::vector<Series> s;
    const plot::Marker markers[] = {plot::Marker::kCircle, plot::Marker::kSquare, plot::Marker::kTriangle,
                                    plot::Marker::kCross};
    size_t total = 0;
    for (size_t i = 0; i < ev.methods.size(); ++i) {
      for (size_t j = 0; j < ev.options.segment_lengths_m.size(); ++j) {
        const double L = ev.options.segment_lengths_m[j];
        Series e;
        e.name = ev.methods[i].label + ", " + plot::FormatTick(L, L == std::floor(L) ? 1.0 : 0.1) + " m";
        e.color = plot::PaletteColor(static_cast<int>(i));
        e.marker = markers[j % 4];
        e.line_width = 1;
        for (const auto& seg : ev.methods[i].segments)
          if (seg.length_m == L) e.xs.push_back(seg.start_distance_m), e.ys.push_back(seg.error_m);
        total += e.xs.size();
        s.push_back(e);
      }
    }
    if (ev.truth.is_static()) {
      notes->push_back("segment_drift.png not written: the truth is a static point, so there are no segments");
    } else if (total == 0) {
      notes->push_back("segment_drift.png not written: no complete segment (the matched truth is shorter than "
                       "the shortest segment length)");
    } else {
      plot::PlotOptions o;
      o.y_from_zero = true;
      out.emplace_back("segment_drift.png",
                       plot::RenderLinePlotPng("Drift per segment (error of the estimated displacement)",
                                               "segment start: travelled distance of the truth (m)",
                                               "drift at the segment end (m)", s, o));
    }
  }

  // satellites used vs time
  {
    std::vector<Series> s;
    std::string missing;
    for (size_t i = 0; i < ev.methods.size(); ++i) {
      const MethodResult& m = ev.methods[i];
      if (!m.has_satellites) {
        missing += (missing.empty() ? "" : ", ") + m.dir;
        continue;
      }
      Series e;
      e.name = m.label;
      e.color = plot::PaletteColor(static_cast<int>(i));
      for (size_t k = 0; k < m.satellites.size(); ++k) {
        if (k > 0 && m.satellites[k].t_s - m.satellites[k - 1].t_s > ev.options.max_gap_s)
          e.xs.push_back(kNaN), e.ys.push_back(kNaN);
        e.xs.push_back(m.satellites[k].t_s - t_ref);
        e.ys.push_back(m.satellites[k].satellites);
      }
      s.push_back(e);
    }
    if (s.empty()) {
      notes->push_back("satellites.png not written: no estimate folder has satellites.csv");
    } else {
      if (!missing.empty()) notes->push_back("satellites.png: no satellites.csv in " + missing);
      plot::PlotOptions o;
      o.y_from_zero = true;
      out.emplace_back("satellites.png", plot::RenderLinePlotPng("Satellites used by the estimator",
                                                                 TimeAxisLabel(t_ref), "satellites", s, o));
    }
  }
  return out;
}

// ---------------------------------------------------------------- metrics.json

namespace {

using Json = nlohmann::ordered_json;

Json Finite(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json StatsJson(const Stats& s) {
  return Json{{"count", s.count},        {"rmse", Finite(s.rmse)}, {"mean", Finite(s.mean)},
              {"median", Finite(s.median)}, {"std", Finite(s.std)},   {"min", Finite(s.min)},
              {"max", Finite(s.max)}};
}

// Adds the drift figures of one length to `j`.
void AddDriftStats(const Stats& m, const Stats& pct, Json* j) {
  (*j)["count"] = m.count;
  (*j)["mean_m"] = Finite(m.mean);
  (*j)["median_m"] = Finite(m.median);
  (*j)["max_m"] = Finite(m.max);
  (*j)["mean_pct"] = Finite(pct.mean);
  (*j)["median_pct"] = Finite(pct.median);
  (*j)["max_pct"] = Finite(pct.max);
}

Json MethodJson(const Evaluation& ev, const MethodResult& m) {
  const auto& ms = m.match.samples;
  Json j;
  j["method"] = m.method;
  j["label"] = m.label;
  j["estimate_dir"] = m.dir;
  j["epochs"] = m.epochs;
  j["trajectory_tum_poses"] = m.has_trajectory_tum ? Json(m.trajectory_tum_poses) : Json(nullptr);
  j["interpolation"] = m.interpolation;
  j["matching"] = Json{{"matched_samples", ms.size()},
                       {"truth_samples_outside_estimate_span", m.match.outside_span},
                       {"truth_samples_in_estimate_gaps", m.match.in_gap},
                       {"first_t_s", ms.front().t_s},
                       {"last_t_s", ms.back().t_s},
                       {"duration_s", ms.back().t_s - ms.front().t_s},
                       {"truth_distance_m", m.truth_distance_m}};
  Json a{{"applied", m.aligned}};
  if (m.aligned) {
    Json C = Json::array();
    for (int r = 0; r < 3; ++r) C.push_back(Json::array({m.alignment.C(r, 0), m.alignment.C(r, 1), m.alignment.C(r, 2)}));
    a["C"] = C;
    a["r_m"] = Vec(m.alignment.r);
    a["definition"] = "est_aligned = C est + r (SE(3) Umeyama, least squares over the matched samples)";
  }
  j["alignment"] = a;
  j["ape_m"] = StatsJson(m.ape);
  j["ape_horizontal_m"] = StatsJson(m.ape_h);
  Json rpe_t = StatsJson(m.rpe_time);
  rpe_t["delta_s"] = ev.options.rpe_delta_s;
  Json rpe_d = StatsJson(m.rpe_distance);
  rpe_d["delta_m"] = ev.options.rpe_delta_m;
  if (ev.truth.is_static()) rpe_d["note"] = "not applicable: static truth";
  j["rpe_m"] = Json{{"by_time", rpe_t}, {"by_distance", rpe_d}};

  Json per_length = Json::array(), segs = Json::array();
  for (const auto& d : m.drift) {
    Json x, h;
    x["length_m"] = d.length_m;
    AddDriftStats(d.m, d.pct, &x);
    AddDriftStats(d.h_m, d.h_pct, &h);
    x["horizontal"] = h;
    per_length.push_back(x);
  }
  for (const auto& s : m.segments)
    segs.push_back(Json{{"length_m", s.length_m},
                        {"start_t_s", s.start_t_s},
                        {"start_rel_s", s.start_t_s - ms.front().t_s},
                        {"end_t_s", s.end_t_s},
                        {"start_distance_m", s.start_distance_m},
                        {"travelled_m", s.travelled_m},
                        {"error_m", s.error_m},
                        {"error_pct", s.error_pct},
                        {"error_horizontal_m", s.error_h_m},
                        {"error_horizontal_pct", s.error_h_pct},
                        {"error_enu_m", Vec(s.error)},
                        {"spans_gap", s.spans_gap}});
  Json drift{{"per_length", per_length}, {"segments", segs}};
  if (ev.truth.is_static()) drift["note"] = "not applicable: static truth";
  j["drift"] = drift;
  j["drift_from_start_m"] = Json{{"final", m.drift_from_start_final_m},
                                 {"max", m.drift_from_start_max_m},
                                 {"final_pct_of_distance", m.truth_distance_m > 0
                                                               ? Finite(100.0 * m.drift_from_start_final_m /
                                                                        m.truth_distance_m)
                                                               : Json(nullptr)}};
  if (ev.truth.is_static())
    j["static"] = Json{{"displacement_from_first_epoch_m",
                        Json{{"final", m.static_final_m}, {"max", m.static_max_m}, {"rms", m.static_rms_m}}},
                       {"horizontal_displacement_from_first_epoch_m",
                        Json{{"final", m.static_final_h_m}, {"max", m.static_max_h_m}, {"rms", m.static_rms_h_m}}}};
  if (m.has_satellites) {
    std::vector<double> n;
    for (const auto& s : m.satellites) n.push_back(s.satellites);
    const Stats st = ComputeStats(n);
    j["satellites"] = Json{{"epochs", st.count},
                           {"median", Finite(st.median)},
                           {"mean", Finite(st.mean)},
                           {"min", Finite(st.min)},
                           {"max", Finite(st.max)}};
  } else {
    j["satellites"] = nullptr;
  }
  return j;
}

}  // namespace

std::string MetricsJson(const Evaluation& ev, const std::vector<std::string>& plots,
                        const std::vector<std::string>& plot_notes) {
  Json j;
  j["tool"] = "gvo evaluate";
#ifdef GVO_VERSION
  j["software_version"] = GVO_VERSION;
#endif
  Json truth{{"path", ev.truth.path},
             {"format", TruthFormatName(ev.truth.format)},
             {"samples", ev.truth.antenna.size()}};
  if (ev.truth.format == TruthFormat::kDataset) truth["lever_arm_r_rv_inv_m"] = Vec(ev.truth.r_rv_inv);
  if (!ev.truth.is_static())
    truth["gps_time_span_s"] = Json::array({ev.truth_enu.front().t_s, ev.truth_enu.back().t_s});
  truth["travelled_distance_m"] = ev.truth_distance_m.back();
  truth["note"] = ev.truth.note;
  Json dirs = Json::array();
  for (const auto& m : ev.methods) dirs.push_back(m.dir);
  j["inputs"] = Json{{"truth", truth}, {"estimates", dirs}};
  const gnss::Geodetic& o = ev.frame.origin();
  j["enu_origin"] = Json{{"lat_deg", gnss::RadToDeg(o.lat_rad)},
                         {"lon_deg", gnss::RadToDeg(o.lon_rad)},
                         {"h_m", o.h_m},
                         {"ecef_m", Vec(ev.frame.r_origin_ecef())},
                         {"definition", "local ENU (x east, y north, z up) at the first truth sample (antenna)"}};
  j["parameters"] = Json{{"segment_lengths_m", ev.options.segment_lengths_m},
                         {"segment_spacing_m", ev.options.segment_spacing_m},
                         {"align", ev.options.align},
                         {"max_gap_s", ev.options.max_gap_s},
                         {"rpe_delta_s", ev.options.rpe_delta_s},
                         {"rpe_delta_m", ev.options.rpe_delta_m},
                         {"interpolation",
                          "per method (methods[].interpolation), to the truth time stamps: 'wnoa' = the "
                          "estimator's continuous-time trajectory, the WNOA posterior mean on SE(3) between "
                          "consecutive states (trajectory.tum poses, states.csv velocities), antenna = T_gv(t) "
                          "r_rv_inv; 'linear' = antenna_ecef.csv linear in position; 'none' = static truth"},
                         {"time_reference_gps_s", TimeReference(ev)}};
  j["notes"] = ev.notes;
  Json methods = Json::array();
  for (const auto& m : ev.methods) methods.push_back(MethodJson(ev, m));
  j["methods"] = methods;
  j["plots"] = Json{{"written", plots}, {"notes", plot_notes}};
  return j.dump(2) + "\n";
}

void WriteEvaluation(const std::string& out_dir, const Evaluation& ev) {
  // everything in memory first: a failure below writes nothing
  std::vector<std::string> notes, names;
  const auto pngs = RenderEvaluationPlots(ev, &notes);
  for (const auto& p : pngs) names.push_back(p.first);
  const std::string json = MetricsJson(ev, names, notes);

  std::error_code ec;
  if (out_dir.empty()) throw InputError("--out: expected a folder");
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
    throw InputError(out_dir + ": exists and is not a folder; expected an output folder for --out");
  MakeDirectories(out_dir);
  const fs::path d(out_dir);
  for (const char* name : kPlotNames)
    if (std::find(names.begin(), names.end(), name) == names.end()) fs::remove(d / name, ec);  // stale
  for (const auto& p : pngs) WriteFileAtomically((d / p.first).string(), p.second);
  WriteFileAtomically((d / "metrics.json").string(), json);
}

// ---------------------------------------------------------------- the command

const char* const kEvaluateUsage =
    "usage: gvo evaluate --estimate DIR [--estimate DIR ...] --truth (DATASET|FILE) --out DIR\n"
    "                    [--segments 25,50] [--spacing 25] [--align] [--max-gap 1.5] [--quiet]\n"
    "\n"
    "Scores the antenna positions of each estimate folder (antenna_ecef.csv and solution.json\n"
    "written by 'gvo estimate') against a ground truth, in the ENU frame at the first truth\n"
    "sample, and writes DIR/metrics.json and PNG plots (overhead, error_vs_distance,\n"
    "segment_drift, satellites). Estimates are interpolated to the truth time stamps along the\n"
    "estimator's continuous-time trajectory when the folder has states.csv (TDCP: the WNOA\n"
    "posterior mean between states), otherwise linearly; metrics.json says which.\n"
    "  --estimate DIR   an estimate folder; repeat for several methods on the same plots\n"
    "  --truth PATH     a DATASET folder (truth.csv + meta.yaml lever arm), UrbanNav ground truth\n"
    "                   'week,tow,lat,lon,h' rows, or a static point file 'lat lon h'\n"
    "  --out DIR        output folder (created if needed)\n"
    "  --segments LIST  drift segment lengths in metres, comma-separated (default 25,50)\n"
    "  --spacing M      distance between segment starts in metres (default 25)\n"
    "  --align          SE(3) Umeyama alignment of each estimate onto the truth first\n"
    "  --max-gap S      do not interpolate across estimate gaps longer than S seconds (default 1.5)\n"
    "  --quiet          print nothing on success\n";

namespace {

double ParseNumberArg(const std::string& opt, const std::string& v) {
  double x;
  if (!ParseFinite(Trim(v), &x)) throw InputError(opt + ": expected a number, got '" + v + "'");
  return x;
}

}  // namespace

int RunEvaluateCommand(const std::vector<std::string>& args) {
  std::vector<std::string> estimate_dirs;
  std::string truth_path, out;
  EvaluateOptions opt;
  bool quiet = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw InputError(a + ": expected a value after " + a + " (see --help)");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kEvaluateUsage;
      return 0;
    } else if (a == "--estimate") {
      estimate_dirs.push_back(value());
    } else if (a == "--truth") {
      if (!truth_path.empty()) throw InputError("--truth: given twice; expected one ground truth");
      truth_path = value();
    } else if (a == "--out") {
      out = value();
    } else if (a == "--segments") {
      opt.segment_lengths_m.clear();
      const std::string v = value();
      for (const std::string& f : SplitComma(v)) opt.segment_lengths_m.push_back(ParseNumberArg("--segments", f));
    } else if (a == "--spacing") {
      opt.segment_spacing_m = ParseNumberArg(a, value());
    } else if (a == "--max-gap") {
      opt.max_gap_s = ParseNumberArg(a, value());
    } else if (a == "--align") {
      opt.align = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      throw InputError(a + ": unknown argument of 'gvo evaluate' (see --help)");
    }
  }
  if (estimate_dirs.empty()) throw InputError("gvo evaluate: expected --estimate DIR (see --help)");
  if (truth_path.empty()) throw InputError("gvo evaluate: expected --truth DATASET or --truth FILE (see --help)");
  if (out.empty()) throw InputError("gvo evaluate: expected --out DIR (see --help)");
  std::string why;
  if (!opt.IsValid(&why)) throw InputError("gvo evaluate: " + why);

  const Truth truth = LoadTruth(truth_path);
  std::vector<EstimateFolder> estimates;
  for (const auto& d : estimate_dirs) estimates.push_back(ReadEstimateFolder(d));
  const Evaluation ev = Evaluate(truth, estimates, opt);
  WriteEvaluation(out, ev);

  if (!quiet) {
    for (const auto& m : ev.methods) {
      std::string line = "gvo evaluate: " + m.label + ": " + std::to_string(m.match.samples.size()) +
                         " samples, APE RMSE " + Num(m.ape.rmse, 3) + " m";
      if (ev.truth.is_static()) line += ", final displacement " + Num(m.static_final_m, 3) + " m";
      for (const auto& d : m.drift)
        if (d.m.count > 0)
          line += ", " + Num(d.length_m, 0) + " m drift mean " + Num(d.m.mean, 3) + " m (" + Num(d.pct.mean, 2) +
                  " %) over " + std::to_string(d.m.count);
      std::cerr << line << "\n";
    }
    std::cerr << "gvo evaluate: wrote " << out << "/metrics.json\n";
  }
  return 0;
}

}  // namespace gvo::tools
