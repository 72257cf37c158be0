#include "tools/eval/trajectory_file.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "sensors/common/error.h"
#include "sensors/gnss/gps_time.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/eval/truth.h"
#include "tools/io/csv.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

constexpr const char* kEcefCsvHeader = "gps_week,tow_s,x_m,y_m,z_m";
constexpr const char* kFormats = "tum, kitti, rtklib_pos or ecef_csv";

// RTKLIB's column line: its time system and how the position is written.
struct PosLayout {
  enum class Time { kGpst, kUtc, kJst } time = Time::kGpst;
  enum class Position { kDegrees, kDms, kEcef } position = Position::kDegrees;
  int line = 0;  // of the column line
};

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// The '%' header: the column line ("%  GPST  latitude(deg) ...") and the height's datum.
PosLayout ReadPosHeader(const std::string& path, const std::vector<std::string>& lines) {
  PosLayout layout;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = Trim(lines[i]);
    if (!StartsWith(t, "%")) continue;
    const int n = static_cast<int>(i) + 1;
    // "(lat/lon/height=WGS84/ellipsoidal,Q=...": the datum and the height
    const size_t dh = t.find("lat/lon/height=");
    if (dh != std::string::npos) {
      const std::string what = t.substr(dh + 15, t.find_first_of(",)", dh + 15) - (dh + 15));
      if (what != "WGS84/ellipsoidal")
        throw InputError(Where(path, n,
                               "positions in " + what +
                                   "; expected WGS84 with ellipsoidal heights (RTKLIB out-datum=wgs84, "
                                   "out-height=ellipsoidal) or ECEF output (rnx2rtkp -e)"));
    }
    const std::vector<std::string> f = SplitSpace(Trim(t.substr(1)));
    if (f.size() < 2 || (f[0] != "GPST" && f[0] != "UTC" && f[0] != "JST")) continue;
    layout.line = n;
    layout.time = f[0] == "GPST" ? PosLayout::Time::kGpst : f[0] == "UTC" ? PosLayout::Time::kUtc : PosLayout::Time::kJst;
    if (StartsWith(f[1], "latitude(deg)"))
      layout.position = PosLayout::Position::kDegrees;
    else if (StartsWith(f[1], "latitude(d"))
      layout.position = PosLayout::Position::kDms;
    else if (StartsWith(f[1], "x-ecef"))
      layout.position = PosLayout::Position::kEcef;
    else
      throw InputError(Where(path, n,
                             "the columns '" + f[1] +
                                 "...' are not absolute positions; expected latitude(deg), latitude(d'\") or "
                                 "x-ecef(m) (a relative e/n/u-baseline solution has no absolute position)"));
  }
  if (layout.line == 0)
    throw InputError(path + ": no RTKLIB column line ('%  GPST  latitude(deg) longitude(deg) height(m) Q ns ...'); "
                            "expected a solution file of rnx2rtkp or rtkpost");
  return layout;
}

// "d m s" with the sign on the degrees (RTKLIB writes "-0 30 12.3" south of the equator too).
bool ParseDms(const std::string& d, const std::string& m, const std::string& s, double* deg) {
  double vd = 0.0, vm = 0.0, vs = 0.0;
  if (!ParseFinite(d, &vd) || !ParseFinite(m, &vm) || !ParseFinite(s, &vs)) return false;
  if (vm < 0.0 || vm >= 60.0 || vs < 0.0 || vs >= 60.0 + 1e-6) return false;
  const double sign = Trim(d).rfind('-', 0) == 0 ? -1.0 : 1.0;
  *deg = sign * (std::fabs(vd) + vm / 60.0 + vs / 3600.0);
  return true;
}

