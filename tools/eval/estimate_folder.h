// Estimate folders for `gvo evaluate`: what `gvo estimate --out DIR` wrote
// (DESIGN.md "Estimator outputs").
//
// DIR/antenna_ecef.csv gives the GPS antenna position of every epoch (what the
// evaluation compares), DIR/solution.json the method. When DIR/states.csv (body
// velocities, written by TDCP) lies beside DIR/trajectory.tum, the folder also
// carries the estimator's continuous-time trajectory: its states, ENU frame and
// lever arm, from which the evaluation interpolates with the WNOA posterior
// mean (estimator/graph/wnoa_interpolation.h).
//
// Errors: bad input throws gvo::InputError naming the file, the line and the
// expected form.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/graph/wnoa_interpolation.h"
#include "sensors/gnss/wgs84.h"
#include "tools/eval/timed_point.h"

namespace gvo::tools {

struct SatelliteCount {
  double t_s = 0.0;
  int satellites = 0;
};

// A vehicle pose T_gv (TUM: the vehicle frame in the estimate's ENU frame g).
struct TimedPose {
  double t_s = 0.0;
  Eigen::Matrix4d T_gv = Eigen::Matrix4d::Identity();
  int line = 0;  // line in the file, for messages
};

// A body velocity [nu; omega] of the vehicle in its own frame (m/s, rad/s).
struct TimedVelocity {
  double t_s = 0.0;
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  int line = 0;  // line in the file, for messages
};

// One `gvo estimate` output folder.
struct EstimateFolder {
  std::string dir;
  std::string method;                // solution.json "method"
  std::vector<TimedPoint> antenna;   // antenna_ecef.csv, ECEF, times strictly increasing
  bool has_trajectory_tum = false;   // trajectory.tum present (validated; scored only with states.csv)
  size_t trajectory_tum_poses = 0;
  bool has_satellites = false;       // satellites.csv present
  std::vector<SatelliteCount> satellites;
  // states.csv beside trajectory.tum: the estimator's continuous-time trajectory
  bool has_states = false;
  std::vector<est::WnoaState> states;  // one per antenna epoch, at its time; poses in `frame`
  gnss::LocalFrame frame;              // the estimate's g (solution.json enu_origin)
  Eigen::Vector3d r_rv_inv = Eigen::Vector3d::Zero();  // solution.json lever_arm_r_rv_inv_m
  // VO (method "vo"): no antenna_ecef.csv; `antenna` holds the antenna of each trajectory.tum
  // pose in the VO's own frame (its first vehicle frame, not ENU), with the solution.json
  // lever arm (0 when absent). The evaluation aligns it to the truth (tools/eval/evaluate.h).
  bool local_frame = false;
  // What was read: "folder" (gvo estimate's), or a trajectory file's format
  // (tools/eval/trajectory_file.h), its path (`source`), and what its points are.
  std::string format = "folder";
  std::string source;
  std::string point_note;
  // The positions are the vehicle origin's (a trajectory file read with --point vehicle): they
  // are scored against the truth's vehicle origin, not its antenna.
  bool vehicle_point = false;
};

// Reads DIR/antenna_ecef.csv and DIR/solution.json (required; for method vo,
// DIR/trajectory.tum in place of antenna_ecef.csv), and
// DIR/trajectory.tum, DIR/satellites.csv and DIR/states.csv when present.
// With states.csv, trajectory.tum must be present too, both must have one
// row per antenna_ecef.csv epoch at the same times (within 10 us), solution.json
// must hold enu_origin and lever_arm_r_rv_inv_m, and every pose must put the
// antenna within 1 mm of its antenna_ecef.csv row; otherwise InputError.
EstimateFolder ReadEstimateFolder(const std::string& dir);
// Header "gps_week,tow_s,x_m,y_m,z_m", then one row per epoch ('#' lines skipped).
std::vector<TimedPoint> ReadAntennaEcefCsv(const std::string& path);
// TUM "t tx ty tz qx qy qz qw" rows ('#' lines skipped), times increasing;
// the quaternion (unit within 1e-3) is normalised.
std::vector<TimedPose> ReadTumPoses(const std::string& path);
// The same, t and the translation only.
std::vector<TimedPoint> ReadTumPositions(const std::string& path);
// Header "gps_week,tow_s,satellites", a whole number 0..999 per row.
std::vector<SatelliteCount> ReadSatellitesCsv(const std::string& path);
// Header "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z", then one row
// per epoch: velocities within +-1e4 m/s and rad/s, times increasing.
std::vector<TimedVelocity> ReadStatesCsv(const std::string& path);
// The "method" string of a solution.json.
std::string ReadSolutionMethod(const std::string& path);
// solution.json's "enu_origin" {lat_deg, lon_deg, h_m} and "lever_arm_r_rv_inv_m" [x, y, z].
void ReadSolutionFrame(const std::string& path, gnss::LocalFrame* frame, Eigen::Vector3d* r_rv_inv);

}  // namespace gvo::tools
