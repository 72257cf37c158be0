// gnss_stats_tracking: the C/N0 change over a lag on the hand-built log (tests/testing/gnss_stats_log.h).
#include "tools/gnss_quality/gnss_stats_tracking.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/testing/gnss_stats_log.h"
#include "tools/gnss_quality/gnss_stats.h"

namespace gvo::tools {
namespace {

using testing::ExactOptions;
using testing::MakeSynthetic;
using testing::Synthetic;

// The C/N0 change over a lag pairs each sat-epoch with the satellite's epoch that far later. With
// A's C/N0 rising by 1 dB per epoch (B and C constant): at 1 s, 18 + 18 + 16 pairs, A's 18 changes
// of 1 dB; at 3 s, 15 + 15 + 13 pairs (epoch 9 pairs with 12, across the gap), A's 14 changes of
// 3 dB within the two runs and 1 dB from epoch 9 to 10.
TEST(GnssStatsSynthetic, Cn0ChangeOverALag) {
  Synthetic s = MakeSynthetic();
  for (size_t k = 0; k < s.obs.epochs.size(); ++k) s.obs.epochs[k].sats.at(0).signals.at(0).cn0_dbhz = 45.0 + k;
  const auto epochs = est::SelectL1(s.obs, est::SystemsOptions{});
  const TruthSource truth = TruthSource::Static(s.r, "test point");
  const GnssStats g = ComputeGnssStats(epochs, s.nav, &truth, ExactOptions());
  const SystemStats& st = g.systems.at(0);
  ASSERT_EQ(st.cn0_change.size(), 4u);
  EXPECT_EQ(st.cn0_change[0].pairs, 52u);
  EXPECT_NEAR(st.cn0_change[0].rms_db, std::sqrt(18.0 / 52.0), 1e-12);
  EXPECT_EQ(st.cn0_change[1].pairs, 43u);
  EXPECT_NEAR(st.cn0_change[1].rms_db, std::sqrt((14.0 * 9.0 + 1.0) / 43.0), 1e-12);
}

}  // namespace
}  // namespace gvo::tools
