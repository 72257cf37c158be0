// The DATASET folder on disk (DESIGN.md, "Dataset on disk", a contract).
//
//   gnss/obs.rnx, gnss/nav.rnx   RINEX 3.03
//   truth.csv                    gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw: the vehicle
//                                frame v in ECEF (position of v; q rotates v-frame
//                                vectors into ECEF, i.e. C_ev)
//   meta.yaml                    scenario name and hash, seeds, lever arm, ENU origin,
//                                software version
// A dataset is staged in a sibling folder and renamed into place whole, so a
// failed run leaves either the previous dataset or nothing.
//
// truth.csv rows: a whole week number in [0, 10000], tow in [0, 604800) and
// finite numbers (|coordinate| <= 1e8 m, |q| within 1e-3 of 1); times
// increase strictly. The writer rounds tow to 0.1 ms, carrying into the week.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sensors/common/output_lock.h"
#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::tools {

struct TruthSample {
  gnss::GpsTime t;
  Eigen::Vector3d r_ve_ine = Eigen::Vector3d::Zero();  // vehicle origin in ECEF
  Eigen::Quaterniond q_ev = Eigen::Quaterniond::Identity();
};

std::string FormatTruthCsv(const std::vector<TruthSample>& samples);
// Reads truth.csv; throws InputError naming file and line.
std::vector<TruthSample> ReadTruthCsv(const std::string& path);

// The antenna lever arm r_rv_inv (vehicle frame, m) of a DATASET's meta.yaml
// (lever_arms: r_rv_inv_m: [x, y, z], each within +-100 m). A missing file, key or a bad
// value throws InputError naming the file, line and key.
Eigen::Vector3d ReadMetaLeverArm(const std::string& meta_yaml_path);
// The ENU origin of a DATASET's meta.yaml (enu_origin: lat_deg, lon_deg, h_m): the frame in
// which external estimators give vehicle poses (docs/own_estimator.md). Empty without the key;
// a bad value throws InputError as above.
std::optional<gnss::Geodetic> ReadMetaEnuOrigin(const std::string& meta_yaml_path);

// Stages files under a temporary folder and moves it to `dir` on Commit().
// A trailing '/' in `dir` is ignored. An existing `dir` is replaced only if it
// is an earlier output of the same kind (empty, or holding one of `markers`:
// meta.yaml or truth.csv for a dataset, solution.json for an estimate);
// anything else throws InputError up front, so a mistyped --out never deletes
// a folder.
// Destroying the object without Commit() removes the staging folder.
class DatasetStaging {
 public:
  explicit DatasetStaging(const std::string& dir,
                          const std::vector<std::string>& markers = {"meta.yaml", "truth.csv"});
  ~DatasetStaging();
  DatasetStaging(const DatasetStaging&) = delete;
  DatasetStaging& operator=(const DatasetStaging&) = delete;
  // Path of a file inside the staging folder (parents are created).
  std::string PathOf(const std::string& relative);
  void Commit();

 private:
  std::unique_ptr<OutputLock> lock_;  // one process at a time on dir (sensors/common/output_lock.h)
  std::string dir_, tmp_;
  bool committed_ = false;
};

}  // namespace gvo::tools
