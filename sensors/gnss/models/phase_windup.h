// Carrier phase wind-up of right-hand circularly polarised antennas (Wu, Wu,
// Hajj, Bertiger and Lichten, "Effects of antenna orientation on GPS carrier
// phase", Manuscripta Geodaetica 18, 1993, pp. 91-98; the form of RTKLIB's
// windupcorr(), src/ppp.c, whose corrected phase is L - phw).
//
// With k the unit vector from the satellite to the receiver, (x', y') the
// satellite antenna's dipole axes and (x, y) the receiver's (x, y, boresight
// right-handed), the effective dipoles are
//   D' = x' - k (k . x') - k x y'        (satellite)
//   D  = x  - k (k . x)  + k x y         (receiver)
// and the wind-up is  dphi = sign(k . (D' x D)) acos(D' . D / |D'| |D|) / 2 pi
// cycles, which the receiver's measured phase carries (phase grows with it).
// Special case (Wu et al.): a receiver antenna with a vertical boresight
// turned about the vertical by theta (counter-clockwise seen from above)
// changes the wind-up of every satellite by -theta / 2 pi.
#pragma once

#include <Eigen/Core>

namespace gvo::gnss {

// The wind-up in cycles, in (-0.5, 0.5]; 0 when a dipole is degenerate.
double PhaseWindupCycles(const Eigen::Vector3d& k_sat_to_rx, const Eigen::Vector3d& x_sat, const Eigen::Vector3d& y_sat,
                         const Eigen::Vector3d& x_rx, const Eigen::Vector3d& y_rx);

// The whole-cycle continuation of a wind-up: windup_cyc + the integer that
// brings it nearest `previous` (RTKLIB: ph + floor(phw - ph + 0.5)).
double ContinueWindup(double windup_cyc, double previous_cyc);

// A satellite antenna frame: z towards the Earth's centre, y along minus the
// orbit normal (r x v), x = y x z. (GPS satellites yaw-steer their y axis
// perpendicular to the Sun instead; the difference changes the satellite's
// term slowly over an arc and is not modelled.)
void NominalSatelliteDipoles(const Eigen::Vector3d& r_sat_ecef, const Eigen::Vector3d& v_sat_ecef, Eigen::Vector3d* x,
                             Eigen::Vector3d* y);

}  // namespace gvo::gnss
