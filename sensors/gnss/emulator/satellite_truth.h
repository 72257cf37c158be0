// Stage "satellite truth" of the emulator (emulator.h): the true orbit and clock of a satellite
// at its transmit time, and the line of sight the later stages differentiate along.
//
// The true state is the broadcast set the receiver decodes (the nearest toe), or with
// OrbitTruth::kBlend a blend of the sets around the transmit time, plus the orbit residuals
// (radial, along-track, cross-track) and the clock residual. The residuals vary over hours, so
// they are evaluated once per epoch, at the approximate transmit time t - 75 ms, and added to
// every state of the light-time iteration (SolveRange, range_model.h). With the orbit model off
// (orbit Factor() 0) the blend is off too: an exact receiver keeps the broadcast orbit.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/emulator/epoch.h"
#include "sensors/gnss/emulator/error_process.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::gnss::emulator {

// One satellite's truth: its broadcast sets and residual processes (seeded by channels.h).
struct SatelliteTruthState {
  std::vector<const KeplerEphemeris*> ephs;        // the satellite's sets, in navigation-file order
  std::vector<const KeplerEphemeris*> blend_sets;  // OrbitTruth::kBlend: by toe, distinct toes
  SmoothProcess orbit_r, orbit_a, orbit_c;         // orbit residuals, radial / along / cross, m
  SmoothProcess clock;                             // satellite clock residual, m
};

// The options of the stage, read once.
struct TruthSettings {
  explicit TruthSettings(const EmulatorOptions& opt);
  double orbit_factor = 0.0;  // EmulatorOptions::orbit.Factor()
  double clock_factor = 0.0;  // EmulatorOptions::satellite_clock.Factor()
  bool blend = false;         // OrbitTruth::kBlend with the orbit model on
  double mask_rad = 0.0;      // the elevation mask
  double sin_rough_mask = 0.0;  // sin(mask_rad - 0.02): the quick test before the light-time solution
};

// A satellite solved at one epoch.
struct SatelliteSolution {
  const KeplerEphemeris* eph = nullptr;  // the set the receiver decodes
  RangeSolution rs;                      // the true range, transmit time and state
  AzEl azel;                             // of the line of sight
  Eigen::Vector3d dr_orbit = Eigen::Vector3d::Zero();  // the orbit residual, ECEF, m
  double range_err_orbit = 0.0;          // true minus broadcast range along the line of sight, m
  double clock_err_m = 0.0;              // true minus broadcast satellite clock, m
};

// The age limit of a broadcast set: 2 h (+1 s) for GPS, 3 h for Galileo.
double MaxEphemerisAge_s(System sys);

// The set of `ephs` nearest t within MaxEphemerisAge_s (the first of equals), or null.
const KeplerEphemeris* SelectEph(System sys, const std::vector<const KeplerEphemeris*>& ephs, const GpsTime& t);

// Solves the true range from the antenna at ep.r_rx, received at ep.t. False when the
// satellite has no valid set or is below the mask (then *sol is partly written).
bool SolveTrueRange(System sys, const SatelliteTruthState& st, const TruthSettings& s, const ReceiverEpoch& ep,
                    SatelliteSolution* sol);

// Sets sol->range_err_orbit and adds to sol->clock_err_m what the receiver's broadcast set does
// not know: the orbit residual along the line of sight and, with the blend, the blend's
// difference from the decoded set. Only for the satellites that are tracked (it costs two
// more orbit evaluations with the blend).
void AddBroadcastErrors(System sys, const SatelliteTruthState& st, const TruthSettings& s, const GpsTime& t,
                        SatelliteSolution* sol);

// The line of sight and its rates, for the rates of the atmosphere, the multipath and the
// NLOS path.
struct LineOfSight {
  Eigen::Vector3d u = Eigen::Vector3d::UnitZ();       // unit vector to the satellite, ECEF
  Eigen::Vector3d u_next = Eigen::Vector3d::UnitZ();  // the same kRateStep_s on
  double el_dot = 0.0, az_dot = 0.0;                  // elevation and azimuth rates, rad/s
};
LineOfSight LineOfSightRates(const RangeSolution& rs, const Eigen::Vector3d& v_rx, const LocalFrame& local,
                             double el_rad);

}  // namespace gvo::gnss::emulator
