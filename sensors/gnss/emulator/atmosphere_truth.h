// The emulator's "true" atmosphere when it must differ from the estimator's
// models (UNB3m + Niell and Klobuchar, troposphere.h and ionosphere.h), so
// that the estimator meets the shape errors of its models as it does in the
// field. Used by the emulator only (EmulatorOptions::tropo_truth, iono_truth).
//
// Troposphere:
// - surface meteorology from the standard atmosphere (U.S. Standard
//   Atmosphere, 1976, NOAA/NASA/USAF: 1013.25 hPa and 288.15 K at sea level,
//   lapse rate 6.5 K/km, P = P0 (T / T0)^(g0 M / (R* L)) with exponent
//   5.25588) and a relative humidity; saturation water vapour pressure from
//   Buck, "New equations for computing vapor pressure and enhancement
//   factor", J. Appl. Meteor. 20, 1981 (e_s = 6.1121 exp(17.502 t / (240.97 + t)) hPa, t in C);
// - zenith delays of Saastamoinen, "Atmospheric correction for the
//   troposphere and stratosphere in radio ranging of satellites", AGU
//   Geophys. Monogr. 15, 1972: hydrostatic 0.0022768 P / (1 - 0.00266 cos 2 phi
//   - 0.00028 H_km) (Davis et al., Radio Science 20(6), 1985; IERS
//   Conventions 2010, eq. 9.11), wet 0.002277 (1255 / T + 0.05) e;
// - the Global Mapping Function (GMF) of Boehm, Niell, Tregoning and Schuh,
//   "Global Mapping Functions (GMF): A new empirical mapping function based on
//   numerical weather model data", GRL 33, L07304, 2006: the a coefficients
//   from spherical harmonics to degree and order 9 (mean and annual
//   amplitude), b and c fixed, Niell's height correction for the hydrostatic
//   part. The coefficients are those of the IERS Conventions (2010) software
//   (IERS Technical Note 36, ch. 9, routine GMF), whose test case the tests use.
//
// Ionosphere: a vertical TEC field that is not Klobuchar (a smooth day and
// geomagnetic-latitude shape with travelling ionospheric disturbances: plane
// waves of 150-400 km wavelength and 15-60 min period, as medium-scale TIDs
// are; Hernandez-Pajares et al., "Medium-scale traveling ionospheric
// disturbances affecting GPS measurements", J. Geophys. Res. 111, A07S11,
// 2006), mapped with the single-layer (thin shell) model of Schaer,
// "Mapping and predicting the Earth's ionosphere using the Global Positioning
// System", PhD thesis, Bern, 1999 (F = 1 / cos z', sin z' = R / (R + H) sin z),
// and converted at 40.3 / f^2 metres per electron/m^2 (1 TECU = 1e16 el/m^2:
// 0.1624 m at L1; e.g. Hofmann-Wellenhof, Lichtenegger and Wasle, "GNSS",
// Springer 2008, sec. 5.3.2).
#pragma once

#include <string>
#include <vector>

#include "sensors/common/rng.h"
#include "sensors/common/validation.h"
#include "sensors/gnss/models/troposphere.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::gnss {

// Surface meteorology at a site.
struct SurfaceMet {
  double pressure_hpa = 1013.25;
  double temperature_k = 288.15;
  double water_vapour_hpa = 0.0;  // partial pressure of water vapour
};

// Saturation water vapour pressure over water (Buck 1981), hPa.
double SaturationVapourPressureHpa(double temperature_k);
// The standard atmosphere at geometric height h_m (up to 11 km; converted to
// geopotential height) with this relative humidity in [0, 1].
SurfaceMet StandardAtmosphere(double h_m, double relative_humidity);
// Saastamoinen zenith hydrostatic and wet delays, m.
ZenithDelays SaastamoinenZenithDelays(const SurfaceMet& met, double lat_rad, double h_m);

// The GMF coefficients of a site and day (they do not depend on elevation).
struct GmfCoefficients {
  double ah = 0.0, bh = 0.0029, ch = 0.062;  // hydrostatic
  double aw = 0.0, bw = 0.00146, cw = 0.04391;  // wet
  double h_km = 0.0;                          // for the height correction
};
GmfCoefficients GmfAt(double lat_rad, double lon_rad, double h_m, double mjd);
MappingFactors GmfMapping(const GmfCoefficients& c, double el_rad);
// Both at once: GMF hydrostatic and wet mapping factors.
MappingFactors GlobalMappingFunction(double el_rad, double lat_rad, double lon_rad, double h_m, double mjd);

// Metres of L1 group delay per TEC unit (1e16 electrons/m^2): 40.3e16 / f_L1^2.
double IonoL1MetresPerTecu();

// The ionospheric pierce point of a thin shell at shell_height_m above a
// sphere of radius 6371 km, by intersecting the line of sight with it, and
// the slant factor there (1 / cos of the zenith angle at the shell).
struct ThinShellPierce {
  double lat_rad = 0.0, lon_rad = 0.0;
  double obliquity = 1.0;
};
ThinShellPierce ThinShellPiercePoint(const Geodetic& rx, const AzEl& azel, double shell_height_m);

struct TecFieldOptions {
  double vtec_day_tecu = 20.0;     // vertical TEC at the geomagnetic equator at the daily peak, TECU
  double vtec_night_tecu = 4.0;    // and at its night minimum (<= day), TECU
  double peak_local_time_h = 14.0; // local (solar) time of the daily peak, h
  double shell_height_m = 350e3;   // thin-shell height, m
  double tid_fraction = 0.03;      // RMS of the travelling disturbances, share of the vertical TEC
  // The ranges, each key by its scenario name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

// VTEC(lat_m, LT) = (0.3 + 0.7 cos^2 lat_m) (night + (day - night) (1 + cos(2 pi (LT - peak) / 24 h)) / 2)
// x (1 + TIDs), lat_m the dipole geomagnetic latitude (IGRF-13 2020 pole,
// 80.65 N 72.68 W; Alken et al., Earth Planets Space 73, 2021) and LT the
// solar local time of the pierce point (UT + longitude / 15 degrees; GPS time
// is taken as UT). The TIDs are three plane waves with amplitudes summing in
// power to tid_fraction^2, drawn once from rng.
class TecField {
 public:
  TecField() = default;
  TecField(const TecFieldOptions& opt, Rng* rng);
  // Vertical TEC at a pierce point at GPS time t_s (seconds since the GPS epoch), TECU.
  double VerticalTecu(double lat_rad, double lon_rad, double t_s) const;
  // L1 slant group delay from a receiver towards azel at t_s, m.
  double SlantDelayL1M(const Geodetic& rx, const AzEl& azel, double t_s) const;

 private:
  struct Wave {
    double k_east = 0.0, k_north = 0.0;  // rad/m
    double omega = 0.0;                   // rad/s
    double phase = 0.0, amp = 0.0;
  };
  TecFieldOptions opt_;
  std::vector<Wave> waves_;
};

}  // namespace gvo::gnss
