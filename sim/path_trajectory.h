// A kinematic vehicle trajectory (kinematic runs, the sky rays of world.kinematic_occlusion,
// and tests): waypoints in the local ENU frame g followed at a set speed,
// with circular fillets at the corners, a trapezoidal speed profile from and
// to rest, and an optional standstill at the start; or a static pose; or a
// file of timed poses.
//
// The vehicle frame v: x forward (along the path tangent), y left, z up.
// Pitch follows the path's slope when waypoints carry heights: each leg keeps
// its grade (rise over horizontal run) and a corner fillet climbs at a
// constant grade from one leg's height to the next. Roll is zero.
//
// Poses file: one pose a row, "t_s,x_m,y_m,z_m,yaw_deg" (commas or blanks);
// blank lines, '#' comments and a header row starting with a letter are
// skipped. Times must increase and span at most 86400 s; the trajectory
// starts at the first row's time. Coordinates are within +-100 km. Between
// rows the position is interpolated linearly and the yaw along the shorter
// way round (170 deg to -170 deg passes through 180 deg). Pitch and roll are zero.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sensors/common/validation.h"
#include "sensors/gnss/emulator/occlusion.h"
#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::sim {

// A stop on a waypoint path (kinematic dynamics): the vehicle brakes to rest
// at waypoint `waypoint` (an interior one; at a filleted corner, the middle of
// its arc) and stands for wait_s before it drives on.
struct PathStop {
  int waypoint = 1;
  double wait_s = 0.0;
};

// Lane keeping on a waypoint path (kinematic dynamics): the vehicle is
// offset to the left of the path by w(s) = sum over components i of
// a sin(2 pi s / L_i + phi_i), s the distance along the path, with
// `components` wavelengths L_i log-spaced over [wavelength_min_m,
// wavelength_max_m] (both ends included), phases uniform from the seed (so
// the spectrum is the same for every seed), and a = rms_m sqrt(2 / components) so
// that the offset's RMS is rms_m. The heading follows the offset path, so
// a straight street is driven with the small, slow yaw changes of a real car
// (UrbanNav's drive turns at a median 1.1 deg/s between consecutive moving
// seconds; a straight waypoint leg turns at 0). Seeded from the scenario. Every corner must be
// filleted (path.turn_radius_m > 0, no leg reversing the one before) with a radius above the
// largest offset, rms_m sqrt(2 components); otherwise the path is refused (InputError).
struct PathWeave {
  double rms_m = 0.0;  // 0: off
  double wavelength_min_m = 30.0;
  double wavelength_max_m = 300.0;
  int components = 4;
  uint64_t seed = 0;
};

struct PathOptions {
  enum class Type { kWaypoints, kStatic, kPosesFile };
  Type type = Type::kWaypoints;
  // waypoints (x east, y north, z up), metres in g
  std::vector<Eigen::Vector3d> waypoints = {{0, 0, 0}, {40, 0, 0}, {40, 30, 0}, {0, 30, 0}, {0, 5, 0}};
  double speed_mps = 1.0;        // cruise speed
  double accel_mps2 = 0.5;       // speed ramp at the start and the end
  double turn_radius_m = 3.0;    // corner fillet radius (reduced on short legs)
  double start_wait_s = 5.0;     // standstill before moving
  double end_wait_s = 5.0;       // standstill after stopping
  double static_duration_s = 300.0;  // for Type::kStatic
  double static_heading_deg = 0.0;   // for Type::kStatic, from east towards north
  std::string poses_file;        // for Type::kPosesFile: t_s,x_m,y_m,z_m,yaw_deg rows
  // A car-like speed profile (waypoints, kinematic dynamics only): stops at
  // waypoints, and on each fillet a speed limit sqrt(max_lateral_accel r).
  // With neither, the trapezoidal profile above (unchanged).
  std::vector<PathStop> stops;
  double max_lateral_accel_mps2 = 0.0;  // 0: no limit
  PathWeave weave;                       // kinematic waypoint paths only
  bool UsesSpeedProfile() const { return !stops.empty() || max_lateral_accel_mps2 > 0.0; }
  // The ranges, each key by its scenario name under path: (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

struct VehiclePose {
  Eigen::Matrix3d C_gv = Eigen::Matrix3d::Identity();  // vehicle to g
  Eigen::Vector3d r_vg_ing = Eigen::Vector3d::Zero();  // vehicle origin in g
};

class PathTrajectory {
 public:
  // Throws InputError on an unusable path (naming the option).
  explicit PathTrajectory(const PathOptions& opt);
  // Time in seconds from the start of the run; clamped to [0, duration].
  VehiclePose PoseAt(double t_s) const;
  Eigen::Vector3d VelocityIng(double t_s) const;
  double duration_s() const { return duration_s_; }
  double path_length_m() const { return length_m_; }
  // Waypoint paths: the point and unit tangent at arc length s (clamped to the path).
  void PointAt(double s, Eigen::Vector3d* p, Eigen::Vector3d* tangent) const;

 private:
  struct Piece {
    bool arc = false;
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();   // line: start and unit direction (3D)
    Eigen::Vector3d dir = Eigen::Vector3d::UnitX();
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // arc: centre, radius, start angle, signed sweep,
    double radius = 0, a0 = 0, sweep = 0, z0 = 0, dz = 0;  // start height and climb
    double length = 0, s0 = 0;
  };
  double ArcLengthAt(double t_s) const;
  // the vehicle's point at arc length s: the path's point offset by the weave
  Eigen::Vector3d WovenPointAt(double s) const;
  struct WeaveComponent {
    double amplitude_m = 0, wavenumber_rad_per_m = 0, phase_rad = 0;
  };
  std::vector<WeaveComponent> weave_;
  void ReadPosesFile();
  std::vector<double> BuildPieces();
  void BuildWeave();
  void BuildSpeedProfile(const std::vector<double>& waypoint_s);
  // the speed profile with stops and curve limits: segments of constant
  // acceleration from (t, s, v) at their start (time from the end of the start wait)
  struct Knot {
    double t = 0, s = 0, v = 0, a = 0;
  };
  std::vector<Knot> knots_;

  PathOptions opt_;
  std::vector<Piece> pieces_;
  std::vector<std::pair<double, Eigen::Vector4d>> timed_;  // poses file: t -> x y z yaw
  double length_m_ = 0, duration_s_ = 0, t_ramp_ = 0, t_cruise_ = 0, v_peak_ = 0;
};

// The antenna of a vehicle on a trajectory, as the GNSS emulator sees it.
class AntennaOnPath : public gnss::AntennaTrajectory {
 public:
  AntennaOnPath(const PathTrajectory* path, const gnss::LocalFrame& frame, const gnss::GpsTime& t0,
                const Eigen::Vector3d& r_rv_inv)
      : path_(path), frame_(frame), t0_(t0), r_rv_inv_(r_rv_inv) {}
  Eigen::Vector3d PositionEcef(const gnss::GpsTime& t) const override;
  Eigen::Vector3d VelocityEcef(const gnss::GpsTime& t) const override;
  // the vehicle frame (x forward, y left, z up) as the antenna frame
  bool AttitudeEcef(const gnss::GpsTime& t, Eigen::Matrix3d* C_ea) const override;

 private:
  Eigen::Vector3d PositionIng(double t_s) const;
  const PathTrajectory* path_;
  gnss::LocalFrame frame_;
  gnss::GpsTime t0_;
  Eigen::Vector3d r_rv_inv_;
};

}  // namespace gvo::sim
