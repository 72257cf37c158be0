// Emulated data for estimator tests: each scenario text is simulated once per
// test process and shared.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/gnss/observables.h"
#include "estimator/gnss/spp.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace gvo::testing {

struct SimData {
  tools::Simulation sim;
  std::vector<est::EpochMeasurements> epochs;  // parallel to sim.gnss.truth
};

// The estimator tests drive the exact kinematic path: the physics is tested in tests/sim.
inline const std::string kKinematic = "vehicle: {dynamics: kinematic}\n";

inline const SimData& Simulated(const std::string& yaml) {
  static std::map<std::string, std::unique_ptr<SimData>> cache;
  auto& slot = cache[yaml];
  if (!slot) {
    slot = std::make_unique<SimData>();
    slot->sim = tools::RunSimulation(tools::ParseScenario(kKinematic + yaml, "test_scenario.yaml", ""));
    slot->epochs = est::SelectL1(slot->sim.gnss.obs, est::SystemsOptions{});
    EXPECT_EQ(slot->epochs.size(), slot->sim.gnss.truth.size());
  }
  return *slot;
}

// SPP options for a sky without atmosphere: the models would add their delays.
inline est::SppOptions NoAtmosphere() {
  est::SppOptions o;
  o.ionosphere = false;
  o.troposphere = false;
  return o;
}

}  // namespace gvo::testing
