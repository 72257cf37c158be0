#include "tools/gnss_quality/gnss_stats_types.h"

#include <cmath>

namespace gvo::tools {

void GnssStatsOptions::Check(Checker c) const {
  c.Require("systems", !systems.empty(), "expected at least one of G, E, C");
  for (auto s : systems)
    c.Require("systems", s == gnss::System::kGps || s == gnss::System::kGalileo || s == gnss::System::kBeidou,
              std::string("'") + static_cast<char>(s) + "' is not one of G, E, C");
  c.Range("elevation_mask_deg", elevation_mask_deg, "[0, 80]");
  c.Range("gap_factor", gap_factor, "[1, 100]");
  c.Range("cmc_min_arc_epochs", cmc_min_arc_epochs, "[2, inf)");
  c.Range("dd_threshold_m", dd_threshold_m, "(0, 100)");
  c.Range("dd_gross_m", dd_gross_m, "(0, 1000)");
  c.Require("dd_gross_m", dd_gross_m > dd_threshold_m, "expected more than dd_threshold_m");
  c.Range("dd_settled_age_epochs", dd_settled_age_epochs, "[2, 100000]");
  c.Range("dd_slow_window", dd_slow_window, "[2, 86400]");
  auto increasing = [](const std::vector<double>& e, double lo) {
    if (e.empty() || !(e[0] >= lo)) return false;
    for (size_t i = 0; i < e.size(); ++i)
      if (!std::isfinite(e[i]) || (i && !(e[i] > e[i - 1]))) return false;
    return true;
  };
  c.Require("dd_cn0_edges_dbhz", increasing(dd_cn0_edges_dbhz, 0.0), "expected increasing finite C/N0 edges from 0 dB-Hz");
  c.Require("cn0_lags_s", increasing(cn0_lags_s, 1e-9), "expected increasing finite positive lags (s)");
  c.Require("dd_age_edges_epochs", increasing(dd_age_edges_epochs, 2.0),
            "expected increasing finite arc ages from 2 epochs");
  c.Require("elevation_bins_deg", elevation_bins_deg.size() >= 2 && increasing(elevation_bins_deg, 0.0) &&
                                      elevation_bins_deg.back() <= 90.0,
            "expected at least two increasing edges in [0, 90] degrees");
  spp.Check(c.Scope("spp"));
}

bool GnssStatsOptions::IsValid(std::string* why) const { return IsValidBy(*this, "", why); }

const char* SystemName(gnss::System s) {
  switch (s) {
    case gnss::System::kGps: return "GPS";
    case gnss::System::kGalileo: return "Galileo";
    case gnss::System::kBeidou: return "BeiDou";
    default: return "?";
  }
}

}  // namespace gvo::tools
