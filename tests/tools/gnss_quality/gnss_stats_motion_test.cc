// gnss_stats_motion: the motion classes of the DDs, the half cycles and the route from a moving truth
// on the hand-built log (tests/testing/gnss_stats_log.h).
#include "tools/gnss_quality/gnss_stats_motion.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/gnss/wgs84.h"
#include "tests/testing/gnss_stats_log.h"
#include "tools/gnss_quality/gnss_stats.h"

namespace gvo::tools {
namespace {

using testing::ExactOptions;
using testing::MakeSynthetic;
using testing::Synthetic;

// The motion classes of the DDs (all counted as settled here: dd_settled_age_epochs 2) with a truth
// that stands still to t0 + 4 s, drives east at 1 m/s to the gap and then circles at 20 deg/s
// (radius 3 m). The DDs per pair are those of ArcsLliAndDoubleDifferencesAreExact:
//   pairs 1-4 standing: 1 + 1 + 2 + 2 = 6; pair 5 moving after a standing pair: unknown, 1;
//   pairs 6-9 straight: 8; pair 11, the first after the gap: unknown, 2; pairs 12-19 turning: 11.
// With C's first epoch flagged half cycle too, and its second: one arc of nine begins with bit 1,
// which stays once (2 to 3) and clears once (3 to 4), beside A's two clears.
TEST(GnssStatsSynthetic, MotionClassesFromAMovingTruth) {
  Synthetic s = MakeSynthetic();
  for (size_t k : {2u, 3u}) {
    for (auto& so : s.obs.epochs[k].sats)
      if (so.signals.at(0).cn0_dbhz == 40.0) so.signals.at(0).phase_lli |= gnss::kLliHalfCycle;  // C
  }
  const auto epochs = est::SelectL1(s.obs, est::SystemsOptions{});
  const RawLli raw = RawPhaseLli(s.obs, epochs);
  const double t0 = s.obs.epochs[0].t.SecondsSinceEpoch();
  const gnss::LocalFrame frame(s.where);
  std::vector<TimedPoint> truth_points;
  for (double tau = -1.0; tau <= 23.0; tau += 0.25) {
    Eigen::Vector3d enu = Eigen::Vector3d::Zero();
    if (tau > 4.0) enu.x() = std::min(tau, 12.0) - 4.0;
    if (tau > 12.0) {
      const double th = gnss::DegToRad(20.0) * (tau - 12.0);
      enu.x() = 8.0 + 3.0 * std::sin(th);
      enu.y() = 3.0 * (1.0 - std::cos(th));
    }
    TimedPoint p;
    p.t_s = t0 + tau;
    p.r = frame.EcefFromEnu(enu);
    truth_points.push_back(p);
  }
  const TruthSource truth = TruthSource::Trajectory(truth_points, 1.0, "test drive");
  GnssStatsOptions o = ExactOptions();
  o.dd_settled_age_epochs = 2;
  const GnssStats g = ComputeGnssStats(epochs, s.nav, &truth, o, &raw);
  const SystemStats& st = g.systems.at(0);
  ASSERT_EQ(st.dd_m.count, 28u);
  ASSERT_EQ(st.dd_by_motion.size(), 5u);
  EXPECT_EQ(st.dd_by_motion[0].count, 6u);   // standing
  EXPECT_EQ(st.dd_by_motion[1].count, 8u);   // straight
  EXPECT_EQ(st.dd_by_motion[2].count, 0u);   // turning 2-10 deg/s
  EXPECT_EQ(st.dd_by_motion[3].count, 11u);  // turning 10 deg/s or more
  EXPECT_EQ(st.dd_by_motion[4].count, 3u);   // moving, no previous pair to compare
  EXPECT_EQ(st.arcs_started, 9u);
  EXPECT_EQ(st.arcs_started_half_cycle, 1u);
  EXPECT_EQ(st.half_cycle_kept, 1u);
  EXPECT_EQ(st.half_cycle_cleared, 3u);
  EXPECT_DOUBLE_EQ(st.arcs_started_half_cycle_share, 1.0 / 9.0);
  // the route: 18 pairs with the truth (the gap's is not one), 4 standing; moving at 1 m/s
  // (pairs 5-9) and on the circle's 1 s chord 2 x 3 sin(10 deg) = 1.042 m (pairs 11-19); turning
  // 0 deg/s on pairs 6-9 and 20 deg/s on pairs 12-19 (pairs 5 and 11 have no moving pair before)
  const TruthMotion& tm = g.truth_motion;
  EXPECT_EQ(tm.pairs, 18u);
  EXPECT_DOUBLE_EQ(tm.standing_share, 4.0 / 18.0);
  EXPECT_EQ(tm.speed_mps.count, 14u);
  EXPECT_NEAR(tm.speed_mps.min, 1.0, 1e-3);
  EXPECT_NEAR(tm.speed_mps.max, 6.0 * std::sin(gnss::DegToRad(10.0)), 1e-3);
  EXPECT_EQ(tm.turn_dps.count, 12u);
  EXPECT_NEAR(tm.turn_dps.min, 0.0, 0.05);
  EXPECT_NEAR(tm.turn_dps.max, 20.0, 0.05);
  EXPECT_DOUBLE_EQ(tm.turn_over_10_share, 8.0 / 12.0);
}

}  // namespace
}  // namespace gvo::tools
