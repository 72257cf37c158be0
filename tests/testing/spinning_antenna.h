// A static antenna on the UTIAS campus spinning about its vertical boresight at
// omega (rad/s, counter-clockwise seen from above): a trajectory with an attitude
// for the tests of what turns with the vehicle (phase wind-up, scatterers on the
// vehicle).
#pragma once

#include <Eigen/Geometry>

#include "sensors/gnss/emulator/occlusion.h"
#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::testing {

class SpinningAntenna : public gnss::AntennaTrajectory {
 public:
  SpinningAntenna(const gnss::GpsTime& t0, double omega)
      : frame_({gnss::DegToRad(43.782), gnss::DegToRad(-79.466), 150.0}), t0_(t0), w_(omega) {}
  Eigen::Vector3d PositionEcef(const gnss::GpsTime&) const override {
    return frame_.EcefFromEnu(Eigen::Vector3d::Zero());
  }
  Eigen::Vector3d VelocityEcef(const gnss::GpsTime&) const override { return Eigen::Vector3d::Zero(); }
  bool AttitudeEcef(const gnss::GpsTime& t, Eigen::Matrix3d* C) const override {
    *C = frame_.C_ge().transpose() * Eigen::AngleAxisd(w_ * (t - t0_), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return true;
  }

 private:
  gnss::LocalFrame frame_;
  gnss::GpsTime t0_;
  double w_;
};

}  // namespace gvo::testing
