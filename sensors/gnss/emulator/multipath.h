// Stage "multipath" of the emulator (emulator.h): reflected rays that reach the antenna beside
// the direct one, in the phase (with its rate, for the Doppler) and in the code.
// - Ground: a reflector mp_reflector_height_m below the antenna, relative amplitude
//   mp_phase_alpha exp(-el / mp_elevation_scale_deg), its phase wandering by a smooth process
//   (which runs in time, or in distance travelled with mp_speed_ref_mps).
// - Code: a band-limited process of RMS mp_code_sigma_m exp(-el / scale), on the same argument.
// - Wall: a specular reflection that the scene reports (SkyOcclusion::Reflection), amplitude
//   mp_wall_alpha; the code sees its delay up to half the correlator spacing.
// - Vehicle: four scatterers fixed in the antenna frame (mp_body_alpha, BodyScatterers).
// Each ray is a two-ray term of its own (TwoRayPhase); the rays' terms add.
#pragma once

#include <array>

#include <Eigen/Core>

#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/emulator/epoch.h"
#include "sensors/gnss/emulator/error_process.h"
#include "sensors/gnss/emulator/satellite_truth.h"

namespace gvo::gnss::emulator {

// One satellite's multipath processes (seeded by channels.h).
struct MultipathState {
  SmoothProcess code;   // code multipath at 0 deg elevation, m
  SmoothProcess phase;  // the ground ray's phase wander, cycles
  double phase0 = 0.0;  // the ground ray's phase offset, rad (the wall's is phase0 + 1)
};

// The carrier phase error of a direct ray plus one reflected ray of relative amplitude alpha
// and phase psi: lambda / 2 pi atan2(alpha sin psi, 1 + alpha cos psi), and its rate for the
// rates of psi and alpha. cos psi is returned for the code term of the same ray.
struct TwoRay {
  double phase_m = 0.0, rate_mps = 0.0, cos_psi = 1.0;
};
TwoRay TwoRayPhase(double alpha, double psi, double psi_rate, double alpha_rate = 0.0);

// Scatterers on the vehicle (EmulatorOptions::mp_body_alpha), in the antenna frame, for a
// distance scale d: at x 1, 0.8, 1.25 and 0.9 of d, azimuths 0, 100, 190 and 280 degrees,
// 0.2 m below the antenna.
std::array<Eigen::Vector3d, 4> BodyScatterers(double d);

// The sum of the multipath terms of one satellite.
struct MultipathTerms {
  double phase_m = 0.0, rate_mps = 0.0;  // in the phase range, and its rate
  double code_m = 0.0;                   // in the code
};

// The multipath of a satellite at elevation el_rad on the line of sight los. A satellite
// received by a reflection only (nlos) has no wall ray. occlusion may be null; body holds
// BodyScatterers(opt.mp_body_distance_m).
MultipathTerms Multipath(const EmulatorOptions& opt, const MultipathState& st, const ReceiverEpoch& ep,
                         const SkyOcclusion* occlusion, double el_rad, const LineOfSight& los, bool nlos,
                         const std::array<Eigen::Vector3d, 4>& body);

}  // namespace gvo::gnss::emulator
