#include "sensors/gnss/emulator/atmosphere_truth.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/constants.h"

namespace gvo::gnss {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEarthRadiusSphere_m = 6371e3;

// GMF coefficients (Boehm et al. 2006, as tabulated in the IERS Conventions
// 2010 software, routine GMF): spherical harmonic coefficients, in units of
// 1e-5, of the hydrostatic (h) and wet (w) a coefficient, mean and annual
// amplitude, cosine (A) and sine (B) terms, ordered n = 0..9, m = 0..n.
constexpr double kAhMean[55] = {
    +1.2517e+02, +8.503e-01, +6.936e-02, -6.760e+00, +1.771e-01,
    +1.130e-02, +5.963e-01, +1.808e-02, +2.801e-03, -1.414e-03,
    -1.212e+00, +9.300e-02, +3.683e-03, +1.095e-03, +4.671e-05,
    +3.959e-01, -3.867e-02, +5.413e-03, -5.289e-04, +3.229e-04,
    +2.067e-05, +3.000e-01, +2.031e-02, +5.900e-03, +4.573e-04,
    -7.619e-05, +2.327e-06, +3.845e-06, +1.182e-01, +1.158e-02,
    +5.445e-03, +6.219e-05, +4.204e-06, -2.093e-06, +1.540e-07,
    -4.280e-08, -4.751e-01, -3.490e-02, +1.758e-03, +4.019e-04,
    -2.799e-06, -1.287e-06, +5.468e-07, +7.580e-08, -6.300e-09,
    -1.160e-01, +8.301e-03, +8.771e-04, +9.955e-05, -1.718e-06,
    -2.012e-06, +1.170e-08, +1.790e-08, -1.300e-09, +1.000e-10};
constexpr double kBhMean[55] = {
    +0.000e+00, +0.000e+00, +3.249e-02, +0.000e+00, +3.324e-02,
    +1.850e-02, +0.000e+00, -1.115e-01, +2.519e-02, +4.923e-03,
    +0.000e+00, +2.737e-02, +1.595e-02, -7.332e-04, +1.933e-04,
    +0.000e+00, -4.796e-02, +6.381e-03, -1.599e-04, -3.685e-04,
    +1.815e-05, +0.000e+00, +7.033e-02, +2.426e-03, -1.111e-03,
    -1.357e-04, -7.828e-06, +2.547e-06, +0.000e+00, +5.779e-03,
    +3.133e-03, -5.312e-04, -2.028e-05, +2.323e-07, -9.100e-08,
    -1.650e-08, +0.000e+00, +3.688e-02, -8.638e-04, -8.514e-05,
    -2.828e-05, +5.403e-07, +4.390e-07, +1.350e-08, +1.800e-09,
    +0.000e+00, -2.736e-02, -2.977e-04, +8.113e-05, +2.329e-07,
    +8.451e-07, +4.490e-08, -8.100e-09, -1.500e-09, +2.000e-10};
constexpr double kAhAmp[55] = {
    -2.738e-01, -2.837e+00, +1.298e-02, -3.588e-01, +2.413e-02,
    +3.427e-02, -7.624e-01, +7.272e-02, +2.160e-02, -3.385e-03,
    +4.424e-01, +3.722e-02, +2.195e-02, -1.503e-03, +2.426e-04,
    +3.013e-01, +5.762e-02, +1.019e-02, -4.476e-04, +6.790e-05,
    +3.227e-05, +3.123e-01, -3.535e-02, +4.840e-03, +3.025e-06,
    -4.363e-05, +2.854e-07, -1.286e-06, -6.725e-01, -3.730e-02,
    +8.964e-04, +1.399e-04, -3.990e-06, +7.431e-06, -2.796e-07,
    -1.601e-07, +4.068e-02, -1.352e-02, +7.282e-04, +9.594e-05,
    +2.070e-06, -9.620e-08, -2.742e-07, -6.370e-08, -6.300e-09,
    +8.625e-02, -5.971e-03, +4.705e-04, +2.335e-05, +4.226e-06,
    +2.475e-07, -8.850e-08, -3.600e-08, -2.900e-09, +0.000e+00};
constexpr double kBhAmp[55] = {
    +0.000e+00, +0.000e+00, -1.136e-01, +0.000e+00, -1.868e-01,
    -1.399e-02, +0.000e+00, -1.043e-01, +1.175e-02, -2.240e-03,
    +0.000e+00, -3.222e-02, +1.333e-02, -2.647e-03, -2.316e-05,
    +0.000e+00, +5.339e-02, +1.107e-02, -3.116e-03, -1.079e-04,
    -1.299e-05, +0.000e+00, +4.861e-03, +8.891e-03, -6.448e-04,
    -1.279e-05, +6.358e-06, -1.417e-07, +0.000e+00, +3.041e-02,
    +1.150e-03, -8.743e-04, -2.781e-05, +6.367e-07, -1.140e-08,
    -4.200e-08, +0.000e+00, -2.982e-02, -3.000e-03, +1.394e-05,
    -3.290e-05, -1.705e-07, +7.440e-08, +2.720e-08, -6.600e-09,
    +0.000e+00, +1.236e-02, -9.981e-04, -3.792e-05, -1.355e-05,
    +1.162e-06, -1.789e-07, +1.470e-08, -2.400e-09, -4.000e-10};
constexpr double kAwMean[55] = {
    +5.640e+01, +1.555e+00, -1.011e+00, -3.975e+00, +3.171e-02,
    +1.065e-01, +6.175e-01, +1.376e-01, +4.229e-02, +3.028e-03,
    +1.688e+00, -1.692e-01, +5.478e-02, +2.473e-02, +6.059e-04,
    +2.278e+00, +6.614e-03, -3.505e-04, -6.697e-03, +8.402e-04,
    +7.033e-04, -3.236e+00, +2.184e-01, -4.611e-02, -1.613e-02,
    -1.604e-03, +5.420e-05, +7.922e-05, -2.711e-01, -4.406e-01,
    -3.376e-02, -2.801e-03, -4.090e-04, -2.056e-05, +6.894e-06,
    +2.317e-06, +1.941e+00, -2.562e-01, +1.598e-02, +5.449e-03,
    +3.544e-04, +1.148e-05, +7.503e-06, -5.667e-07, -3.660e-08,
    +8.683e-01, -5.931e-02, -1.864e-03, -1.277e-04, +2.029e-04,
    +1.269e-05, +1.629e-06, +9.660e-08, -1.015e-07, -5.000e-10};
constexpr double kBwMean[55] = {
    +0.000e+00, +0.000e+00, +2.592e-01, +0.000e+00, +2.974e-02,
    -5.471e-01, +0.000e+00, -5.926e-01, -1.030e-01, -1.567e-02,
    +0.000e+00, +1.710e-01, +9.025e-02, +2.689e-02, +2.243e-03,
    +0.000e+00, +3.439e-01, +2.402e-02, +5.410e-03, +1.601e-03,
    +9.669e-05, +0.000e+00, +9.502e-02, -3.063e-02, -1.055e-03,
    -1.067e-04, -1.130e-04, +2.124e-05, +0.000e+00, -3.129e-01,
    +8.463e-03, +2.253e-04, +7.413e-05, -9.376e-05, -1.606e-06,
    +2.060e-06, +0.000e+00, +2.739e-01, +1.167e-03, -2.246e-05,
    -1.287e-04, -2.438e-05, -7.561e-07, +1.158e-06, +4.950e-08,
    +0.000e+00, -1.344e-01, +5.342e-03, +3.775e-04, -6.756e-05,
    -1.686e-06, -1.184e-06, +2.768e-07, +2.730e-08, +5.700e-09};
constexpr double kAwAmp[55] = {
    +1.023e-01, -2.695e+00, +3.417e-01, -1.405e-01, +3.175e-01,
    +2.116e-01, +3.536e+00, -1.505e-01, -1.660e-02, +2.967e-02,
    +3.819e-01, -1.695e-01, -7.444e-02, +7.409e-03, -6.262e-03,
    -1.836e+00, -1.759e-02, -6.256e-02, -2.371e-03, +7.947e-04,
    +1.501e-04, -8.603e-01, -1.360e-01, -3.629e-02, -3.706e-03,
    -2.976e-04, +1.857e-05, +3.021e-05, +2.248e+00, -1.178e-01,
    +1.255e-02, +1.134e-03, -2.161e-04, -5.817e-06, +8.836e-07,
    -1.769e-07, +7.313e-01, -1.188e-01, +1.145e-02, +1.011e-03,
    +1.083e-04, +2.570e-06, -2.140e-06, -5.710e-08, +2.000e-08,
    -1.632e+00, -6.948e-03, -3.893e-03, +8.592e-04, +7.577e-05,
    +4.539e-06, -3.852e-07, -2.213e-07, -1.370e-08, +5.800e-09};
constexpr double kBwAmp[55] = {
    +0.000e+00, +0.000e+00, -8.865e-02, +0.000e+00, -4.309e-01,
    +6.340e-02, +0.000e+00, +1.162e-01, +6.176e-02, -4.234e-03,
    +0.000e+00, +2.530e-01, +4.017e-02, -6.204e-03, +4.977e-03,
    +0.000e+00, -1.737e-01, -5.638e-03, +1.488e-04, +4.857e-04,
    -1.809e-04, +0.000e+00, -1.514e-01, -1.685e-02, +5.333e-03,
    -7.611e-05, +2.394e-05, +8.195e-06, +0.000e+00, +9.326e-02,
    -1.275e-02, -3.071e-04, +5.374e-05, -3.391e-05, -7.436e-06,
    +6.747e-07, +0.000e+00, -8.637e-02, -3.807e-03, -6.833e-04,
    -3.861e-05, -2.268e-05, +1.454e-06, +3.860e-07, -1.068e-07,
    +0.000e+00, -2.658e-02, -1.947e-03, +7.131e-04, -3.506e-05,
    +1.885e-07, +5.792e-07, +3.990e-08, +2.000e-08, -5.700e-09};

// Continued-fraction form of Marini (1972) normalised to 1 at zenith (Herring 1992).
double Marini(double sin_el, double a, double b, double c) {
  return (1.0 + a / (1.0 + b / (1.0 + c))) / (sin_el + a / (sin_el + b / (sin_el + c)));
}

}  // namespace

