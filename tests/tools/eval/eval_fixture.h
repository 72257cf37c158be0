// The synthetic world of the evaluation tests (evaluate_test, trajectory_file_test): an ENU
// frame, a start time, a lever arm and a DATASET folder of a given truth path.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/scratch.h"
#include "tools/dataset/dataset.h"

namespace gvo::tools::eval_testing {

// The ENU frame at the first truth antenna position, GPS week 2134, tow 223200
// (2020-12-01 14:00 GPST).
constexpr int kWeek = 2134;
constexpr double kTow0 = 223200.0;
const double kT0 = kWeek * gnss::kSecondsPerWeek + kTow0;
const gnss::LocalFrame kFrame(gnss::Geodetic{gnss::DegToRad(43.782), gnss::DegToRad(-79.466), 150.0});
const Eigen::Vector3d kLever(0.6, 0.0, 0.52);  // r_rv_inv

class EvalTest : public gvo::testing::ScratchDirTest {
 protected:
  // A DATASET folder whose truth antenna follows `path` (ENU, s = seconds
  // from kT0) at `rate_hz` for `duration_s`.
  std::string WriteDataset(const std::string& name, const std::function<Eigen::Vector3d(double)>& path,
                           const std::function<double(double)>& yaw, double duration_s, double rate_hz = 4.0) {
    std::vector<TruthSample> truth;
    const int n = static_cast<int>(std::lround(duration_s * rate_hz));
    for (int k = 0; k <= n; ++k) {
      const double s = k / rate_hz;
      const Eigen::Matrix3d C_gv = Eigen::AngleAxisd(yaw(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Matrix3d C_ev = kFrame.C_ge().transpose() * C_gv;
      TruthSample t;
      t.t = gnss::GpsTime(kWeek, kTow0 + s);
      t.r_ve_ine = kFrame.EcefFromEnu(path(s) - C_gv * kLever);
      t.q_ev = Eigen::Quaterniond(C_ev);
      truth.push_back(t);
    }
    Write(name + "/truth.csv", FormatTruthCsv(truth));
    Write(name + "/meta.yaml",
          "scenario:\n  name: \"test\"\nenu_origin:\n  lat_deg: 43.782\n  lon_deg: -79.466\n  h_m: 150\n"
          "lever_arms:\n  r_rv_inv_m: [0.6, 0, 0.52]\n");
    return Path(name);
  }
};

}  // namespace gvo::tools::eval_testing
