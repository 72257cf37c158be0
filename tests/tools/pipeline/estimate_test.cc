// The parameter files of `gvo estimate --params`: the shipped ones load, the paper's two
// estimators differ only by the released code's two phase-model switches, and the switches
// reach solution.json's parameter list and refuse a bad value with the file, line and key.
#include "tools/pipeline/estimate.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/expect_input_error.h"

namespace gvo::tools {
namespace {

const std::string kParams = std::string(GVO_SOURCE_DIR) + "/tools/params";

TEST(EstimatorParams, EveryShippedParamsFileLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kParams)) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    EXPECT_NO_THROW(LoadEstimatorParams(e.path().string())) << e.path();
  }
  EXPECT_GE(n, 2);
}

TEST(EstimatorParams, ReleasedCodeIsThePublishedEstimatorWithTwoSimplifications) {
  const EstimatorParams published = LoadEstimatorParams(kParams + "/paper_published.yaml");
  EstimatorParams released = LoadEstimatorParams(kParams + "/paper_released_code.yaml");
  EXPECT_TRUE(published.tdcp.satellite_clock_drift);
  EXPECT_TRUE(published.tdcp.light_time);
  EXPECT_FALSE(released.tdcp.satellite_clock_drift);
  EXPECT_FALSE(released.tdcp.light_time);
  // the paper's settings (PAPER.md: DCS k = 2, tdcp_cov 0.001, shipped Qc, GPS only)
  EXPECT_EQ(published.tdcp.robust, est::RobustLoss::kDcs);
  EXPECT_NEAR(published.tdcp.tdcp_sigma_m * published.tdcp.tdcp_sigma_m, 0.001, 1e-5);
  EXPECT_EQ(published.tdcp.qc[5], 1.0);
  EXPECT_FALSE(published.tdcp.ionosphere);
  EXPECT_FALSE(published.systems.galileo || published.systems.beidou);
  released.tdcp.satellite_clock_drift = released.tdcp.light_time = true;
  EXPECT_EQ(ParamsJson(released).dump(), ParamsJson(published).dump());
  EXPECT_NE(ParamsJson(published).dump(), ParamsJson(EstimatorParams{}).dump());
}

TEST(EstimatorParams, PhaseModelSwitchesAreListedAndChecked) {
  const EstimatorParams p = ParseEstimatorParams("tdcp: {light_time: false}\n", "p.yaml");
  EXPECT_FALSE(p.tdcp.light_time);
  EXPECT_TRUE(p.tdcp.satellite_clock_drift);
  const auto j = ParamsJson(p);
  EXPECT_EQ(j["tdcp"]["light_time"], false);
  EXPECT_EQ(j["tdcp"]["satellite_clock_drift"], true);
  testing::ExpectInputError([] { ParseEstimatorParams("tdcp:\n  satellite_clock_drift: sometimes\n", "p.yaml"); },
                            {"p.yaml", ":2", "satellite_clock_drift"});
}

}  // namespace
}  // namespace gvo::tools
