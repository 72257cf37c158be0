// The single-frequency observables the estimators use, picked out of a
// receiver's observation data: GPS L1 C/A ("1C"), Galileo E1 ("1C", "1X" or
// "1B", in that order of preference) and BeiDou B1I ("2I"; RINEX 3.02 files
// call it "1I" and the reader renames it). Other systems and bands are ignored.
// Each measurement carries its own wavelength.
//
// This is the one place where field logs and simulated data meet: whatever
// the receiver wrote, the estimators see EpochMeasurements.
#pragma once

#include <string>
#include <vector>

#include "sensors/common/validation.h"
#include "sensors/gnss/observation.h"

namespace gvo::est {

struct SystemsOptions {
  bool gps = true;
  bool galileo = true;
  bool beidou = true;
  // The ranges, each key by name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

struct SatMeasurement {
  gnss::SatId sat;
  std::string code;           // the RINEX signal used, e.g. "1C"
  double pseudorange_m = gnss::kNaN;
  double phase_cyc = gnss::kNaN;
  double doppler_hz = gnss::kNaN;
  double cn0_dbhz = gnss::kNaN;
  bool lli = false;           // loss of lock since the previous epoch (RINEX LLI bit 0)
  bool half_cycle = false;    // half-cycle ambiguity not resolved (RINEX LLI bit 1)
  double wavelength_m = 0.0;
};

struct EpochMeasurements {
  gnss::GpsTime t_rx;         // receiver time tag
  std::vector<SatMeasurement> sats;
};

// One EpochMeasurements per observation epoch with flag 0 or 1 (possibly with
// no satellites). Per satellite, the most preferred signal whose pseudorange
// is finite and plausible (15 000 to 45 000 km) is used; satellites with no
// such signal are dropped.
std::vector<EpochMeasurements> SelectL1(const gnss::ObsData& obs, const SystemsOptions& systems);

}  // namespace gvo::est
