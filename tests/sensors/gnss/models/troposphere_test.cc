// Troposphere against published values (docs/reference_values.md section 2):
// - UNB3m total slant delays from the UNB3m_pack test output tunb3m_.txt
//   (Leandro, Santos and Langley 2006), printed to 1 mm;
// - Niell mapping functions from RTKLIB's unit test (test/utest/t_atmos.c,
//   utest4, tropmapf with the NMF), which uses the ellipsoidal height and a
//   fractional day of year.
#include "sensors/gnss/models/troposphere.h"

#include <gtest/gtest.h>

#include "sensors/gnss/wgs84.h"

namespace gvo::gnss {
namespace {

struct Unb3mCase {
  double lat, h, doy, el, delay_m;
};

TEST(Unb3m, PublishedTestOutput) {
  const Unb3mCase cases[] = {
      {0, 0, 1, 30, 5.154},      {0, 0, 1, 90, 2.586},     {30, 0, 1, 30, 4.921},
      {30, 0, 201, 60, 2.971},   {30, 500, 201, 30, 4.760}, {30, 1000, 301, 90, 2.184},
      {60, 500, 101, 60, 2.546}, {60, 1000, 201, 90, 2.129}, {90, 0, 201, 30, 4.800},
  };
  for (const auto& c : cases) {
    const double d = SlantTroposphereDelay(DegToRad(c.el), DegToRad(c.lat), c.h, c.doy);
    EXPECT_NEAR(d, c.delay_m, 1.5e-3) << "lat " << c.lat << " h " << c.h << " doy " << c.doy << " el " << c.el;
  }
}

TEST(Unb3m, SouthernHemisphereIsHalfAYearShifted) {
  const ZenithDelays n = Unb3mZenithDelays(DegToRad(45), 0, 28);
  const ZenithDelays s = Unb3mZenithDelays(DegToRad(-45), 0, 28 + 182.625);
  EXPECT_NEAR(n.hydrostatic_m, s.hydrostatic_m, 1e-9);
  EXPECT_NEAR(n.wet_m, s.wet_m, 1e-9);
  EXPECT_GT(n.hydrostatic_m, 2.2);
  EXPECT_LT(n.hydrostatic_m, 2.4);
}

struct NiellCase {
  double doy, lat, h, el, mh, mw;
};

TEST(Niell, RtklibReferenceValues) {
  const NiellCase cases[] = {
      {16.25, 35, 100, 75, 1.035184526466435, 1.035233787448654},
      {16.25, 35, 100, 3, 14.643271711748200, 16.455045694559484},
      {16.25, 35, 100, 60, 1.154226397147367, 1.154481126139610},
      {16.25, 35, 100, 90, 1.0, 1.0},
      {16.25, -80, 1000, 75, 1.035186155749051, 1.035230548304367},
      {16.25, 10, 0, 75, 1.035181919429758, 1.035233200318210},
  };
  for (const auto& c : cases) {
    const MappingFactors m = NiellMapping(DegToRad(c.el), DegToRad(c.lat), c.h, c.doy);
    EXPECT_NEAR(m.hydrostatic, c.mh, 1e-9) << "el " << c.el << " lat " << c.lat;
    EXPECT_NEAR(m.wet, c.mw, 1e-9) << "el " << c.el << " lat " << c.lat;
  }
}

}  // namespace
}  // namespace gvo::gnss
