// What the GNSS emulator asks of the world: where the antenna is, and whether
// a line of sight is blocked. sim/ implements both from its vehicle and scene;
// tests and the kinematic path use the plain implementations here.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sensors/gnss/gps_time.h"

namespace gvo::gnss {

class AntennaTrajectory {
 public:
  virtual ~AntennaTrajectory() = default;
  // Antenna phase centre in ECEF at true GPS time t.
  virtual Eigen::Vector3d PositionEcef(const GpsTime& t) const = 0;
  virtual Eigen::Vector3d VelocityEcef(const GpsTime& t) const = 0;
  // The antenna frame a in ECEF at time t (columns: its x and y dipole axes
  // and its boresight z, right-handed), for the phase wind-up; false if the
  // trajectory has no attitude.
  virtual bool AttitudeEcef(const GpsTime& t, Eigen::Matrix3d* C_ea) const { return false; }
};

class SkyOcclusion {
 public:
  virtual ~SkyOcclusion() = default;
  // True if the ray from the antenna along the unit ECEF direction u is blocked.
  virtual bool IsBlocked(const GpsTime& t, const Eigen::Vector3d& r_antenna_ecef,
                         const Eigen::Vector3d& u_los_ecef) const = 0;
  // A specular reflection off a wall near the antenna for the line of sight
  // u: true, with the reflected signal's excess path (m), if there is one.
  // The default scene has no walls.
  virtual bool Reflection(const GpsTime& t, const Eigen::Vector3d& r_antenna_ecef, const Eigen::Vector3d& u_los_ecef,
                          double* excess_path_m) const {
    return false;
  }
  // Non-line-of-sight reception: for a line of sight u that IsBlocked, a
  // specular reflection off a wall whose two legs (antenna to wall, wall
  // towards the satellite) are both clear: true, with the reflected path's
  // excess length over the direct ray (m). The default scene has none.
  virtual bool NlosReflection(const GpsTime& t, const Eigen::Vector3d& r_antenna_ecef,
                              const Eigen::Vector3d& u_los_ecef, double* excess_path_m) const {
    return false;
  }
};

// A static antenna (for tests and static scenarios).
class StaticAntenna : public AntennaTrajectory {
 public:
  explicit StaticAntenna(const Eigen::Vector3d& r_ecef) : r_(r_ecef) {}
  Eigen::Vector3d PositionEcef(const GpsTime&) const override { return r_; }
  Eigen::Vector3d VelocityEcef(const GpsTime&) const override { return Eigen::Vector3d::Zero(); }

 private:
  Eigen::Vector3d r_;
};

// Blocks azimuth/elevation sectors of the local sky, like a building on one
// side or the robot's mast. Azimuths from north through east, degrees; a
// sector with az_min > az_max wraps through north.
struct SkySector {
  double az_min_deg = 0.0;
  double az_max_deg = 360.0;
  double el_max_deg = 0.0;  // blocked below this elevation
};

class SectorOcclusion : public SkyOcclusion {
 public:
  explicit SectorOcclusion(std::vector<SkySector> sectors) : sectors_(std::move(sectors)) {}
  bool IsBlocked(const GpsTime& t, const Eigen::Vector3d& r_antenna_ecef,
                 const Eigen::Vector3d& u_los_ecef) const override;
  // The same test on azimuth/elevation in degrees.
  bool IsBlockedAzEl(double az_deg, double el_deg) const;

 private:
  std::vector<SkySector> sectors_;
};

// Blocked if any of several occluders blocks (sky sectors and the MuJoCo scene).
class AnyOcclusion : public SkyOcclusion {
 public:
  explicit AnyOcclusion(std::vector<const SkyOcclusion*> parts) : parts_(std::move(parts)) {}
  bool IsBlocked(const GpsTime& t, const Eigen::Vector3d& r_antenna_ecef,
                 const Eigen::Vector3d& u_los_ecef) const override {
    for (const SkyOcclusion* p : parts_)
      if (p->IsBlocked(t, r_antenna_ecef, u_los_ecef)) return true;
    return false;
  }
  // The shortest excess path among the parts' reflections (the nearest wall).
  bool Reflection(const GpsTime& t, const Eigen::Vector3d& r_antenna_ecef, const Eigen::Vector3d& u_los_ecef,
                  double* excess_path_m) const override {
    bool any = false;
    for (const SkyOcclusion* p : parts_) {
      double d = 0.0;
      if (p->Reflection(t, r_antenna_ecef, u_los_ecef, &d) && (!any || d < *excess_path_m)) {
        *excess_path_m = d;
        any = true;
      }
    }
    return any;
  }
  // The shortest excess path among the parts' NLOS reflections.
  bool NlosReflection(const GpsTime& t, const Eigen::Vector3d& r_antenna_ecef, const Eigen::Vector3d& u_los_ecef,
                      double* excess_path_m) const override {
    bool any = false;
    for (const SkyOcclusion* p : parts_) {
      double d = 0.0;
      if (p->NlosReflection(t, r_antenna_ecef, u_los_ecef, &d) && (!any || d < *excess_path_m)) {
        *excess_path_m = d;
        any = true;
      }
    }
    return any;
  }

 private:
  std::vector<const SkyOcclusion*> parts_;
};

}  // namespace gvo::gnss
