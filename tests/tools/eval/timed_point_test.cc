// The one interpolation of timed samples: on a sample within 1 us, linear between samples, and
// neither outside the span or across a gap.
#include "tools/eval/timed_point.h"

#include <gtest/gtest.h>

namespace gvo::tools {
namespace {

std::vector<TimedPoint> Samples() {
  // 0 s, 1 s, 2 s, then a 5 s gap to 7 s
  return {{0.0, {0, 0, 0}}, {1.0, {1, 0, 0}}, {2.0, {2, 2, 0}}, {7.0, {7, 2, 5}}};
}

TEST(TimedPoint, LocatesOnBetweenOutsideAndInGaps) {
  const auto p = Samples();
  EXPECT_EQ(LocateTime(p, -0.5, 2.0).kind, TimeLocation::kOutside);
  EXPECT_EQ(LocateTime(p, 7.1, 2.0).kind, TimeLocation::kOutside);
  EXPECT_EQ(LocateTime({}, 1.0, 2.0).kind, TimeLocation::kOutside);
  TimeLocation at = LocateTime(p, 1.0 + 0.5e-6, 2.0);
  EXPECT_EQ(at.kind, TimeLocation::kAt);
  EXPECT_EQ(at.k, 1u);
  at = LocateTime(p, 2.0 - 0.5e-6, 2.0);
  EXPECT_EQ(at.kind, TimeLocation::kAt);
  EXPECT_EQ(at.k, 2u);
  at = LocateTime(p, -0.5e-6, 2.0);  // just before the first sample: that sample
  EXPECT_EQ(at.kind, TimeLocation::kAt);
  EXPECT_EQ(at.k, 0u);
  const TimeLocation between = LocateTime(p, 1.25, 2.0);
  EXPECT_EQ(between.kind, TimeLocation::kBetween);
  EXPECT_EQ(between.k, 1u);
  const TimeLocation gap = LocateTime(p, 3.0, 2.0);
  EXPECT_EQ(gap.kind, TimeLocation::kInGap);
  EXPECT_EQ(gap.k, 2u);
  EXPECT_EQ(LocateTime(p, 3.0, 5.0).kind, TimeLocation::kBetween);  // a gap of exactly max_gap_s is bridged
}

TEST(TimedPoint, InterpolatesLinearly) {
  const auto p = Samples();
  Eigen::Vector3d r;
  ASSERT_TRUE(PositionAtTime(p, 1.25, 2.0, &r));
  EXPECT_NEAR((r - Eigen::Vector3d(1.25, 0.5, 0.0)).norm(), 0.0, 1e-15);
  ASSERT_TRUE(PositionAtTime(p, 2.0, 2.0, &r));
  EXPECT_EQ(r, Eigen::Vector3d(2, 2, 0));
  r = Eigen::Vector3d::Constant(9.0);
  EXPECT_FALSE(PositionAtTime(p, 4.0, 2.0, &r));
  EXPECT_FALSE(PositionAtTime(p, 8.0, 2.0, &r));
  EXPECT_EQ(r, Eigen::Vector3d::Constant(9.0));
  ASSERT_TRUE(PositionAtTime(p, 4.5, 5.0, &r));
  EXPECT_NEAR((r - Eigen::Vector3d(4.5, 2.0, 2.5)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace gvo::tools
