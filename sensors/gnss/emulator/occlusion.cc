#include "sensors/gnss/emulator/occlusion.h"

#include <cmath>

#include "sensors/gnss/wgs84.h"

namespace gvo::gnss {

bool SectorOcclusion::IsBlockedAzEl(double az_deg, double el_deg) const {
  for (const auto& s : sectors_) {
    if (el_deg >= s.el_max_deg) continue;
    const bool inside = s.az_min_deg <= s.az_max_deg
                            ? (az_deg >= s.az_min_deg && az_deg <= s.az_max_deg)
                            : (az_deg >= s.az_min_deg || az_deg <= s.az_max_deg);
    if (inside) return true;
  }
  return false;
}

bool SectorOcclusion::IsBlocked(const GpsTime&, const Eigen::Vector3d& r, const Eigen::Vector3d& u) const {
  const AzEl a = AzimuthElevation(r, r + 1e3 * u);
  return IsBlockedAzEl(RadToDeg(a.az_rad), RadToDeg(a.el_rad));
}

}  // namespace gvo::gnss
