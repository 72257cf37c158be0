// Geometric range between a satellite and a receiver, solved for the signal's
// light time, with the Earth's rotation during transit (Sagnac).
//
// The receiver position is given in ECEF at the true reception time t_rx. The
// satellite position comes from a callback at the transmit time t_tx, in the
// ECEF frame of t_tx; it is rotated into the ECEF frame of t_rx by the angle
// omega_e * (t_rx - t_tx). The emulator passes its "true" orbit, the
// estimators the broadcast ephemeris: the same code computes both.
#pragma once

#include <functional>

#include <Eigen/Core>

#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/gps_time.h"

namespace gvo::gnss {

using SatStateFn = std::function<SatState(const GpsTime& t_tx)>;

struct RangeSolution {
  double range_m = 0.0;              // |r_sat(t_tx) rotated - r_rx(t_rx)|
  GpsTime t_tx;                      // true transmit time
  SatState sat;                      // at t_tx, rotated into ECEF of t_rx
  Eigen::Vector3d u_rx_to_sat = Eigen::Vector3d::UnitZ();  // unit line of sight
  // d(range)/dt for a receiver moving at v_rx, including d(t_tx)/dt.
  double RangeRate(const Eigen::Vector3d& v_rx_ecef_mps) const;
};

// A vector of the ECEF frame at t_tx, expressed in the ECEF frame tau_s later
// (the Earth's rotation during a signal's transit).
Eigen::Vector3d RotateEarth(const Eigen::Vector3d& r, double tau_s);

// The transmit time of a signal from its pseudorange, with no receiver clock needed:
// t_rx - P/c - dts, the satellite clock taken at t_rx - P/c (its change over the difference
// is below a nanosecond).
GpsTime TransmitTimeFromPseudorange(const KeplerEphemeris& eph, const GpsTime& t_rx, double pseudorange_m);

// A satellite state at its transmit time, turned into the ECEF frame of reception at a
// receiver: position and velocity rotated by the Earth's rotation over the light time
// |r_sat - r_rx| / c (the light time from the position itself, which a receiver position
// within kilometres makes exact to well under a millimetre).
SatState AtReception(const SatState& at_tx, const Eigen::Vector3d& r_rx_ecef_m);

// The change of a range between two epochs, |s_b - p_b| - |s_a - p_a|, from d_a = s_a - p_a,
// d_b = s_b - p_b and the small differences ds = s_b - s_a, dp = p_b - p_a:
// (|d_b|^2 - |d_a|^2) / (|d_b| + |d_a|) = (ds - dp).(d_a + d_b) / (|d_a| + |d_b|), without the
// cancellation of two 2e7 m ranges (the time-differenced phase's geometry).
double RangeChange(const Eigen::Vector3d& d_a, const Eigen::Vector3d& d_b, const Eigen::Vector3d& ds,
                   const Eigen::Vector3d& dp);

// Iterates the light-time equation to 1e-12 s (3 iterations from a 0.075 s start).
RangeSolution SolveRange(const SatStateFn& sat_at, const Eigen::Vector3d& r_rx_ecef_m,
                         const GpsTime& t_rx);

// The same with a broadcast ephemeris.
RangeSolution SolveRange(const KeplerEphemeris& eph, const Eigen::Vector3d& r_rx_ecef_m,
                         const GpsTime& t_rx);

}  // namespace gvo::gnss