double SaturationVapourPressureHpa(double temperature_k) {
  const double t = temperature_k - 273.15;
  return 6.1121 * std::exp(17.502 * t / (240.97 + t));
}

SurfaceMet StandardAtmosphere(double h_m, double relative_humidity) {
  SurfaceMet m;
  // geometric height to geopotential height (r0 = 6356766 m, the 1976 standard's)
  const double z = std::min(std::max(h_m, -500.0), 11000.0);
  const double h = 6356766.0 * z / (6356766.0 + z);
  m.temperature_k = 288.15 - 0.0065 * h;
  m.pressure_hpa = 1013.25 * std::pow(m.temperature_k / 288.15, 5.25588);
  m.water_vapour_hpa = relative_humidity * SaturationVapourPressureHpa(m.temperature_k);
  return m;
}

ZenithDelays SaastamoinenZenithDelays(const SurfaceMet& met, double lat_rad, double h_m) {
  ZenithDelays z;
  const double f = 1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * h_m / 1000.0;
  z.hydrostatic_m = 0.0022768 * met.pressure_hpa / f;
  z.wet_m = 0.002277 * (1255.0 / met.temperature_k + 0.05) * met.water_vapour_hpa;
  return z;
}

GmfCoefficients GmfAt(double lat_rad, double lon_rad, double h_m, double mjd) {
  // unnormalised associated Legendre functions P_nm(sin lat), no Condon-Shortley
  // phase (Heiskanen and Moritz, "Physical Geodesy", 1967, eq. 1-62), by the
  // usual recursions in n
  const double t = std::sin(lat_rad), u = std::sqrt(std::max(0.0, 1.0 - t * t));
  double P[10][10] = {};
  P[0][0] = 1.0;
  for (int m = 1; m <= 9; ++m) P[m][m] = (2 * m - 1) * u * P[m - 1][m - 1];
  for (int m = 0; m <= 8; ++m) P[m + 1][m] = (2 * m + 1) * t * P[m][m];
  for (int m = 0; m <= 9; ++m)
    for (int n = m + 2; n <= 9; ++n) P[n][m] = ((2 * n - 1) * t * P[n - 1][m] - (n + m - 1) * P[n - 2][m]) / (n - m);
  double ahm = 0, aha = 0, awm = 0, awa = 0;
  int i = 0;
  for (int n = 0; n <= 9; ++n)
    for (int m = 0; m <= n; ++m, ++i) {
      const double a = P[n][m] * std::cos(m * lon_rad), b = P[n][m] * std::sin(m * lon_rad);
      ahm += kAhMean[i] * a + kBhMean[i] * b;
      aha += kAhAmp[i] * a + kBhAmp[i] * b;
      awm += kAwMean[i] * a + kBwMean[i] * b;
      awa += kAwAmp[i] * a + kBwAmp[i] * b;
    }
  // day of year counted from 28 January (Niell 1996)
  const double doy = mjd - 44239.0 + 1.0 - 28.0;
  const double season = std::cos(doy / 365.25 * 2.0 * kPi);
  GmfCoefficients c;
  c.ah = (ahm + aha * season) * 1e-5;
  c.aw = (awm + awa * season) * 1e-5;
  const bool south = lat_rad < 0.0;
  const double c11 = south ? 0.007 : 0.005, c10 = south ? 0.002 : 0.001;
  c.ch = 0.062 + ((std::cos(doy / 365.25 * 2.0 * kPi + (south ? kPi : 0.0)) + 1.0) * c11 / 2.0 + c10) *
                     (1.0 - std::cos(lat_rad));
  c.h_km = h_m / 1000.0;
  return c;
}

