#include "tools/gnss_quality/error_budget.h"

#include <cmath>
#include <cstdio>
#include <map>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/range_model.h"
#include "sensors/gnss/troposphere.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::tools {

namespace {

struct SdTerm {
  double sd_m;     // single (between-epoch) difference residual
  double sd_model_m;  // the same after the standard atmosphere models
  double el_rad;
};

// Standard-model phase delay: the troposphere (UNB3m + Niell), as the paper
// corrected it. The ionosphere is left uncorrected, as in the paper: the ICD
// Klobuchar form jumps by ~2 % of its amplitude at |x| = 1.57, which puts a
// step of several centimetres into one epoch's double differences.
double ModelledPhaseDelay(const Eigen::Vector3d& r_rx, const gnss::RangeSolution& rs,
                          const gnss::GpsTime& t) {
  const gnss::Geodetic g = gnss::EcefToGeodetic(r_rx);
  const gnss::AzEl azel = gnss::AzimuthElevation(r_rx, rs.sat.r_ecef_m);
  const double doy = gnss::FractionalDayOfYear(t);
  return gnss::SlantTroposphereDelay(azel.el_rad, g.lat_rad, g.h_m, doy);
}

}  // namespace

DdStats DoubleDifferenceStats(const Simulation& sim, const std::string& label) {
  DdStats st;
  st.source = label;
  const auto& epochs = sim.gnss.obs.epochs;
  const auto& truth = sim.gnss.truth;
  const double lambda = gnss::kLambdaL1_m, c = gnss::kSpeedOfLight_mps;
  // the model is subtracted only where the emulator put a troposphere in
  const bool subtract_tropo = sim.scenario.emulator.troposphere.Factor() > 0.0;
  double sum2 = 0.0, sum2_model = 0.0;
  for (size_t k = 1; k < epochs.size(); ++k) {
    const auto& ea = epochs[k - 1];
    const auto& eb = epochs[k];
    const auto& ta = truth[k - 1];
    const auto& tb = truth[k];
    // phase of each satellite at a
    std::map<gnss::SatId, double> phase_a;
    for (const auto& so : ea.sats)
      if (const auto* s = so.Find("1C"); s && std::isfinite(s->phase_cyc)) phase_a[so.sat] = s->phase_cyc;
    std::map<char, std::vector<SdTerm>> by_system;
    for (size_t i = 0; i < eb.sats.size(); ++i) {
      const auto& so = eb.sats[i];
      const auto* s = so.Find("1C");
      auto it = phase_a.find(so.sat);
      if (!s || it == phase_a.end() || !std::isfinite(s->phase_cyc) || (s->phase_lli & gnss::kLliSlip)) continue;
      const auto* eph_a = sim.nav.Find(so.sat, ta.t_rx_true);
      const auto* eph_b = sim.nav.Find(so.sat, tb.t_rx_true);
      if (!eph_a || !eph_b) continue;
      const gnss::RangeSolution ra = gnss::SolveRange(*eph_a, ta.r_antenna_ecef, ta.t_rx_true);
      const gnss::RangeSolution rb = gnss::SolveRange(*eph_b, tb.r_antenna_ecef, tb.t_rx_true);
      const double sd = lambda * (s->phase_cyc - it->second) - (rb.range_m - ra.range_m) +
                        c * (rb.sat.clock_s - ra.sat.clock_s);
      const double model = !subtract_tropo ? 0.0 : ModelledPhaseDelay(tb.r_antenna_ecef, rb, tb.t_rx_true) -
                           ModelledPhaseDelay(ta.r_antenna_ecef, ra, ta.t_rx_true);
      by_system[static_cast<char>(so.sat.sys)].push_back({sd, sd - model, tb.sats[i].el_rad});
    }
    for (auto& [sys, terms] : by_system) {
      if (terms.size() < 2) continue;
      size_t ref = 0;
      for (size_t i = 1; i < terms.size(); ++i)
        if (terms[i].el_rad > terms[ref].el_rad) ref = i;
      for (size_t i = 0; i < terms.size(); ++i) {
        if (i == ref) continue;
        const double dd = terms[i].sd_m - terms[ref].sd_m;
        const double ddm = terms[i].sd_model_m - terms[ref].sd_model_m;
        sum2 += dd * dd;
        sum2_model += ddm * ddm;
        st.max_abs_m = std::max(st.max_abs_m, std::fabs(dd));
        st.modelled_max_abs_m = std::max(st.modelled_max_abs_m, std::fabs(ddm));
        ++st.count;
      }
    }
  }
  st.rms_m = st.count ? std::sqrt(sum2 / st.count) : 0.0;
  st.modelled_rms_m = st.count ? std::sqrt(sum2_model / st.count) : 0.0;
  return st;
}

std::vector<DdStats> TdcpErrorBudget(const Scenario& scenario) {
  std::vector<DdStats> out;
  Scenario off = scenario;
  off.emulator.DisableAllErrors();
  out.push_back(DoubleDifferenceStats(RunSimulation(off), "none"));
  const std::pair<const char*, gnss::ErrorSwitch gnss::EmulatorOptions::*> models[] = {
      {"receiver_clock", &gnss::EmulatorOptions::receiver_clock},
      {"orbit", &gnss::EmulatorOptions::orbit},
      {"satellite_clock", &gnss::EmulatorOptions::satellite_clock},
      {"troposphere", &gnss::EmulatorOptions::troposphere},
      {"ionosphere", &gnss::EmulatorOptions::ionosphere},
      {"multipath", &gnss::EmulatorOptions::multipath},
      {"noise", &gnss::EmulatorOptions::noise},
      {"cycle_slips", &gnss::EmulatorOptions::cycle_slips},
  };
  for (const auto& [name, member] : models) {
    Scenario one = off;
    one.emulator.*member = scenario.emulator.*member;
    (one.emulator.*member).enabled = true;
    out.push_back(DoubleDifferenceStats(RunSimulation(one), name));
  }
  Scenario all = scenario;
  for (const auto& [name, member] : models) (all.emulator.*member).enabled = true;
  out.push_back(DoubleDifferenceStats(RunSimulation(all), "all"));
  return out;
}

std::string FormatErrorBudget(const std::vector<DdStats>& budget) {
  std::string s =
      "| error model on | double differences | RMS (mm) | max (mm) | RMS after models (mm) | max after models (mm) |\n"
      "|---|---:|---:|---:|---:|---:|\n";
  char buf[160];
  for (const auto& b : budget) {
    std::snprintf(buf, sizeof(buf), "| %s | %ld | %.3f | %.3f | %.3f | %.3f |\n", b.source.c_str(), b.count,
                  1e3 * b.rms_m, 1e3 * b.max_abs_m, 1e3 * b.modelled_rms_m, 1e3 * b.modelled_max_abs_m);
    s += buf;
  }
  return s;
}

}  // namespace gvo::tools