// The time of a row (two fields), as GPS seconds.
bool ParsePosTime(const std::string& a, const std::string& b, PosLayout::Time system, double* t_s) {
  gnss::Calendar cal;
  if (a.find('/') != std::string::npos) {
    int y = 0, mo = 0, d = 0, h = 0, mi = 0;
    double sec = 0.0;
    char extra = 0;
    if (std::sscanf(a.c_str(), "%d/%d/%d%c", &y, &mo, &d, &extra) != 3) return false;
    if (std::sscanf(b.c_str(), "%d:%d:%lf%c", &h, &mi, &sec, &extra) != 3) return false;
    if (y < 1980 || y > 2200 || mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 ||
        !(sec >= 0.0 && sec < 61.0))
      return false;
    cal = {y, mo, d, h, mi, sec};
  } else {
    double t = 0.0;
    if (!ParseWeekTow(a, b, &t)) return false;
    if (system == PosLayout::Time::kGpst) {
      *t_s = t;
      return true;
    }
    cal = gnss::GpsTime::FromSecondsSinceEpoch(t).ToCalendar();  // the row's UTC (or JST) as a calendar
  }
  if (system == PosLayout::Time::kGpst) {
    *t_s = gnss::GpsTime::FromCalendar(cal).SecondsSinceEpoch();
    return true;
  }
  if (system == PosLayout::Time::kJst) {  // JST = UTC + 9 h
    cal = (gnss::GpsTime::FromCalendar(cal) - 9.0 * 3600.0).ToCalendar();
  }
  *t_s = gnss::GpsFromUtc(cal).SecondsSinceEpoch();
  return true;
}

// The "# g origin: lat_deg A lon_deg B h_m C" comment of a gvo estimate TUM file, read from its
// comment lines; a header that says its frame is not ENU (our VO's) is refused there too.
bool TumOrigin(const std::string& path, gnss::Geodetic* g) {
  for (const std::string& line : ReadLines(path, "expected TUM rows 't tx ty tz qx qy qz qw'")) {
    const std::string t = Trim(line);
    if (StartsWith(t, "#") && t.find("(not ENU)") != std::string::npos)
      throw InputError(path + ": its header says its frame is not ENU ('" + t +
                       "'): a VO trajectory in its own frame; score its folder (gvo evaluate --estimate DIR), "
                       "which aligns it");
    if (!StartsWith(t, "# g origin:")) continue;
    const std::vector<std::string> f = SplitSpace(t.substr(11));
    if (f.size() == 6 && f[0] == "lat_deg" && f[2] == "lon_deg" && f[4] == "h_m" && ParseGeodetic(f[1], f[3], f[5], g))
      return true;
    throw InputError(path + ": '" + t + "': expected '# g origin: lat_deg A lon_deg B h_m C'");
  }
  return false;
}

}  // namespace

const char* TrajectoryFormatName(TrajectoryFormat f) {
  switch (f) {
    case TrajectoryFormat::kAuto:
      return "auto";
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kKitti:
      return "kitti";
    case TrajectoryFormat::kRtklibPos:
      return "rtklib_pos";
    case TrajectoryFormat::kEcefCsv:
      return "ecef_csv";
  }
  return "?";
}

TrajectoryFormat ParseTrajectoryFormat(const std::string& text, const std::string& option) {
  for (TrajectoryFormat f : {TrajectoryFormat::kAuto, TrajectoryFormat::kTum, TrajectoryFormat::kKitti,
                             TrajectoryFormat::kRtklibPos, TrajectoryFormat::kEcefCsv})
    if (text == TrajectoryFormatName(f)) return f;
  throw InputError(option + ": '" + text + "'; expected auto, " + kFormats);
}

TrajectoryPoint ParseTrajectoryPoint(const std::string& text, const std::string& option) {
  if (text == "vehicle") return TrajectoryPoint::kVehicle;
  if (text == "antenna") return TrajectoryPoint::kAntenna;
  throw InputError(option + ": '" + text + "'; expected vehicle or antenna");
}

