#include "sensors/gnss/wgs84.h"

#include <cmath>

#include "sensors/gnss/constants.h"

namespace gvo::gnss {

Eigen::Vector3d GeodeticToEcef(const Geodetic& g) {
  const double sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad);
  const double n = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sl * sl);
  return {(n + g.h_m) * cl * std::cos(g.lon_rad), (n + g.h_m) * cl * std::sin(g.lon_rad),
          (n * (1.0 - kWgs84E2) + g.h_m) * sl};
}

Geodetic EcefToGeodetic(const Eigen::Vector3d& r) {
  Geodetic g;
  const double p = std::hypot(r.x(), r.y());
  g.lon_rad = (p > 0.0) ? std::atan2(r.y(), r.x()) : 0.0;
  // iterate on z + N e^2 sin(lat) (fixed point; contraction factor ~ e^2)
  double z = r.z(), zk = 0.0, n = kWgs84A_m, sl = 0.0;
  for (int i = 0; i < 20 && std::fabs(z - zk) >= 1e-10; ++i) {
    zk = z;
    sl = z / std::sqrt(p * p + z * z);
    n = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sl * sl);
    z = r.z() + n * kWgs84E2 * sl;
  }
  g.lat_rad = (p > 1e-12) ? std::atan(z / p) : (r.z() >= 0.0 ? M_PI / 2 : -M_PI / 2);
  g.h_m = std::sqrt(p * p + z * z) - n;
  return g;
}

Eigen::Matrix3d RotationEnuFromEcef(const Geodetic& o) {
  const double sl = std::sin(o.lat_rad), cl = std::cos(o.lat_rad);
  const double so = std::sin(o.lon_rad), co = std::cos(o.lon_rad);
  Eigen::Matrix3d C;
  C << -so, co, 0.0, -sl * co, -sl * so, cl, cl * co, cl * so, sl;
  return C;
}

LocalFrame::LocalFrame(const Geodetic& origin)
    : origin_(origin), r0_(GeodeticToEcef(origin)), C_ge_(RotationEnuFromEcef(origin)) {}

AzEl AzimuthElevation(const Eigen::Vector3d& r_rx, const Eigen::Vector3d& r_target) {
  const Geodetic g = EcefToGeodetic(r_rx);
  return AzimuthElevationEnu(RotationEnuFromEcef(g) * (r_target - r_rx));
}

AzEl AzimuthElevationEnu(const Eigen::Vector3d& e) {
  AzEl out;
  out.az_rad = std::atan2(e.x(), e.y());
  if (out.az_rad < 0.0) out.az_rad += 2.0 * M_PI;
  out.el_rad = std::atan2(e.z(), std::hypot(e.x(), e.y()));
  return out;
}

Eigen::Vector3d EnuUnitVector(const AzEl& a) {
  const double ce = std::cos(a.el_rad);
  return {ce * std::sin(a.az_rad), ce * std::cos(a.az_rad), std::sin(a.el_rad)};
}

}  // namespace gvo::gnss
