// Klobuchar against RTKLIB's unit test (tomojitakasu/RTKLIB test/utest/t_atmos.c,
// utest1; docs/reference_values.md section 1). The algorithm is IS-GPS-200
// 20.3.3.5.2.5.
#include "sensors/gnss/models/ionosphere.h"

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"

namespace gvo::gnss {
namespace {

struct Case {
  double tow, lat, lon, h, az, el, delay_m;
};

TEST(Klobuchar, RtklibReferenceValues) {
  KlobucharParams p;
  p.alpha = {0.2e-7, -0.8e-8, -0.5e-7, 0.1e-6};
  p.beta = {0.2e6, 0.2e6, -0.1e6, -0.1e7};
  p.valid = true;
  const Case cases[] = {
      {176400, 35, 140, 100, 60, 75, 6.73590532099438},  {176400, -80, -170, 1000, 60, 75, 3.56895382197387},
      {176400, 10, 30, 0, 60, 75, 3.80716435655161},     {219600, 35, 140, 100, 60, 75, 5.21796954585452},
      {252000, 35, 140, 100, 60, 75, 5.90190539264777},  {176400, 35, 140, 100, 190, 3, 21.6345415123632},
      {176400, 35, 140, 100, 350, 60, 7.33844278822561}, {176400, 35, 140, 100, 0, 90, 6.58339711400694},
  };
  for (const auto& c : cases) {
    const Geodetic rx{DegToRad(c.lat), DegToRad(c.lon), c.h};
    const KlobucharResult r = KlobucharDelay(p, rx, {DegToRad(c.az), DegToRad(c.el)}, c.tow);
    EXPECT_NEAR(r.delay_s * kSpeedOfLight_mps, c.delay_m, 1e-6) << "lat " << c.lat << " az " << c.az << " el " << c.el;
    EXPECT_GE(r.obliquity, 1.0);
  }
}

TEST(Klobuchar, NightFloorIsFiveNanosecondsTimesObliquity) {
  KlobucharParams p;
  p.alpha = {1e-8, 0, 0, 0};
  p.beta = {72000, 0, 0, 0};
  // local time 02:00 at the pierce point: only the constant night term
  const KlobucharResult r = KlobucharDelay(p, {0.0, 0.0, 0.0}, {0.0, M_PI / 2}, 2 * 3600.0);
  EXPECT_NEAR(r.delay_s, 5e-9 * r.obliquity, 1e-15);
}

}  // namespace
}  // namespace gvo::gnss
