// Single point positioning (SPP) from L1/E1 pseudoranges, and the receiver
// velocity from Doppler: the two baselines of the paper, and the source of
// the coarse position, clock and geometry that TDCP starts from.
//
// SPP: iterated weighted least squares for the antenna position and one
// receiver clock per constellation, with the broadcast ephemeris at the
// transmit time t_rx - P/c - dts, the Earth's rotation during transit,
// Klobuchar, UNB3m + Niell, elevation-dependent weights
// (sigma^2 = a^2 + b^2 / sin^2 el) and outlier rejection: while the
// normalised residuals fail a chi-square test at 99.9 %, the satellite with
// the largest normalised residual is removed; if they still fail with no
// redundancy left, the epoch has no solution (like RTKLIB's validation).
//
// Velocity: weighted least squares of the Doppler range rates for the
// antenna velocity and one clock drift (one oscillator drives every
// constellation), with the same geometry and outlier rejection.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/gnss/observables.h"
#include "sensors/common/validation.h"
#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::est {

struct SppOptions {
  double elevation_mask_deg = 10.0;   // satellites below are not used
  bool ionosphere = true;             // apply broadcast Klobuchar
  bool troposphere = true;            // apply UNB3m + Niell
  double sigma_a_m = 0.5;             // code sigma: a^2 + b^2 / sin^2(el)
  double sigma_b_m = 0.5;
  double doppler_sigma_mps = 0.1;     // range-rate sigma from Doppler
  double outlier_probability = 0.999; // chi-square acceptance of the residuals
  int max_iterations = 20;
  double max_pdop = 30.0;             // solutions with a worse PDOP are invalid
  // Doppler weights: below this C/N0 a range rate's sigma grows as 10^((ref - C/N0)/20)
  // (0 = elevation weighting only)
  double cn0_ref_dbhz = 40.0;
  // The ranges, each key by name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

// A satellite's geometry at one epoch as seen from an estimated position.
struct SatGeometry {
  gnss::SatId sat;
  const gnss::KeplerEphemeris* eph = nullptr;
  gnss::SatState sat_state;           // at transmit time, rotated into ECEF of reception
  gnss::SatState at_tx;               // at transmit time, in ECEF of transmission (not rotated)
  gnss::GpsTime t_tx;
  double range_m = 0.0;
  Eigen::Vector3d u_rx_to_sat = Eigen::Vector3d::Zero();
  gnss::AzEl azel;
  double iono_m = 0.0, tropo_m = 0.0; // model delays (code)
  bool used = false;                  // in the position solution
  double residual_m = 0.0;            // code residual after the solve
};

struct SppSolution {
  gnss::GpsTime t_rx;                 // receiver tag
  bool valid = false;
  Eigen::Vector3d r_ecef_m = Eigen::Vector3d::Zero();
  std::map<gnss::System, double> clock_m;  // c * receiver clock bias per constellation with a used satellite
  double pdop = 0.0;
  double residual_rms_m = 0.0;
  int used = 0;
  std::vector<SatGeometry> sats;      // every satellite with an ephemeris and a pseudorange
  // velocity (valid_velocity when at least 4 Dopplers passed)
  bool valid_velocity = false;
  Eigen::Vector3d v_ecef_mps = Eigen::Vector3d::Zero();
  double clock_drift_mps = 0.0;       // c * receiver clock drift
  int velocity_used = 0;              // Dopplers in the velocity solution
  // the velocity's cofactor matrix (its covariance per unit variance of a zenith range rate
  // above cn0_ref_dbhz): the ECEF block of (H^T W H)^-1 with the solution's weights
  // sin^2(el) / f_cn0^2; it grows with a poor geometry and weak signals
  Eigen::Matrix3d velocity_cofactor_ecef = Eigen::Matrix3d::Identity();
  // the true reception time according to the estimated clock of the first system
  gnss::GpsTime ReceptionTime() const;
};

// Solves one epoch. r_guess (may be null) seeds the iteration.
SppSolution SolveSpp(const EpochMeasurements& m, const gnss::NavData& nav, const SppOptions& opt,
                     const Eigen::Vector3d* r_guess);

// Adds the Doppler velocity to a valid SPP solution, from every satellite above the mask.
void SolveVelocity(const EpochMeasurements& m, const SppOptions& opt, SppSolution* sol);
// The Doppler velocity at a given antenna position, for an epoch without a position fix (too
// few or inconsistent pseudoranges). A predicted position serves: each 100 m of position error
// turns the lines of sight by 5 microradians, which projects the satellites' 3.9 km/s onto the
// range rates as about 2 cm/s. Sets only the velocity fields of *sol.
void SolveVelocityAt(const EpochMeasurements& m, const gnss::NavData& nav, const SppOptions& opt,
                     const Eigen::Vector3d& r_ecef_m, SppSolution* sol);

// Quantile of the chi-square distribution with k degrees of freedom: exact
// for k = 1 and 2, Wilson-Hilferty above (within 2 % of the exact value for
// k >= 3 at 0.5 <= p <= 0.999).
double ChiSquareQuantile(double p, int k);


}  // namespace gvo::est