TrajectoryFormat DetectTrajectoryFormat(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path, std::string("expected a trajectory file: ") + kFormats);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = Trim(lines[i]);
    if (t.empty()) continue;
    if (StartsWith(t, "%")) return TrajectoryFormat::kRtklibPos;
    if (t == kEcefCsvHeader) return TrajectoryFormat::kEcefCsv;
    if (StartsWith(t, "#")) continue;
    const size_t n = SplitSpace(t).size();
    if (n == 8) return TrajectoryFormat::kTum;
    if (n == 12) return TrajectoryFormat::kKitti;
    throw InputError(Where(path, static_cast<int>(i) + 1,
                           "cannot tell the format from this row of " + std::to_string(n) +
                               " fields (TUM has 8, KITTI 12; an RTKLIB .pos starts with '%' lines, an ECEF CSV "
                               "with the header '" + kEcefCsvHeader + "'); give --format " + kFormats));
  }
  throw InputError(path + ": no data rows; expected a trajectory file (" + kFormats + ")");
}

std::vector<TimedPoint> ReadRtklibPos(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path, "expected an RTKLIB solution file (.pos)");
  const PosLayout layout = ReadPosHeader(path, lines);
  const size_t n_pos = layout.position == PosLayout::Position::kDms ? 7 : 3;  // d m s, d m s, h
  std::vector<TimedPoint> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = Trim(lines[i]);
    if (t.empty() || StartsWith(t, "%")) continue;
    const int n = static_cast<int>(i) + 1;
    const std::vector<std::string> f = SplitSpace(t);
    TimedPoint p;
    bool ok = f.size() >= 2 + n_pos + 2 && ParsePosTime(f[0], f[1], layout.time, &p.t_s);
    int q = 0;
    ok = ok && ParseWhole(f[2 + n_pos], 1, &q) && q >= 1 && q <= 6;
    if (ok && layout.position == PosLayout::Position::kEcef) {
      double v[3];
      for (int k = 0; ok && k < 3; ++k) ok = ParseFinite(f[2 + k], &v[k]) && std::fabs(v[k]) <= 1e8;
      if (ok) p.r = Eigen::Vector3d(v[0], v[1], v[2]);
      ok = ok && p.r.norm() > 6.0e6;  // on or above the Earth
    } else if (ok) {
      gnss::Geodetic g;
      double lat = 0.0, lon = 0.0;
      if (layout.position == PosLayout::Position::kDegrees)
        ok = ParseGeodetic(f[2], f[3], f[4], &g);
      else
        ok = ParseDms(f[2], f[3], f[4], &lat) && ParseDms(f[5], f[6], f[7], &lon) && ParseFinite(f[8], &g.h_m) &&
             std::fabs(lat) <= 90.0 && lon >= -180.0 && lon <= 360.0 && g.h_m >= -1e4 && g.h_m <= 1e6;
      if (ok && layout.position == PosLayout::Position::kDms) {
        g.lat_rad = gnss::DegToRad(lat);
        g.lon_rad = gnss::DegToRad(lon);
      }
      if (ok) p.r = gnss::GeodeticToEcef(g);
    }
    if (!ok)
      throw InputError(Where(path, n,
                             std::string("expected a solution row of the columns at line ") + std::to_string(layout.line) +
                                 ": the time ('week tow' or 'yyyy/mm/dd hh:mm:ss.sss'), the position (" +
                                 (layout.position == PosLayout::Position::kEcef ? "x y z, ECEF metres"
                                  : layout.position == PosLayout::Position::kDms
                                      ? "latitude and longitude as 'd m s', height in metres"
                                      : "latitude and longitude in degrees, height in metres") +
                                 "), then Q (1-6) and ns"));
    if (!out.empty() && !(p.t_s > out.back().t_s)) throw InputError(Where(path, n, "times must increase"));
    out.push_back(p);
  }
  if (out.empty()) throw InputError(path + ": no epochs after the RTKLIB header; expected solution rows");
  return out;
}

TrajectoryContext ContextOfTruth(const Truth& truth) {
  TrajectoryContext c;
  if (truth.has_enu_origin) c.enu_origin = truth.enu_origin;
  c.r_rv_inv = truth.r_rv_inv;
  c.truth_has_vehicle = truth.format == TruthFormat::kDataset && truth.vehicle.size() == truth.antenna.size();
  c.truth_is_kitti = truth.format == TruthFormat::kKitti;
  if (c.truth_is_kitti)
    for (const TimedPoint& p : truth.antenna) c.kitti_times.push_back(p.t_s);
  return c;
}

