// gnss_stats_dd: the slow DD error and the post-fit DDs without a truth on the hand-built log
// (tests/testing/gnss_stats_log.h).
#include "tools/gnss_quality/gnss_stats_dd.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "sensors/gnss/constants.h"
#include "tests/testing/gnss_stats_log.h"
#include "tools/gnss_quality/gnss_stats.h"

namespace gvo::tools {
namespace {

using gnss::kLambdaL1_m;
using testing::ExactOptions;
using testing::MakeSynthetic;
using testing::Synthetic;

// The slow DD error is the rate over windows of consecutive DDs: a phase ramp of 2 mm/s on
// C alone makes every window of C against its reference 2 mm/s and every window of B 0. With
// windows of 4 epoch pairs: (A, C) over pairs 6-9 (pair 5 has B as the reference: A slips) and
// 11-14 and 15-18 (the pair across the gap is not one, 19 is left over); (A, B) over 1-4 and
// 6-9 (B's missing phases break it after the gap).
TEST(GnssStatsSynthetic, SlowDoubleDifferenceErrorIsTheWindowMeanRate) {
  Synthetic s = MakeSynthetic();
  const double rate_mps = 0.002;
  const gnss::SatId c = [&] {
    for (const auto& so : s.obs.epochs.at(2).sats) {
      bool at_0 = false;
      for (const auto& o : s.obs.epochs.at(0).sats) at_0 |= o.sat == so.sat;
      if (!at_0) return so.sat;
    }
    return gnss::SatId{};
  }();
  ASSERT_NE(c.prn, 0);
  const gnss::GpsTime t0 = s.obs.epochs.front().t;
  for (auto& e : s.obs.epochs)
    for (auto& so : e.sats)
      if (so.sat == c) so.signals.at(0).phase_cyc += rate_mps * (e.t - t0) / kLambdaL1_m;
  const auto epochs = est::SelectL1(s.obs, est::SystemsOptions{});
  const TruthSource truth = TruthSource::Static(s.r, "test point");
  GnssStatsOptions o = ExactOptions();
  o.dd_slow_window = 4;
  const GnssStats g = ComputeGnssStats(epochs, s.nav, &truth, o);
  const SystemStats& st = g.systems.at(0);
  ASSERT_EQ(st.dd_slow.count, 5u);
  EXPECT_NEAR(st.dd_slow.max, rate_mps, 1e-7);
  EXPECT_NEAR(st.dd_slow.min, 0.0, 1e-7);
  EXPECT_NEAR(st.dd_slow.rms, rate_mps * std::sqrt(3.0 / 5.0), 1e-7);
  // and the 1 s DDs of C carry the ramp too, B's do not
  EXPECT_NEAR(st.dd_m.max, rate_mps, 1e-6);
  o.dd_slow_window = 1;
  EXPECT_THROW(ComputeGnssStats(epochs, s.nav, &truth, o), InputError);
}

TEST(GnssStatsSynthetic, WithoutTruthTheDisplacementFitNeedsFourDds) {
  const Synthetic s = MakeSynthetic();
  const auto epochs = est::SelectL1(s.obs, est::SystemsOptions{});
  GnssStatsOptions o = ExactOptions();
  o.elevation_mask_deg = 0.0;  // A, B, C, D: at most 3 DDs
  o.spp.elevation_mask_deg = 0.0;  // SPP on the four satellites
  o.spp.ionosphere = o.spp.troposphere = false;
  const GnssStats g = ComputeGnssStats(epochs, s.nav, nullptr, o);
  const SystemStats& st = g.systems.at(0);
  EXPECT_EQ(st.dd_mode, "post-fit");
  EXPECT_EQ(st.dd_pairs, 0u);
  EXPECT_TRUE(std::isnan(st.dd_m.rms));
  EXPECT_FALSE(st.half_cycle_known);
  EXPECT_TRUE(std::isnan(st.lli_half_cycle_rate));
  EXPECT_EQ(g.epochs_with_spp, 18u);  // epochs 0 and 1 have 3 satellites: positions from their neighbours
  EXPECT_EQ(g.epochs_with_position, 20u);
  EXPECT_EQ(st.arcs.count, 9u + 2u);  // D's arcs: 10 and 10
}

}  // namespace
}  // namespace gvo::tools
