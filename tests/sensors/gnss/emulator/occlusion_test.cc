#include "sensors/gnss/emulator/occlusion.h"

#include <gtest/gtest.h>

#include "sensors/gnss/wgs84.h"

namespace gvo::gnss {
namespace {

TEST(SectorOcclusion, BlocksInsideSectorsBelowTheirElevation) {
  const SectorOcclusion occ({{90.0, 180.0, 40.0}, {350.0, 10.0, 20.0}});  // east-south wall; a wrap through north
  EXPECT_TRUE(occ.IsBlockedAzEl(120.0, 30.0));
  EXPECT_FALSE(occ.IsBlockedAzEl(120.0, 45.0));
  EXPECT_FALSE(occ.IsBlockedAzEl(200.0, 5.0));
  EXPECT_TRUE(occ.IsBlockedAzEl(355.0, 10.0));
  EXPECT_TRUE(occ.IsBlockedAzEl(5.0, 10.0));
  EXPECT_FALSE(occ.IsBlockedAzEl(15.0, 10.0));
  // the ECEF form agrees: a line of sight to the south-east at 30 degrees elevation
  const LocalFrame f({DegToRad(43.782), DegToRad(-79.466), 150.0});
  const Eigen::Vector3d u_enu = EnuUnitVector({DegToRad(135.0), DegToRad(30.0)});
  EXPECT_TRUE(occ.IsBlocked(GpsTime(), f.r_origin_ecef(), f.C_ge().transpose() * u_enu));
  const Eigen::Vector3d u_hi = EnuUnitVector({DegToRad(135.0), DegToRad(50.0)});
  EXPECT_FALSE(occ.IsBlocked(GpsTime(), f.r_origin_ecef(), f.C_ge().transpose() * u_hi));
}

}  // namespace
}  // namespace gvo::gnss