EstimateFolder ReadTrajectoryFile(const std::string& path, TrajectoryFormat format, TrajectoryPoint point,
                                  const TrajectoryContext& context, const std::string& label) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path + ": no such file; expected a trajectory file (" + kFormats + ") or an estimate folder");
  if (format == TrajectoryFormat::kAuto) format = DetectTrajectoryFormat(path);
  EstimateFolder e;
  e.dir = path;
  e.source = path;
  e.format = TrajectoryFormatName(format);
  e.method = label.empty() ? fs::path(path).stem().string() : label;
  if (e.method.empty()) e.method = e.format;
  switch (format) {
    case TrajectoryFormat::kTum: {
      gnss::Geodetic origin;
      if (TumOrigin(path, &origin)) {
        e.point_note = "vehicle poses in the ENU frame of the file's '# g origin' comment";
      } else if (context.enu_origin) {
        origin = *context.enu_origin;
        e.point_note = "vehicle poses in the ENU frame of the truth's meta.yaml enu_origin";
      } else {
        throw InputError(path + ": a TUM file gives poses in a local ENU frame; expected its origin in a "
                                "'# g origin: lat_deg A lon_deg B h_m C' comment, or a DATASET --truth (meta.yaml "
                                "enu_origin)");
      }
      const gnss::LocalFrame frame(origin);
      const bool antenna = point == TrajectoryPoint::kAntenna;
      for (const TimedPose& p : ReadTumPoses(path)) {
        const Eigen::Vector3d r_g = antenna ? Eigen::Vector3d(p.T_gv.topRightCorner<3, 1>())
                                            : Eigen::Vector3d(p.T_gv.topLeftCorner<3, 3>() * context.r_rv_inv +
                                                              p.T_gv.topRightCorner<3, 1>());
        e.antenna.push_back({p.t_s, frame.EcefFromEnu(r_g)});
      }
      e.point_note += antenna ? "; the translation taken as the antenna (--point antenna)"
                              : "; the antenna at the truth's lever arm";
      break;
    }
    case TrajectoryFormat::kKitti: {
      if (!context.truth_is_kitti)
        throw InputError(path + ": KITTI poses are in the first camera's frame, row by row; expected a KITTI --truth "
                                "(a folder with poses.txt, as gvo export-kitti writes it)");
      if (point != TrajectoryPoint::kDefault)
        throw InputError(path + ": KITTI poses locate the left camera; --point does not apply");
      const std::vector<Eigen::Matrix4d> poses = ReadKittiPoses(path);
      if (poses.size() > context.kitti_times.size())
        throw InputError(path + ": " + std::to_string(poses.size()) + " poses for the truth's " +
                         std::to_string(context.kitti_times.size()) + " frames; expected one pose per frame, in order");
      for (size_t k = 0; k < poses.size(); ++k)
        e.antenna.push_back({context.kitti_times[k], KittiCameraToEcef(poses[k].topRightCorner<3, 1>())});
      e.point_note = "the left camera, row k at the truth's frame k";
      break;
    }
    case TrajectoryFormat::kRtklibPos:
    case TrajectoryFormat::kEcefCsv:
      e.antenna = format == TrajectoryFormat::kRtklibPos ? ReadRtklibPos(path) : ReadAntennaEcefCsv(path);
      if (point == TrajectoryPoint::kVehicle) {
        if (!context.truth_has_vehicle)
          throw InputError(path + ": --point vehicle: the truth has no vehicle origin to compare with; expected a "
                                  "DATASET --truth");
        e.vehicle_point = true;
        e.point_note = "positions of the vehicle origin (--point vehicle), scored against the truth's vehicle origin";
      } else {
        e.point_note = "antenna positions";
      }
      break;
    case TrajectoryFormat::kAuto:
      break;
  }
  if (e.antenna.empty()) throw InputError(path + ": no epochs; expected at least one row");
  return e;
}

}  // namespace gvo::tools
