// Ground truths for `gvo evaluate`: the GPS antenna position over time.
//
// Four forms, detected by LoadTruth():
//   - a DATASET folder (or its truth.csv): the vehicle pose, and the antenna at
//     r_ve_ine + C_ev r_rv_inv with the lever arm of meta.yaml;
//   - UrbanNav ground truth rows "gps_week,tow_s,lat_deg,lon_deg,h_m" (no
//     header); the point is taken as the antenna (the lever arm is unknown),
//     unless ApplyAlongTrackLeverArm puts the antenna at a given offset;
//   - a static point, one line "lat_deg lon_deg h_m" (MatRTKLIB
//     rover_position.txt), valid at all times;
//   - a KITTI folder (poses.txt, times.txt or frames at 10 Hz; what `gvo export-kitti`
//     writes, or a KITTI odometry sequence) or its poses.txt: the left camera T_c0_ck, for
//     KITTI poses estimates. The camera frame c0 is placed at a fixed point on the Earth
//     (KittiCameraToEcef), so every metric applies; "antenna" is then the camera.
//
// Errors: bad input throws gvo::InputError naming the file, the line and the
// expected form.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sensors/gnss/wgs84.h"
#include "tools/eval/timed_point.h"

namespace gvo::tools {

enum class TruthFormat {
  kDataset,      // DATASET/truth.csv (vehicle pose, q = C_ev) + meta.yaml lever arm
  kUrbanNav,     // "week,tow,lat_deg,lon_deg,h_m" rows, no header (UrbanNav groundTruth_*.csv)
  kStaticPoint,  // one line "lat_deg lon_deg h_m" (MatRTKLIB rover_position.txt)
  kKitti,        // KITTI poses.txt (+ times.txt): the left camera in the first camera's frame
};
const char* TruthFormatName(TruthFormat f);  // "dataset", "urbannav", "static_point", "kitti"

struct Truth {
  TruthFormat format = TruthFormat::kDataset;
  std::string path;                 // as given
  std::vector<TimedPoint> antenna;  // ECEF antenna; kStaticPoint: one point, t_s = 0
  std::vector<TimedPoint> vehicle;  // kDataset: the vehicle origin in ECEF, at the antenna's times
  Eigen::Vector3d r_rv_inv = Eigen::Vector3d::Zero();  // kDataset, or along_track: lever arm used
  bool along_track = false;         // kUrbanNav with ApplyAlongTrackLeverArm
  bool has_enu_origin = false;      // kDataset: meta.yaml's enu_origin
  gnss::Geodetic enu_origin;
  std::string note;                 // e.g. "lever arm unknown: truth point taken as the antenna"
  bool is_static() const { return format == TruthFormat::kStaticPoint; }
};

// Detects the format: a folder with truth.csv (or a file with the truth.csv header) is a
// DATASET, a folder with poses.txt and no truth.csv or a file of 12 numbers a row is KITTI; a
// file whose first line has commas is UrbanNav; a single line of three numbers is a static
// point. Anything else throws InputError.
Truth LoadTruth(const std::string& path);
std::vector<TimedPoint> ReadUrbanNavTruth(const std::string& path);
gnss::Geodetic ReadStaticPointTruth(const std::string& path);
// A point of a KITTI camera frame c0 (x right, y down, z forward) in ECEF: c0 placed at a fixed
// point (latitude 49.011, longitude 8.4236, 110 m: Karlsruhe) with x east, z north and -y up.
// A KITTI truth and a KITTI estimate both go through it, so their difference is kept.
Eigen::Vector3d KittiCameraToEcef(const Eigen::Vector3d& p_c0);
// The times of KITTI poses.txt at `poses_path`: times.txt beside it, else 10 Hz from 0.
// *note says which.
std::vector<double> KittiPoseTimes(const std::string& poses_path, size_t n_poses, std::string* note);

// The CLI's `--lever-arm X,Y,Z` (metres, each within +-10). Throws InputError naming the option.
Eigen::Vector3d ParseLeverArmArg(const std::string& text);

// The antenna of a truth that gives only a reference point's track (UrbanNav): a vehicle frame
// level with the local ENU (pitch and roll zero), x along the horizontal track (the central
// difference of the neighbouring samples), y left, z up, and the antenna at r_rv_inv in it.
// While the track moves slower than min_speed_mps the last heading is held (before the first
// motion: the first heading). A track that never moves keeps x east.
// Caveats: a reversing vehicle turns the heading by half a turn (and the arm with it), and the
// central difference across a gap in the truth takes the chord's heading.
std::vector<TimedPoint> AntennaAlongTrack(const std::vector<TimedPoint>& reference, const Eigen::Vector3d& r_rv_inv,
                                          double min_speed_mps = 0.5);
// An UrbanNav truth's antenna at r_rv_inv from its point (AntennaAlongTrack), with r_rv_inv,
// along_track and the note set. Throws InputError for any other format: `option` names the
// command line option for the message.
void ApplyAlongTrackLeverArm(Truth* truth, const Eigen::Vector3d& r_rv_inv, const std::string& option);

}  // namespace gvo::tools
