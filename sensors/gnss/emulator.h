// The GNSS emulator: a single-frequency (GPS L1 C/A, Galileo E1) receiver.
//
// For each epoch on the receiver's clock it finds the satellites above the
// mask that the world does not block, solves the true range (true orbit and
// clock = broadcast + slowly varying residuals), adds the error models and
// returns code, carrier phase, Doppler, C/N0 and loss-of-lock flags.
//
// Error models (each with `enabled` and a `scale`; see EmulatorOptions):
// receiver clock (h0/h-2 process, optional 1 ms jumps), satellite orbit and
// clock residuals, troposphere (UNB3m + Niell + a zenith wet residual),
// ionosphere (Klobuchar x (1 + residual): code delayed, phase advanced),
// multipath (elevation dependent; code: band-limited process; phase: a
// reflected ray of relative amplitude alpha, bounded by a quarter cycle),
// thermal noise from C/N0 (DLL, PLL and FLL jitter formulas of Kaplan and
// Hegarty, "Understanding GPS/GNSS", 3rd ed., ch. 8), cycle slips, an
// elevation mask, sky occlusion and scheduled dropouts.
//
// Signs (RINEX 3.03): phase grows with range; Doppler is positive for an
// approaching satellite: D = -d(phase range)/dt / lambda.
//
// Determinism: every random stream is its own Rng, seeded by DeriveSeed from
// StreamSeeds (per satellite streams add the satellite index). Changing one
// stream's seed changes only that stream's samples.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/error_process.h"
#include "sensors/gnss/observation.h"
#include "sensors/gnss/occlusion.h"

namespace gvo::gnss {

// An error model switch: the model's effect is multiplied by Factor().
struct ErrorSwitch {
  bool enabled = true;
  double scale = 1.0;
  double Factor() const { return enabled ? scale : 0.0; }
};

// A scheduled dropout: from start_s (seconds after the first epoch) for
// duration_s, keep only the `keep` highest satellites (0 = none).
struct Dropout {
  double start_s = 0.0;
  double duration_s = 15.0;
  int keep = 0;
};

// The names of the random streams, in the order the emulator documents them.
extern const char* const kStreamNames[9];

struct StreamSeeds {
  uint64_t base = 1;                          // the scenario seed
  std::map<std::string, uint64_t> overrides;  // per-stream seeds (stream name -> seed)
  uint64_t Seed(const std::string& stream) const;
};

struct EmulatorOptions {
  double interval_s = 1.0;          // epoch spacing on the receiver clock
  double elevation_mask_deg = 10.0;
  bool use_gps = true;
  bool use_galileo = true;

  ErrorSwitch receiver_clock;
  ClockOptions clock;

  ErrorSwitch orbit;
  double orbit_radial_sigma_m = 0.3;  // broadcast orbit residual, radial / along / cross
  double orbit_along_sigma_m = 1.0;
  double orbit_cross_sigma_m = 0.6;

  ErrorSwitch satellite_clock;
  double sat_clock_sigma_m = 0.5;     // broadcast clock residual (1.7 ns)

  ErrorSwitch troposphere;
  double tropo_wet_residual_sigma_m = 0.02;  // zenith wet delay not in UNB3m

  ErrorSwitch ionosphere;
  double iono_residual_fraction = 0.3;  // Klobuchar is wrong by ~30 % RMS (common part)
  double iono_residual_sat_fraction = 0.1;  // line-of-sight part

  ErrorSwitch multipath;
  double mp_code_sigma_m = 0.6;       // code multipath RMS at 0 deg elevation
  double mp_phase_alpha = 0.4;        // reflected/direct amplitude at 0 deg elevation (< 1)
  double mp_elevation_scale_deg = 20; // both fall off as exp(-el / scale)
  double mp_reflector_height_m = 1.5; // ground reflector below the antenna
  // A wall that the scene reports (SkyOcclusion::Reflection) adds a second
  // reflected ray of this amplitude (reflected/direct) to phase and code.
  double mp_wall_alpha = 0.0;  // 0: off (opt-in; see docs/scenario.md)
  double mp_period_min_s = 20.0;      // band of the multipath processes
  double mp_period_max_s = 300.0;

  ErrorSwitch noise;                  // thermal noise on code, phase, Doppler and C/N0
  double cn0_zenith_dbhz = 48.0;
  double cn0_horizon_dbhz = 35.0;
  double cn0_sigma_db = 1.0;
  double dll_bandwidth_hz = 0.5;
  double correlator_spacing_chips = 0.5;
  double pll_bandwidth_hz = 10.0;
  double fll_bandwidth_hz = 2.0;
  double integration_time_s = 0.02;

  ErrorSwitch cycle_slips;
  double slips_per_hour = 0.5;        // per tracked satellite at good C/N0
  double weak_cn0_dbhz = 33.0;        // below this the slip rate is 10x
  double min_cn0_dbhz = 25.0;         // below this the receiver loses the signal

  std::vector<Dropout> dropouts;
  StreamSeeds seeds;

  // Turns every error off (orbits and clocks exact, no atmosphere, no noise).
  void DisableAllErrors();
  bool IsValid(std::string* why) const;
};

// What the emulator knew for one satellite at one epoch (for tests and the
// error budget; never handed to an estimator).
struct SatTruth {
  SatId sat;
  double range_m = 0.0;        // true geometric range (light time, Sagnac)
  double az_rad = 0.0, el_rad = 0.0;
  double sat_clock_error_m = 0.0;
  double orbit_error_los_m = 0.0;  // true - broadcast range along the line of sight
  double tropo_m = 0.0;
  double iono_m = 0.0;         // L1 code delay (phase advance has the opposite sign)
  double mp_code_m = 0.0, mp_phase_m = 0.0;
  double noise_code_m = 0.0, noise_phase_m = 0.0;
  int64_t ambiguity_cyc = 0;
  bool slip = false;
};

struct EpochTruth {
  GpsTime t_rx_true;           // true reception time (receiver tag minus clock bias)
  double clock_bias_s = 0.0, clock_drift = 0.0;
  Eigen::Vector3d r_antenna_ecef = Eigen::Vector3d::Zero();
  std::vector<SatTruth> sats;
};

struct EmulatorOutput {
  ObsData obs;
  std::vector<EpochTruth> truth;  // one per epoch, parallel to obs.epochs
};

// Emulates epochs from `start` to `end` (receiver time tags, inclusive).
// `broadcast` is the navigation data the receiver decodes (and that is
// written to nav.rnx); occlusion may be null.
EmulatorOutput Emulate(const EmulatorOptions& opt, const NavData& broadcast,
                       const AntennaTrajectory& antenna, const SkyOcclusion* occlusion,
                       const GpsTime& start, const GpsTime& end);

}  // namespace gvo::gnss
