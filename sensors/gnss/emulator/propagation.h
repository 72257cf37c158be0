// Stage "propagation" of the emulator (emulator.h): what the path from the satellite to the
// antenna adds to the range, each with its rate for the Doppler.
// - Troposphere: UNB3m zenith delays mapped by Niell, or Saastamoinen from a standard
//   atmosphere mapped by the GMF (TropoTruth), plus a zenith wet residual process.
// - Ionosphere: Klobuchar x (1 + common residual + line-of-sight residual), or the TEC field
//   through a thin shell (IonoTruth). The value is the L1 code delay; the phase is advanced
//   by as much.
// - NLOS: a blocked line of sight is received on a wall's reflection only (NlosOptions), with
//   that path's excess length.
// - Wind-up: the phase wind-up of the antenna's attitude against the satellite's nominal
//   antenna frame (phase_windup.h), continued from epoch to epoch.
// The geometric rates are differences along the line of sight's motion (LineOfSight), the
// rates of the random processes analytic.
#pragma once

#include "sensors/gnss/emulator/atmosphere_truth.h"
#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/emulator/epoch.h"
#include "sensors/gnss/emulator/error_process.h"
#include "sensors/gnss/emulator/satellite_truth.h"
#include "sensors/gnss/models/troposphere.h"

namespace gvo::gnss::emulator {

// One satellite's propagation state (seeded by channels.h).
struct PropagationState {
  SmoothProcess iono;       // the line-of-sight ionosphere residual, a fraction of Klobuchar
  double windup_cyc = 0.0;  // the phase wind-up at the last epoch, cycles
};

// The receiver-wide atmosphere truth (seeded by channels.h).
struct Atmosphere {
  bool saastamoinen = false;   // TropoTruth::kSaastamoinenGmf
  bool tec_truth = false;      // IonoTruth::kTecField
  SmoothProcess tropo_wet;     // the zenith wet residual, m
  SmoothProcess iono_common;   // the common ionosphere residual, a fraction of Klobuchar
  TecField tec;                // with tec_truth
  KlobucharParams klobuchar;   // the navigation file's (zero when it has none)
};

// The troposphere of the antenna's site at one epoch.
struct SiteTroposphere {
  double doy = 0.0;      // fractional day of year
  ZenithDelays zenith;   // the model's zenith delays
  GmfCoefficients gmf;   // the GMF's coefficients (Saastamoinen truth only)
};
SiteTroposphere TroposphereAtSite(const EmulatorOptions& opt, const Atmosphere& atm, const Geodetic& geo,
                                  const GpsTime& t);

// A delay (or excess path) and its rate.
struct PathTerm {
  double m = 0.0, rate_mps = 0.0;
};

// The slant troposphere of a satellite at elevation el_rad.
PathTerm Troposphere(const EmulatorOptions& opt, const Atmosphere& atm, const SiteTroposphere& site,
                     const ReceiverEpoch& ep, double el_rad, const LineOfSight& los);

// The slant ionosphere (L1 code delay) of a satellite at azel.
PathTerm Ionosphere(const EmulatorOptions& opt, const Atmosphere& atm, const PropagationState& st,
                    const ReceiverEpoch& ep, const AzEl& azel, const LineOfSight& los);

// Whether a line of sight u is received at ep: directly, or (NlosOptions enabled, the scene
// blocks it) on a reflection, then *nlos and its excess path *excess_m are set. False: not
// received. occlusion may be null (every line of sight is clear).
bool Received(const NlosOptions& nlos_opt, const SkyOcclusion* occlusion, const ReceiverEpoch& ep,
              const Eigen::Vector3d& u, bool* nlos, double* excess_m);

// The NLOS path's excess length (excess_m from Received) and its rate by a difference over
// kRateStep_s of the same geometry; zero for a direct signal.
PathTerm NlosPath(bool nlos, double excess_m, const SkyOcclusion* occlusion, const ReceiverEpoch& ep,
                  const LineOfSight& los);

// The phase wind-up (cycles) and its rate (cycles/s), continued from st->windup_cyc (which it
// updates); zero without EmulatorOptions::phase_windup or without the antenna's attitude.
struct Windup {
  double cyc = 0.0, rate_cps = 0.0;
};
Windup PhaseWindup(const EmulatorOptions& opt, const ReceiverEpoch& ep, const RangeSolution& rs,
                   const LineOfSight& los, PropagationState* st);

}  // namespace gvo::gnss::emulator
