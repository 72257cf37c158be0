// Stage "signal" of the emulator (emulator.h): the C/N0 of a satellite and the thermal noise it
// puts on the code, the phase and the Doppler through the tracking loops' jitter.
//
// C/N0: without the tracking model (the survey profile) horizon + (zenith - horizon)
// sqrt(sin el); with it, linear in sin el (the first-order shape of a patch antenna's gain
// pattern) plus the fading process. An NLOS signal is reflection_loss_db lower. Then the C/N0
// noise, cn0_sigma_db.
//
// Jitter: the thermal-noise formulas of Kaplan and Hegarty (eds.), "Understanding GPS:
// Principles and Applications", 2nd ed., 2006, ch. 5 (docs/reference_values.md section 7), with
// c_n0 the linear C/N0 (Hz), bn_hz the loop noise bandwidth and t_s the predetection
// integration time:
// - DLL, noncoherent early-minus-late power, wide front end (D >= pi Rc / Bfe), eq. (5.23):
//   sqrt(Bn D / (2 C/N0) (1 + 2 / (T C/N0 (2 - D)))) chips;
// - PLL (Costas), section 5.6.1.1: sqrt(Bn / C/N0 (1 + 1 / (2 T C/N0))) rad;
// - FLL, section 5.6.2: 1 / (2 pi T) sqrt(4 F Bn / C/N0 (1 + 1 / (T C/N0))) Hz, F = 1 at high
//   C/N0 and 2 near threshold (the emulator uses F = 1).
// Thermal noise only: oscillator phase noise and dynamic stress are not in them.
#pragma once

#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/emulator/error_process.h"

namespace gvo::gnss::emulator {

// One satellite's signal streams (seeded by channels.h).
struct SignalState {
  Rng noise;            // the C/N0 noise, then the code, phase and Doppler noise
  SmoothProcess fading;  // the tracking model's fading, dB (empty without it)
};

// 10^(db / 10).
double DbToRatio(double db);

// The tracking loops' thermal-noise jitter (see above).
double DllJitterChips(double bn_hz, double spacing_chips, double t_s, double c_n0);
double PllJitterRad(double bn_hz, double t_s, double c_n0);
double FllJitterHz(double bn_hz, double t_s, double c_n0, double f = 1.0);

// What the signal stage gives one satellite-epoch.
struct SignalTerms {
  double cn0_dbhz = 0.0;    // reported C/N0, dB-Hz
  double code_m = 0.0;      // thermal noise on the code, m
  double phase_m = 0.0;     // on the phase range, m
  double doppler_hz = 0.0;  // on the Doppler, Hz
};

// Draws a satellite's C/N0 at elevation el_rad (nlos: received by a reflection only; fade_arg_s:
// the fading's argument, ReceiverEpoch; fading_scale: the street's share, ReceiverEpoch::clutter;
// loss_db: a further loss, the cabin's) and its noise: four draws of st->noise, in that order.
SignalTerms Signal(const EmulatorOptions& opt, double el_rad, bool nlos, double fade_arg_s, SignalState* st,
                   double fading_scale = 1.0, double loss_db = 0.0);

// The cabin's loss (CabinOptions) of the line of sight u (unit, ECEF, receiver to satellite) for
// a vehicle whose frame (x forward, y left, z up) is C_ev (vehicle to ECEF), dB.
double CabinLossDb(const CabinOptions& c, const Eigen::Matrix3d& C_ev, const Eigen::Vector3d& u_ecef);

// Whether the receiver keeps the signal: below min_cn0_dbhz (with the noise model on) it is lost.
bool Trackable(const EmulatorOptions& opt, double cn0_dbhz);

}  // namespace gvo::gnss::emulator
