// Trajectory files of other estimators for `gvo evaluate --estimate FILE` (docs/own_estimator.md):
// one file, in one of four formats, read into the EstimateFolder that the evaluation scores.
//
//   tum         "t tx ty tz qx qy qz qw" rows: the VEHICLE frame v in a local ENU frame g, t in GPS
//               seconds since 1980-01-06. g is the one its "# g origin: lat_deg .. lon_deg .. h_m .."
//               comment names (gvo estimate writes it), else the truth DATASET's meta.yaml
//               enu_origin. The antenna is T_gv r_rv_inv with the truth's lever arm.
//   kitti       12 numbers a row (row-major 3x4 T_c0_ck, KITTI odometry poses): the left camera
//               in the first pair's camera frame, row k at the KITTI truth's frame k (tools/eval/
//               truth.h), camera to camera.
//   rtklib_pos  RTKLIB's solution file (.pos): '%' header lines, then one epoch a row, time as
//               "week tow" or "yyyy/mm/dd hh:mm:ss.sss" in GPST or UTC, the position as latitude,
//               longitude (degrees, or d m s) and ellipsoidal height, or as ECEF x y z. ANTENNA
//               positions. Relative (e/n/u-baseline) and geodetic-height solutions are refused.
//   ecef_csv    "gps_week,tow_s,x_m,y_m,z_m" (antenna_ecef.csv of gvo estimate): ANTENNA positions.
//
// `point` says what a position file locates: the antenna (the default for rtklib_pos and
// ecef_csv) or the vehicle origin, which is then scored against the truth's vehicle origin. For
// tum, `antenna` takes the poses' translation as the antenna (no lever arm).
//
// None of these carries a continuous-time trajectory: the evaluation interpolates linearly and
// its report says so. Errors: bad input throws gvo::InputError naming the file, the line and the
// expected form.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sensors/gnss/wgs84.h"
#include "tools/eval/estimate_folder.h"
#include "tools/eval/timed_point.h"
#include "tools/eval/truth.h"

namespace gvo::tools {

enum class TrajectoryFormat { kAuto, kTum, kKitti, kRtklibPos, kEcefCsv };
enum class TrajectoryPoint { kDefault, kVehicle, kAntenna };

const char* TrajectoryFormatName(TrajectoryFormat f);  // "auto", "tum", "kitti", "rtklib_pos", "ecef_csv"
// The CLI's --format and --point values; InputError naming `option` and the choices otherwise.
TrajectoryFormat ParseTrajectoryFormat(const std::string& text, const std::string& option);
TrajectoryPoint ParseTrajectoryPoint(const std::string& text, const std::string& option);

// The format of a file from its content: the antenna_ecef.csv header, RTKLIB's '%' header with
// its column line, or the first data row's count of numbers (8: tum, 12: kitti). Throws
// InputError when the content fits none, naming what was seen and asking for --format.
TrajectoryFormat DetectTrajectoryFormat(const std::string& path);

// An RTKLIB .pos file: the antenna positions in ECEF, times in GPS seconds, strictly increasing.
std::vector<TimedPoint> ReadRtklibPos(const std::string& path);

// What the file needs from the truth and the command line.
struct TrajectoryContext {
  std::optional<gnss::Geodetic> enu_origin;  // a DATASET truth's meta.yaml enu_origin
  Eigen::Vector3d r_rv_inv = Eigen::Vector3d::Zero();  // the truth's lever arm
  bool truth_has_vehicle = false;             // a DATASET truth (vehicle origin known)
  bool truth_is_kitti = false;                // a KITTI truth (camera poses)
  std::vector<double> kitti_times;            // its frames' times
};
// The context of a truth (tools/eval/truth.h).
TrajectoryContext ContextOfTruth(const Truth& truth);

// Reads one trajectory file into an estimate for Evaluate(). `label` (default: the file's stem)
// becomes the method name. Throws InputError for a bad file, a format that needs what the
// context lacks (a tum file without an origin, a kitti file without a KITTI truth), or a point
// the format cannot give.
EstimateFolder ReadTrajectoryFile(const std::string& path, TrajectoryFormat format, TrajectoryPoint point,
                                  const TrajectoryContext& context, const std::string& label = "");

}  // namespace gvo::tools
