// The TDCP error budget: exact double differences with every error off, and
// each model's effect on them within the physically expected size.
#include "tools/gnss_quality/error_budget.h"

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"

namespace gvo::tools {
namespace {

TEST(ErrorBudget, ExactWithErrorsOffAndSizesPerModel) {
  const Scenario s = ParseScenario(
      "name: budget\npath: {waypoints: [[0, 0], [60, 0], [60, 40]], speed_mps: 1.0}\n", "budget.yaml", "");
  const auto budget = TdcpErrorBudget(s);
  std::printf("%s", FormatErrorBudget(budget).c_str());
  std::map<std::string, DdStats> by;
  for (const auto& b : budget) by[b.source] = b;
  ASSERT_EQ(by.size(), 10u);
  for (const auto& [name, b] : by) EXPECT_GT(b.count, 500) << name;
  // the carrier phase is exact: far better than 1 mm
  EXPECT_LT(by["none"].max_abs_m, 1e-5);
  // differencing removes the receiver clock; slips are flagged and left out
  EXPECT_LT(by["receiver_clock"].max_abs_m, 1e-5);
  EXPECT_LT(by["cycle_slips"].max_abs_m, 1e-5);
  // thermal noise: ~0.5 mm per phase at 45 dB-Hz, four phases per double difference
  EXPECT_GT(by["noise"].rms_m, 5e-4);
  EXPECT_LT(by["noise"].rms_m, 3e-3);
  // slowly varying broadcast residuals: sub-millimetre per second
  EXPECT_GT(by["orbit"].rms_m, 1e-5);
  EXPECT_LT(by["orbit"].rms_m, 1e-3);
  EXPECT_GT(by["satellite_clock"].rms_m, 1e-5);
  EXPECT_LT(by["satellite_clock"].rms_m, 2e-3);
  // the troposphere changes with elevation; the model removes all but the wet residual
  EXPECT_GT(by["troposphere"].rms_m, 3e-4);
  EXPECT_LT(by["troposphere"].modelled_rms_m, 0.1 * by["troposphere"].rms_m);
  EXPECT_GT(by["ionosphere"].rms_m, 1e-4);
  EXPECT_LT(by["ionosphere"].max_abs_m, 0.02);
  // phase multipath is bounded by a quarter cycle per phase
  EXPECT_GT(by["multipath"].rms_m, 1e-4);
  EXPECT_LT(by["multipath"].max_abs_m, gnss::kLambdaL1_m);
  EXPECT_GT(by["all"].rms_m, by["noise"].rms_m);
  EXPECT_LT(by["all"].rms_m, 0.01);
}

}  // namespace
}  // namespace gvo::tools
