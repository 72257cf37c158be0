// WGS-84 geodesy: geodetic <-> ECEF, the local ENU frame, azimuth/elevation.
//
// Angles are radians unless a name says _deg. Heights are ellipsoidal, metres.
// The ENU frame g at an origin: x east, y north, z up. C_ge (written here as
// RotationEnuFromEcef) maps ECEF vectors into ENU.
#pragma once

#include <Eigen/Core>

namespace gvo::gnss {

struct Geodetic {
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double h_m = 0.0;
};

Eigen::Vector3d GeodeticToEcef(const Geodetic& llh);
// Exact to < 1e-9 m for |h| < 1e6 m (iterative, converges in 3-4 steps).
Geodetic EcefToGeodetic(const Eigen::Vector3d& r_ecef);

// C_ge: rotation from ECEF to local ENU at the geodetic point.
Eigen::Matrix3d RotationEnuFromEcef(const Geodetic& origin);

// A local ENU frame anchored at an origin.
class LocalFrame {
 public:
  LocalFrame() = default;
  explicit LocalFrame(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }
  const Eigen::Vector3d& r_origin_ecef() const { return r0_; }
  const Eigen::Matrix3d& C_ge() const { return C_ge_; }
  Eigen::Vector3d EnuFromEcef(const Eigen::Vector3d& r_ecef) const { return C_ge_ * (r_ecef - r0_); }
  Eigen::Vector3d EcefFromEnu(const Eigen::Vector3d& r_enu) const { return r0_ + C_ge_.transpose() * r_enu; }

 private:
  Geodetic origin_;
  Eigen::Vector3d r0_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C_ge_ = Eigen::Matrix3d::Identity();
};

struct AzEl {
  double az_rad = 0.0;  // from north, clockwise (towards east), in [0, 2 pi)
  double el_rad = 0.0;
};
// Azimuth and elevation of a target seen from a receiver (both ECEF).
AzEl AzimuthElevation(const Eigen::Vector3d& r_rx_ecef, const Eigen::Vector3d& r_target_ecef);
// Azimuth and elevation of a line of sight given in ENU (any length): the one conversion that
// the emulator, SPP and TDCP share.
AzEl AzimuthElevationEnu(const Eigen::Vector3d& los_enu);
// Unit ENU line-of-sight vector of an azimuth/elevation.
Eigen::Vector3d EnuUnitVector(const AzEl& azel);

constexpr double DegToRad(double d) { return d * 3.14159265358979323846 / 180.0; }
constexpr double RadToDeg(double r) { return r * 180.0 / 3.14159265358979323846; }

}  // namespace gvo::gnss
