#include "tools/gnss_quality/error_budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "estimator/gnss/observables.h"
#include "estimator/tdcp/measurements.h"

namespace gvo::tools {

DdStats DoubleDifferenceStats(const Simulation& sim, const std::string& label) {
  DdStats st;
  st.source = label;
  const std::vector<est::EpochMeasurements> epochs = est::SelectL1(sim.gnss.obs, est::SystemsOptions{});
  const auto& truth = sim.gnss.truth;
  if (epochs.size() != truth.size())
    throw std::logic_error("error budget: " + std::to_string(epochs.size()) + " observation epochs against " +
                           std::to_string(truth.size()) + " truth epochs");
  // the raw residual, and the one after the models of the effects the emulator put in
  est::tdcp::PhaseModel raw;
  raw.troposphere = raw.ionosphere = false;
  est::tdcp::PhaseModel modelled;
  modelled.troposphere = sim.scenario.emulator.troposphere.Factor() > 0.0;
  modelled.ionosphere = sim.scenario.emulator.ionosphere.Factor() > 0.0;
  double sum2 = 0.0, sum2_model = 0.0;
  for (size_t k = 1; k < epochs.size(); ++k) {
    const auto& ta = truth[k - 1];
    const auto& tb = truth[k];
    const est::tdcp::EpochData a = est::tdcp::Prepare(epochs[k - 1], sim.nav, {});
    const est::tdcp::EpochData b = est::tdcp::Prepare(epochs[k], sim.nav, {});
    const est::tdcp::ObservableBuilder build_raw(ta.t_rx_true, tb.t_rx_true, ta.r_antenna_ecef, tb.r_antenna_ecef,
                                                 raw, sim.nav.gps_iono);
    const est::tdcp::ObservableBuilder build_model(ta.t_rx_true, tb.t_rx_true, ta.r_antenna_ecef,
                                                   tb.r_antenna_ecef, modelled, sim.nav.gps_iono);
    std::vector<est::tdcp::Observable> obs_raw, obs_model;
    for (const est::tdcp::PhaseSat& pb : b.sats) {
      const est::tdcp::PhaseSat* pa = a.Find(pb.sat);
      if (!pa || pb.lli) continue;
      est::tdcp::Observable o_raw, o_model;
      if (!build_raw.Form(*pa, pb, &o_raw) || !build_model.Form(*pa, pb, &o_model)) continue;
      obs_raw.push_back(o_raw);
      obs_model.push_back(o_model);
    }
    const auto residual = [&](const est::tdcp::Observable& o) {
      return est::tdcp::GeometryFreeResidual(o, ta.r_antenna_ecef, tb.r_antenna_ecef);
    };
    const auto groups_model = est::tdcp::GroupBySystem(obs_model);
    for (const auto& [sys, g] : est::tdcp::GroupBySystem(obs_raw)) {
      const est::tdcp::SystemGroup& gm = groups_model.at(sys);  // the same satellites in the same order
      for (size_t i = 0; i < g.list.size(); ++i) {
        if (i == g.reference) continue;
        const double dd = residual(*g.list[i]) - residual(*g.list[g.reference]);
        const double ddm = residual(*gm.list[i]) - residual(*gm.list[g.reference]);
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
