#include "estimator/gnss/observables.h"

#include <cmath>

#include "sensors/gnss/constants.h"

namespace gvo::est {

void SystemsOptions::Check(Checker c) const {
  c.Require("gps", gps || galileo || beidou, "at least one of gps, galileo and beidou must be enabled");
}

bool SystemsOptions::IsValid(std::string* why) const { return IsValidBy(*this, "systems", why); }

namespace {
// Pseudoranges outside 15 000 to 45 000 km are not from a GPS, Galileo or
// BeiDou satellite (ranges of 20 000 to 29 000 km plus up to 1 ms of receiver clock).
bool PlausiblePseudorange(double p) { return std::isfinite(p) && p >= 1.5e7 && p <= 4.5e7; }

// The most preferred signal with a usable pseudorange: a file that lists both
// C1C and C1X may hold a 1C entry without code for a satellite tracked on 1X.
const gnss::SignalObs* PickSignal(const gnss::SatObs& s) {
  static const char* const kGps[] = {"1C"};
  static const char* const kGal[] = {"1C", "1X", "1B"};
  static const char* const kBds[] = {"2I"};
  auto first_usable = [&](const auto& codes) -> const gnss::SignalObs* {
    for (const char* c : codes)
      if (const auto* x = s.Find(c); x && PlausiblePseudorange(x->pseudorange_m)) return x;
    return nullptr;
  };
  if (s.sat.sys == gnss::System::kGps) return first_usable(kGps);
  if (s.sat.sys == gnss::System::kGalileo) return first_usable(kGal);
  if (s.sat.sys == gnss::System::kBeidou) return first_usable(kBds);
  return nullptr;
}
}  // namespace

std::vector<EpochMeasurements> SelectL1(const gnss::ObsData& obs, const SystemsOptions& systems) {
  std::vector<EpochMeasurements> out;
  out.reserve(obs.epochs.size());
  for (const auto& e : obs.epochs) {
    if (e.flag > 1) continue;
    EpochMeasurements m;
    m.t_rx = e.t;
    for (const auto& s : e.sats) {
      if (s.sat.sys == gnss::System::kGps && !systems.gps) continue;
      if (s.sat.sys == gnss::System::kGalileo && !systems.galileo) continue;
      if (s.sat.sys == gnss::System::kBeidou && !systems.beidou) continue;
      const gnss::SignalObs* sig = PickSignal(s);
      if (!sig) continue;
      SatMeasurement sm;
      sm.sat = s.sat;
      sm.code = sig->code;
      sm.pseudorange_m = sig->pseudorange_m;
      sm.phase_cyc = sig->phase_cyc;
      sm.doppler_hz = sig->doppler_hz;
      sm.cn0_dbhz = sig->cn0_dbhz;
      sm.lli = (sig->phase_lli & gnss::kLliSlip) != 0;
      sm.half_cycle = (sig->phase_lli & gnss::kLliHalfCycle) != 0;
      sm.wavelength_m = s.sat.sys == gnss::System::kBeidou ? gnss::kSpeedOfLight_mps / gnss::kFreqB1I_hz
                                                           : gnss::kLambdaL1_m;
      m.sats.push_back(sm);
    }
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace gvo::est
