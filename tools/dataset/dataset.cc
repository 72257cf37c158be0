#include "tools/dataset/dataset.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "sensors/common/atomic_file.h"
#include "sensors/common/cleanup.h"
#include "sensors/common/error.h"
#include "tools/io/csv.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

std::string FormatTruthCsv(const std::vector<TruthSample>& samples) {
  std::string out = "gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw\n";
  char buf[256];
  for (const auto& s : samples) {
    Eigen::Quaterniond q = s.q_ev.normalized();
    if (q.w() < 0) q.coeffs() *= -1.0;
    // round tow to the 0.1 ms printed, carrying into the week: 604799.99996
    // must not print as tow 604800.0000, which no reader accepts
    const gnss::GpsTime t(s.t.week(), std::round(s.t.tow_s() * 1e4) / 1e4);
    std::snprintf(buf, sizeof(buf), "%d,%.4f,%.4f,%.4f,%.4f,%.9f,%.9f,%.9f,%.9f\n", t.week(), t.tow_s(),
                  s.r_ve_ine.x(), s.r_ve_ine.y(), s.r_ve_ine.z(), q.x(), q.y(), q.z(), q.w());
    out += buf;
  }
  return out;
}

std::vector<TruthSample> ReadTruthCsv(const std::string& path) {
  const std::string text = ReadFileOrThrow(path);
  std::istringstream in(text);
  std::string line;
  std::vector<TruthSample> out;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != "gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw")
        throw InputError(Where(path, 1, "expected the header 'gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw'"));
      continue;
    }
    if (line.empty()) continue;
    // exactly nine fields: a whole week number and eight finite numbers
    const std::vector<std::string> f = SplitComma(line);
    double v[9];
    bool ok = f.size() == 9;
    for (size_t k = 1; ok && k < 9; ++k) ok = ParseFinite(f[k], &v[k]);
    ok = ok && !f[0].empty() && f[0].size() <= 6 &&
         std::all_of(f[0].begin(), f[0].end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!ok)
      throw InputError(Where(path, n, "expected 9 comma-separated numbers gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw"));
    const int week = std::stoi(f[0]);
    const double tow = v[1], x = v[2], y = v[3], z = v[4], qx = v[5], qy = v[6], qz = v[7], qw = v[8];
    if (week > 10000 || tow < 0 || tow >= 604800.0)
      throw InputError(Where(path, n, "gps_week must be in [0, 10000] and tow_s in [0, 604800)"));
    if (!(std::fabs(x) <= 1e8 && std::fabs(y) <= 1e8 && std::fabs(z) <= 1e8))
      throw InputError(Where(path, n, "x_m, y_m, z_m must be ECEF coordinates within +-1e8 m"));
    const double qn = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    if (!(std::fabs(qn - 1.0) < 1e-3)) throw InputError(Where(path, n, "quaternion is not of unit length"));
    TruthSample s;
    s.t = gnss::GpsTime(week, tow);
    s.r_ve_ine = Eigen::Vector3d(x, y, z);
    s.q_ev = Eigen::Quaterniond(qw, qx, qy, qz).normalized();
    if (!out.empty() && !(out.back().t < s.t)) throw InputError(Where(path, n, "times must increase"));
    out.push_back(s);
  }
  if (out.empty()) throw InputError(path + ": no truth samples");
  return out;
}

DatasetStaging::DatasetStaging(const std::string& dir, const std::vector<std::string>& markers) : dir_(dir) {
  // "out/run/" names the folder "out/run": stage beside it, not inside it
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  const fs::path p = fs::absolute(d.empty() ? fs::path(".") : fs::path(d));
  const std::string leaf = p.filename().string();
  if (d.empty() || leaf.empty() || leaf == "." || leaf == "..")
    throw InputError("'" + dir + "': expected a dataset folder name such as out/run");
  lock_ = std::make_unique<OutputLock>(p.string());
  // replacing a folder deletes it: only ever replace an earlier dataset
  std::error_code ec;
  if (fs::exists(p, ec)) {
    bool ours = fs::is_directory(p, ec) && fs::is_empty(p, ec);
    std::string names;
    for (const auto& m : markers) {
      ours = ours || (fs::is_directory(p, ec) && fs::exists(p / m, ec));
      names += (names.empty() ? "" : " or ") + m;
    }
    if (!ours)
      throw InputError(dir + ": exists and is not an earlier output of this command (no " + names +
                       "); refusing to replace it");
  }
  dir_ = p.string();
  // what runs that died on this output left (never a live process's, nor another host's)
  for (const std::string& what : RemoveStaleTemporaries(p.parent_path().string(), leaf))
    std::fprintf(stderr, "gvo: %s: %s, left by a process that no longer runs\n", dir.c_str(), what.c_str());
  tmp_ = (p.parent_path() / TemporaryName(leaf)).string();
  fs::remove_all(tmp_, ec);
  fs::remove_all(tmp_ + ".old", ec);  // left by a run that died inside Commit()
  MakeDirectories(tmp_);
  RegisterTemporaryPath(tmp_);  // removed if a signal ends the process (sensors/common/cleanup.h)
}

DatasetStaging::~DatasetStaging() {
  UnregisterTemporaryPath(tmp_);
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

std::string DatasetStaging::PathOf(const std::string& rel) {
  const fs::path p = fs::path(tmp_) / rel;
  MakeDirectories(p.parent_path().string());
  return p.string();
}

void DatasetStaging::Commit() {
  if (committed_) throw std::logic_error("DatasetStaging::Commit called twice for " + dir_);
  // from here a signal leaves the folders as they are: a later run restores or removes them
  UnregisterTemporaryPath(tmp_);
  std::error_code ec;
  const std::string old = tmp_ + ".old";
  const bool had = fs::exists(dir_);
  if (had) {
    fs::rename(dir_, old, ec);
    if (ec) throw std::runtime_error("cannot move the previous " + dir_ + " aside: " + ec.message());
  }
  fs::rename(tmp_, dir_, ec);
  if (ec) {
    if (had) fs::rename(old, dir_, ec);
    throw std::runtime_error("cannot move the new dataset into " + dir_);
  }
  if (had) fs::remove_all(old, ec);
  committed_ = true;
}

Eigen::Vector3d ReadMetaLeverArm(const std::string& meta) {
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

std::optional<gnss::Geodetic> ReadMetaEnuOrigin(const std::string& meta) {
  std::error_code ec;
  if (!fs::is_regular_file(meta, ec))
    throw InputError(meta + ": no such file; a DATASET needs meta.yaml with enu_origin: {lat_deg, lon_deg, h_m}");
  const YAML::Node root_node = ParseYaml(ReadFileOrThrow(meta), meta);
  StrictMap root(root_node, meta, "");
  if (!root.Has("enu_origin")) return std::nullopt;
  StrictMap o = root.Map("enu_origin");
  double lat = 0.0, lon = 0.0;
  gnss::Geodetic g;
  for (const char* key : {"lat_deg", "lon_deg", "h_m"})
    if (!o.Has(key)) throw InputError(o.Error(key, "missing; expected enu_origin: {lat_deg, lon_deg, h_m}"));
  o.Read("lat_deg", &lat, -90.0, 90.0);
  o.Read("lon_deg", &lon, -180.0, 360.0);
  o.Read("h_m", &g.h_m, -1e4, 1e6);
  g.lat_rad = gnss::DegToRad(lat);
  g.lon_rad = gnss::DegToRad(lon);
  return g;
}

}  // namespace gvo::tools
