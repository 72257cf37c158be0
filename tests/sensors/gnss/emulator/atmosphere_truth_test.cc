// The emulator's own atmosphere (atmosphere_truth.h) against published
// reference values. None of these tests calls the estimator's models.
#include "sensors/gnss/emulator/atmosphere_truth.h"

#include <cmath>

#include <gtest/gtest.h>

namespace gvo::gnss {
namespace {

// IERS Conventions (2010) software, routine GMF, its documented test case
// (NRAO, Green Bank): MJD 55055, lat 0.6708665767 rad, lon -1.393397187 rad,
// height 844.715 m, zenith distance 1.278564131 rad ->
// GMFH = 3.425245519339138678, GMFW = 3.449589116182419257.
TEST(GlobalMappingFunction, IersConventionsTestCase) {
  const double zd = 1.278564131;
  const MappingFactors m = GlobalMappingFunction(M_PI / 2 - zd, 0.6708665767, -1.393397187, 844.715, 55055.0);
  EXPECT_NEAR(m.hydrostatic, 3.425245519339138678, 1e-9);
  EXPECT_NEAR(m.wet, 3.449589116182419257, 1e-9);
}

TEST(GlobalMappingFunction, IsOneAtZenithAndGrowsTowardsTheHorizon) {
  const GmfCoefficients c = GmfAt(DegToRad(43.8), DegToRad(-79.5), 150.0, 59184.0);
  const MappingFactors z = GmfMapping(c, M_PI / 2);
  EXPECT_NEAR(z.hydrostatic, 1.0, 1e-12);
  EXPECT_NEAR(z.wet, 1.0, 1e-12);
  double prev = 1.0;
  for (double el = 80; el >= 3; el -= 1) {
    const double m = GmfMapping(c, DegToRad(el)).hydrostatic;
    ASSERT_GT(m, prev);
    prev = m;
  }
  // near 1 / sin(el) at 30 degrees (a flat atmosphere), within 0.5 %
  EXPECT_NEAR(GmfMapping(c, DegToRad(30)).hydrostatic, 2.0, 0.01);
}

// U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562), Table I, geometric
// altitudes 1000, 2000 and 5000 m: 281.651 K / 898.76 hPa, 275.154 K / 795.01
// hPa, 255.676 K / 540.48 hPa.
TEST(StandardAtmosphere, UsStandardAtmosphere1976Table) {
  const double h[] = {0.0, 1000.0, 2000.0, 5000.0};
  const double t[] = {288.15, 281.651, 275.154, 255.676};
  const double p[] = {1013.25, 898.76, 795.01, 540.48};
  for (int i = 0; i < 4; ++i) {
    const SurfaceMet m = StandardAtmosphere(h[i], 0.0);
    EXPECT_NEAR(m.temperature_k, t[i], 0.01) << h[i];
    EXPECT_NEAR(m.pressure_hpa, p[i], 0.05) << h[i];
    EXPECT_EQ(m.water_vapour_hpa, 0.0);
  }
}

// Saturation vapour pressure over water: CRC Handbook of Chemistry and
// Physics ("Vapor pressure of water from 0 to 370 C"): 0.61121 kPa at 0 C,
// 2.3393 kPa at 20 C, 4.2470 kPa at 30 C.
TEST(StandardAtmosphere, SaturationVapourPressureTable) {
  EXPECT_NEAR(SaturationVapourPressureHpa(273.15), 6.1121, 0.005);
  EXPECT_NEAR(SaturationVapourPressureHpa(293.15), 23.393, 0.05);
  EXPECT_NEAR(SaturationVapourPressureHpa(303.15), 42.470, 0.1);
  EXPECT_NEAR(StandardAtmosphere(0.0, 0.5).water_vapour_hpa, 0.5 * SaturationVapourPressureHpa(288.15), 1e-12);
}

// Saastamoinen hydrostatic delay: Davis et al. (1985), IERS Conventions
// (2010) eq. 9.11: (0.0022768 +- 0.0000005) m/hPa x P / f(phi, H), f = 1 at
// 45 degrees and sea level, so 2.3070 m at 1013.25 hPa; at the equator f =
// 0.99734, at the poles 1.00266.
TEST(Saastamoinen, HydrostaticZenithDelay) {
  SurfaceMet met;
  met.pressure_hpa = 1013.25;
  EXPECT_NEAR(SaastamoinenZenithDelays(met, DegToRad(45), 0.0).hydrostatic_m, 2.3070, 0.0006);
  EXPECT_NEAR(SaastamoinenZenithDelays(met, 0.0, 0.0).hydrostatic_m, 2.3070 / 0.99734, 0.0006);
  EXPECT_NEAR(SaastamoinenZenithDelays(met, DegToRad(90), 0.0).hydrostatic_m, 2.3070 / 1.00266, 0.0006);
}

// Saastamoinen (1972) wet delay, 0.002277 (1255 / T + 0.05) e: with e = 0 there
// is none, and for T = 288.15 K it is 10.04 mm per hPa of water vapour.
TEST(Saastamoinen, WetZenithDelay) {
  SurfaceMet met;
  met.temperature_k = 288.15;
  met.water_vapour_hpa = 0.0;
  EXPECT_EQ(SaastamoinenZenithDelays(met, 0.5, 0.0).wet_m, 0.0);
  met.water_vapour_hpa = 10.0;
  EXPECT_NEAR(SaastamoinenZenithDelays(met, 0.5, 0.0).wet_m, 0.1004, 0.0002);
}

// 1 TECU delays L1 by 40.3e16 / f^2 = 0.1624 m (Hofmann-Wellenhof et al.,
// "GNSS", 2008, sec. 5.3.2: "1 TECU corresponds to 0.16 m at L1").
TEST(Ionosphere, MetresPerTecuAtL1) { EXPECT_NEAR(IonoL1MetresPerTecu(), 0.16237, 5e-5); }

// The single-layer mapping (Schaer 1999, eq. 2.4): F = 1 / sqrt(1 - (R cos e
// / (R + H))^2), R = 6371 km, and the pierce point's spherical offset
// psi = pi/2 - e - asin(R cos e / (R + H)), lat = asin(sin phi cos psi + cos
// phi sin psi cos A). ThinShellPiercePoint intersects the ray with the sphere
// instead, so the two routes check each other.
TEST(Ionosphere, ThinShellObliquityAndPiercePoint) {
  const double R = 6371e3;
  for (double H : {350e3, 450e3})
    for (double el_deg : {5.0, 10.0, 30.0, 60.0, 90.0})
      for (double az_deg : {0.0, 75.0, 200.0}) {
        Geodetic rx;
        rx.lat_rad = DegToRad(22.3);
        rx.lon_rad = DegToRad(114.18);
        const double e = DegToRad(el_deg), A = DegToRad(az_deg);
        const ThinShellPierce p = ThinShellPiercePoint(rx, {A, e}, H);
        const double s = R * std::cos(e) / (R + H);
        EXPECT_NEAR(p.obliquity, 1.0 / std::sqrt(1.0 - s * s), 1e-9) << H << " " << el_deg;
        const double psi = M_PI / 2 - e - std::asin(s);
        const double lat = std::asin(std::sin(rx.lat_rad) * std::cos(psi) +
                                     std::cos(rx.lat_rad) * std::sin(psi) * std::cos(A));
        const double lon = rx.lon_rad + std::asin(std::sin(psi) * std::sin(A) / std::cos(lat));
        EXPECT_NEAR(p.lat_rad, lat, 1e-9);
        EXPECT_NEAR(p.lon_rad, lon, 1e-9);
      }
  // at 350 km and 10 degrees the slant factor is 2.79
  Geodetic rx;
  EXPECT_NEAR(ThinShellPiercePoint(rx, {0.0, DegToRad(10)}, 350e3).obliquity, 2.789, 0.002);
}

TEST(TecField, DayShapeAndDisturbances) {
  TecFieldOptions o;
  o.tid_fraction = 0.0;
  Rng rng(1);
  const TecField calm(o, &rng);
  // on the dipole's geomagnetic equator (90 degrees from the pole: 9.35 N on
  // the pole's antimeridian) the peak and minimum are the configured values
  const double lat_eq = DegToRad(90.0 - 80.65), lon_eq = DegToRad(-72.68 + 180.0);
  const double lt_peak_s = (14.0 - RadToDeg(lon_eq) / 15.0) * 3600.0 + 86400.0 * 100;
  EXPECT_NEAR(calm.VerticalTecu(lat_eq, lon_eq, lt_peak_s), o.vtec_day_tecu, 1e-9);
  EXPECT_NEAR(calm.VerticalTecu(lat_eq, lon_eq, lt_peak_s + 43200.0), o.vtec_night_tecu, 1e-9);
  // disturbances: relative RMS near tid_fraction, and smooth over a second
  o.tid_fraction = 0.05;
  double s2 = 0.0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Rng r(seed);
    const TecField f(o, &r);
    for (double t = 0; t < 86400; t += 600) {
      const double rel = f.VerticalTecu(lat_eq, lon_eq, t) / calm.VerticalTecu(lat_eq, lon_eq, t) - 1.0;
      s2 += rel * rel;
      ++n;
      ASSERT_LT(std::fabs(f.VerticalTecu(lat_eq, lon_eq, t + 1) - f.VerticalTecu(lat_eq, lon_eq, t)), 0.02);
    }
  }
  EXPECT_NEAR(std::sqrt(s2 / n), 0.05, 0.01);
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.vtec_night_tecu = 30.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("vtec_night_tecu"), std::string::npos);
}

}  // namespace
}  // namespace gvo::gnss
