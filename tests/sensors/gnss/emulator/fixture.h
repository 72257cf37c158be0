// What the emulator's stage tests share: an antenna driving east from the UTIAS campus, a
// fixture with an hour of the default constellation's broadcast, and the option sets and arc
// statistics that several stages' tests use.
#pragma once

#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/default_constellation.h"

namespace gvo::gnss {

// An antenna driving east at speed_mps from the UTIAS campus.
class MovingAntenna : public AntennaTrajectory {
 public:
  MovingAntenna(const GpsTime& t0, double speed_mps)
      : frame_({DegToRad(43.782), DegToRad(-79.466), 150.0}), t0_(t0), v_(speed_mps) {}
  Eigen::Vector3d PositionEcef(const GpsTime& t) const override {
    return frame_.EcefFromEnu(Eigen::Vector3d(v_ * (t - t0_), 0.0, 0.0));
  }
  Eigen::Vector3d VelocityEcef(const GpsTime&) const override {
    return frame_.C_ge().transpose() * Eigen::Vector3d(v_, 0.0, 0.0);
  }
  const LocalFrame& frame() const { return frame_; }

 private:
  LocalFrame frame_;
  GpsTime t0_;
  double v_;
};

class EmulatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    t0_ = GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
    nav_ = gvo::testing::DefaultBroadcast(t0_, t0_ + 3600.0);
  }
  // duration_s of the antenna driving east at 1 m/s
  EmulatorOutput Run(const EmulatorOptions& o, double duration_s = 120.0, const SkyOcclusion* occ = nullptr) {
    const MovingAntenna ant(t0_, 1.0);
    return Emulate(o, nav_, ant, occ, t0_, t0_ + duration_s);
  }
  GpsTime t0_;
  NavData nav_;
};

inline const SignalObs& L1(const SatObs& s) { return s.signals.at(0); }

// An exact receiver with the multipath switch on but no ground ray and no code multipath
// process: only the rays a test adds (a wall's, the vehicle's scatterers).
inline EmulatorOptions OnlyAddedRays() {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.multipath.enabled = true;
  o.mp_code_sigma_m = 0.0;
  o.mp_phase_alpha = 0.0;
  return o;
}

// An exact receiver with only the tracking model on, at a constant C/N0.
inline EmulatorOptions ExactTracking(double cn0_dbhz) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.cn0_zenith_dbhz = o.cn0_horizon_dbhz = cn0_dbhz;
  o.elevation_mask_deg = 5.0;
  o.tracking.enabled = true;
  o.tracking.lock_loss_max_hz = 0.0;
  return o;
}

// Phase arcs: runs of valid phases of one satellite, started by LLI bit 0,
// ended by a missing phase while the code is still there (arcs cut by the
// satellite leaving or by the end of the run are not counted).
inline std::vector<int> ClosedArcs(const EmulatorOutput& out) {
  std::map<SatId, int> open;
  std::vector<int> arcs;
  for (const auto& ep : out.obs.epochs) {
    std::map<SatId, int> next;
    for (const auto& so : ep.sats) {
      const SignalObs& s = L1(so);
      auto it = open.find(so.sat);
      const bool valid = std::isfinite(s.phase_cyc);
      if (!valid) {
        if (it != open.end() && it->second > 0) arcs.push_back(it->second);
        next[so.sat] = 0;
        continue;
      }
      if (s.phase_lli & kLliSlip) {
        if (it != open.end() && it->second > 0) arcs.push_back(it->second);
        next[so.sat] = 1;
      } else {
        next[so.sat] = it != open.end() && it->second > 0 ? it->second + 1 : -1000000;  // no start seen
      }
    }
    open = next;
  }
  std::vector<int> closed;
  for (int a : arcs)
    if (a > 0) closed.push_back(a);
  return closed;
}

inline double Mean(const std::vector<int>& v) {
  double s = 0;
  for (int x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

}  // namespace gvo::gnss
