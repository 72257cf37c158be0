#include "tools/gnss_quality/gnss_stats_types.h"

#include <cmath>

namespace gvo::tools {

bool GnssStatsOptions::IsValid(std::string* why) const {
  if (systems.empty()) {
    *why = "systems: expected at least one of G, E, C";
    return false;
  }
  for (auto s : systems)
    if (s != gnss::System::kGps && s != gnss::System::kGalileo && s != gnss::System::kBeidou) {
      *why = std::string("systems: '") + static_cast<char>(s) + "' is not one of G, E, C";
      return false;
    }
  if (!(elevation_mask_deg >= 0.0 && elevation_mask_deg <= 80.0)) {
    *why = "elevation_mask_deg: expected a number of degrees in [0, 80]";
    return false;
  }
  if (!(gap_factor >= 1.0 && gap_factor <= 100.0)) {
    *why = "gap_factor: expected a factor in [1, 100]";
    return false;
  }
  if (cmc_min_arc_epochs < 2) {
    *why = "cmc_min_arc_epochs: expected at least 2";
    return false;
  }
  if (!(dd_threshold_m > 0.0 && dd_threshold_m < 100.0)) {
    *why = "dd_threshold_m: expected a positive distance below 100 m";
    return false;
  }
  if (!(dd_gross_m > dd_threshold_m && dd_gross_m < 1000.0)) {
    *why = "dd_gross_m: expected a distance above dd_threshold_m and below 1000 m";
    return false;
  }
  if (dd_settled_age_epochs < 2 || dd_settled_age_epochs > 100000) {
    *why = "dd_settled_age_epochs: expected 2 to 100000 epochs";
    return false;
  }
  if (dd_slow_window < 2 || dd_slow_window > 86400) {
    *why = "dd_slow_window: expected 2 to 86400 epoch pairs";
    return false;
  }
  auto increasing = [](const std::vector<double>& e, double lo) {
    if (e.empty() || !(e[0] >= lo)) return false;
    for (size_t i = 0; i < e.size(); ++i)
      if (!std::isfinite(e[i]) || (i && !(e[i] > e[i - 1]))) return false;
    return true;
  };
  if (!increasing(dd_cn0_edges_dbhz, 0.0)) {
    *why = "dd_cn0_edges_dbhz: expected increasing finite C/N0 edges from 0 dB-Hz";
    return false;
  }
  if (!increasing(cn0_lags_s, 1e-9)) {
    *why = "cn0_lags_s: expected increasing finite positive lags (s)";
    return false;
  }
  if (!increasing(dd_age_edges_epochs, 2.0)) {
    *why = "dd_age_edges_epochs: expected increasing finite arc ages from 2 epochs";
    return false;
  }
  if (elevation_bins_deg.size() < 2) {
    *why = "elevation_bins_deg: expected at least two edges";
    return false;
  }
  for (size_t i = 0; i < elevation_bins_deg.size(); ++i) {
    const double e = elevation_bins_deg[i];
    if (!(e >= 0.0 && e <= 90.0) || (i > 0 && !(e > elevation_bins_deg[i - 1]))) {
      *why = "elevation_bins_deg: expected increasing edges in [0, 90] degrees";
      return false;
    }
  }
  return spp.IsValid(why);
}

const char* SystemName(gnss::System s) {
  switch (s) {
    case gnss::System::kGps: return "GPS";
    case gnss::System::kGalileo: return "Galileo";
    case gnss::System::kBeidou: return "BeiDou";
    default: return "?";
  }
}

}  // namespace gvo::tools
