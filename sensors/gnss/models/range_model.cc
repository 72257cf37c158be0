#include "sensors/gnss/models/range_model.h"

#include <cmath>

#include "sensors/gnss/constants.h"

namespace gvo::gnss {

Eigen::Vector3d RotateEarth(const Eigen::Vector3d& r, double tau_s) {
  const double th = kOmegaEarth_radps * tau_s;
  const double c = std::cos(th), s = std::sin(th);
  return {c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z()};
}

GpsTime TransmitTimeFromPseudorange(const KeplerEphemeris& eph, const GpsTime& t_rx, double pseudorange_m) {
  const GpsTime t = t_rx - pseudorange_m / kSpeedOfLight_mps;
  return t - SatelliteClockOffset(eph, t);
}

SatState AtReception(const SatState& at_tx, const Eigen::Vector3d& r_rx) {
  const double tau = (at_tx.r_ecef_m - r_rx).norm() / kSpeedOfLight_mps;
  SatState s = at_tx;
  s.r_ecef_m = RotateEarth(at_tx.r_ecef_m, tau);
  s.v_ecef_mps = RotateEarth(at_tx.v_ecef_mps, tau);
  return s;
}

double RangeChange(const Eigen::Vector3d& d_a, const Eigen::Vector3d& d_b, const Eigen::Vector3d& ds,
                   const Eigen::Vector3d& dp) {
  return (ds - dp).dot(d_a + d_b) / (d_a.norm() + d_b.norm());
}

double RangeSolution::RangeRate(const Eigen::Vector3d& v_rx) const {
  // rho = |R(tau) r_s(t - tau) - r_r(t)| with tau = rho / c. Differentiating,
  // rho_dot = A - C + tau_dot (B - A) with A = u.(R v_s), C = u.v_r and
  // B = u.dR/dtau r_s = omega (u_x y' - u_y x') (r' the rotated position), so
  // rho_dot = (A - C) / (1 + (A - B) / c).
  const double a = u_rx_to_sat.dot(sat.v_ecef_mps);
  const double b = kOmegaEarth_radps * (u_rx_to_sat.x() * sat.r_ecef_m.y() - u_rx_to_sat.y() * sat.r_ecef_m.x());
  return (a - u_rx_to_sat.dot(v_rx)) / (1.0 + (a - b) / kSpeedOfLight_mps);
}

RangeSolution SolveRange(const SatStateFn& sat_at, const Eigen::Vector3d& r_rx, const GpsTime& t_rx) {
  RangeSolution out;
  double tau = 0.075;
  for (int it = 0; it < 10; ++it) {
    const GpsTime t_tx = t_rx - tau;
    SatState s = sat_at(t_tx);
    const Eigen::Vector3d r_s = RotateEarth(s.r_ecef_m, tau);
    const double range = (r_s - r_rx).norm();
    const double tau_new = range / kSpeedOfLight_mps;
    out.range_m = range;
    out.t_tx = t_tx;
    out.sat = s;
    out.sat.r_ecef_m = r_s;
    // velocity in the rotating frame of t_rx (the rotation of the velocity vector only)
    out.sat.v_ecef_mps = RotateEarth(s.v_ecef_mps, tau);
    out.u_rx_to_sat = (r_s - r_rx) / range;
    const bool done = std::fabs(tau_new - tau) < 1e-12;
    tau = tau_new;
    if (done) break;
  }
  return out;
}

RangeSolution SolveRange(const KeplerEphemeris& eph, const Eigen::Vector3d& r_rx, const GpsTime& t_rx) {
  return SolveRange([&eph](const GpsTime& t) { return EvaluateEphemeris(eph, t); }, r_rx, t_rx);
}

}  // namespace gvo::gnss