MappingFactors GmfMapping(const GmfCoefficients& c, double el_rad) {
  const double s = std::sin(el_rad);
  MappingFactors m;
  // Niell's (1996) height correction of the hydrostatic part
  const double dm = 1.0 / s - Marini(s, 2.53e-5, 5.49e-3, 1.14e-3);
  m.hydrostatic = Marini(s, c.ah, c.bh, c.ch) + dm * c.h_km;
  m.wet = Marini(s, c.aw, c.bw, c.cw);
  return m;
}

MappingFactors GlobalMappingFunction(double el_rad, double lat_rad, double lon_rad, double h_m, double mjd) {
  return GmfMapping(GmfAt(lat_rad, lon_rad, h_m, mjd), el_rad);
}

double IonoL1MetresPerTecu() { return 40.3e16 / (kFreqL1_hz * kFreqL1_hz); }

ThinShellPierce ThinShellPiercePoint(const Geodetic& rx, const AzEl& azel, double shell_height_m) {
  // a spherical Earth: the receiver on the radius through its latitude and longitude
  const double sl = std::sin(rx.lat_rad), cl = std::cos(rx.lat_rad);
  const double so = std::sin(rx.lon_rad), co = std::cos(rx.lon_rad);
  const Eigen::Vector3d up(cl * co, cl * so, sl), east(-so, co, 0.0), north(-sl * co, -sl * so, cl);
  const double ce = std::cos(azel.el_rad);
  const Eigen::Vector3d d =
      ce * std::sin(azel.az_rad) * east + ce * std::cos(azel.az_rad) * north + std::sin(azel.el_rad) * up;
  const Eigen::Vector3d r0 = (kEarthRadiusSphere_m + rx.h_m) * up;
  const double rs = kEarthRadiusSphere_m + shell_height_m;
  const double b = r0.dot(d);
  const double s = -b + std::sqrt(std::max(0.0, b * b - r0.squaredNorm() + rs * rs));
  const Eigen::Vector3d p = r0 + s * d;
  ThinShellPierce out;
  out.lat_rad = std::asin(p.z() / p.norm());
  out.lon_rad = std::atan2(p.y(), p.x());
  out.obliquity = 1.0 / std::max(1e-6, p.normalized().dot(d));
  return out;
}

