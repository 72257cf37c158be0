#include "sensors/gnss/models/phase_windup.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace gvo::gnss {

double PhaseWindupCycles(const Eigen::Vector3d& k, const Eigen::Vector3d& xs, const Eigen::Vector3d& ys,
                         const Eigen::Vector3d& xr, const Eigen::Vector3d& yr) {
  const Eigen::Vector3d ds = xs - k * k.dot(xs) - k.cross(ys);
  const Eigen::Vector3d dr = xr - k * k.dot(xr) + k.cross(yr);
  const double ns = ds.norm(), nr = dr.norm();
  if (ns < 1e-12 || nr < 1e-12) return 0.0;
  const double cosp = std::clamp(ds.dot(dr) / (ns * nr), -1.0, 1.0);
  double ph = std::acos(cosp) / (2.0 * M_PI);
  if (k.dot(ds.cross(dr)) < 0.0) ph = -ph;
  return ph;
}

double ContinueWindup(double windup_cyc, double previous_cyc) {
  return windup_cyc + std::floor(previous_cyc - windup_cyc + 0.5);
}

void NominalSatelliteDipoles(const Eigen::Vector3d& r, const Eigen::Vector3d& v, Eigen::Vector3d* x,
                             Eigen::Vector3d* y) {
  const Eigen::Vector3d z = -r.normalized();
  *y = -r.cross(v).normalized();
  *x = y->cross(z);
}

}  // namespace gvo::gnss