void TecFieldOptions::Check(Checker c) const {
  c.Range("vtec_day_tecu", vtec_day_tecu, "[0, 300]");
  c.Range("vtec_night_tecu", vtec_night_tecu, "[0, 300]");
  c.Require("vtec_night_tecu", vtec_night_tecu <= vtec_day_tecu, "expected at most vtec_day_tecu");
  c.Range("peak_local_time_h", peak_local_time_h, "[0, 24]");
  c.Range("shell_height_km", shell_height_m / 1000.0, "[100, 1000]");
  c.Range("tid_fraction", tid_fraction, "[0, 0.5]");
}

bool TecFieldOptions::IsValid(std::string* why) const { return IsValidBy(*this, "", why); }

TecField::TecField(const TecFieldOptions& opt, Rng* rng) : opt_(opt) {
  constexpr int kWaves = 3;
  for (int k = 0; k < kWaves; ++k) {
    Wave w;
    const double wavelength_m = std::exp(rng->Uniform(std::log(150e3), std::log(400e3)));
    const double period_s = std::exp(rng->Uniform(std::log(900.0), std::log(3600.0)));
    const double heading = rng->Uniform(0.0, 2.0 * kPi);  // direction of travel, from north
    const double kk = 2.0 * kPi / wavelength_m;
    w.k_east = kk * std::sin(heading);
    w.k_north = kk * std::cos(heading);
    w.omega = 2.0 * kPi / period_s;
    w.phase = rng->Uniform(0.0, 2.0 * kPi);
    w.amp = opt.tid_fraction * std::sqrt(2.0 / kWaves);
    waves_.push_back(w);
  }
}

double TecField::VerticalTecu(double lat_rad, double lon_rad, double t_s) const {
  // geomagnetic (dipole) latitude
  constexpr double kPoleLat = 80.65 * kPi / 180.0, kPoleLon = -72.68 * kPi / 180.0;
  const double sm = std::sin(lat_rad) * std::sin(kPoleLat) +
                    std::cos(lat_rad) * std::cos(kPoleLat) * std::cos(lon_rad - kPoleLon);
  const double cm2 = 1.0 - sm * sm;
  // solar local time, h
  double lt = std::fmod(t_s / 3600.0 + lon_rad * 12.0 / kPi, 24.0);
  if (lt < 0.0) lt += 24.0;
  const double day = 0.5 * (1.0 + std::cos(2.0 * kPi * (lt - opt_.peak_local_time_h) / 24.0));
  const double smooth =
      (0.3 + 0.7 * cm2) * (opt_.vtec_night_tecu + (opt_.vtec_day_tecu - opt_.vtec_night_tecu) * day);
  // the disturbances travel over a local metric plane of the pierce point
  const double x_east = kEarthRadiusSphere_m * std::cos(lat_rad) * lon_rad, y_north = kEarthRadiusSphere_m * lat_rad;
  double tid = 0.0;
  for (const Wave& w : waves_) tid += w.amp * std::sin(w.k_east * x_east + w.k_north * y_north - w.omega * t_s + w.phase);
  return std::max(0.0, smooth * (1.0 + tid));
}

double TecField::SlantDelayL1M(const Geodetic& rx, const AzEl& azel, double t_s) const {
  const ThinShellPierce p = ThinShellPiercePoint(rx, azel, opt_.shell_height_m);
  return p.obliquity * VerticalTecu(p.lat_rad, p.lon_rad, t_s) * IonoL1MetresPerTecu();
}

}  // namespace gvo::gnss
