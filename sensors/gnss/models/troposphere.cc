#include "sensors/gnss/models/troposphere.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gvo::gnss {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaNZenith = std::numeric_limits<double>::quiet_NaN();
constexpr double kLatGrid_deg[5] = {15.0, 30.0, 45.0, 60.0, 75.0};

// UNB3m sea-level parameters: pressure mbar, temperature K, relative humidity
// %, temperature lapse rate K/m, water vapour lapse rate (dimensionless).
constexpr double kUnbAvg[5][5] = {
    {1013.25, 299.65, 75.0, 6.30e-3, 2.77}, {1017.25, 294.15, 80.0, 6.05e-3, 3.15},
    {1015.75, 283.15, 76.0, 5.58e-3, 2.57}, {1011.75, 272.15, 77.5, 5.39e-3, 1.81},
    {1013.00, 263.65, 82.5, 4.53e-3, 1.55}};
constexpr double kUnbAmp[5][5] = {
    {0.00, 0.00, 0.0, 0.00e-3, 0.00},   {-3.75, 7.00, 0.0, 0.25e-3, 0.33},
    {-2.25, 11.00, -1.0, 0.32e-3, 0.46}, {-1.75, 15.00, -2.5, 0.81e-3, 0.74},
    {-0.50, 14.50, 2.5, 0.62e-3, 0.30}};

// Niell hydrostatic a, b, c: averages and amplitudes; wet a, b, c.
constexpr double kNiellHydAvg[5][3] = {{1.2769934e-3, 2.9153695e-3, 62.610505e-3},
                                       {1.2683230e-3, 2.9152299e-3, 62.837393e-3},
                                       {1.2465397e-3, 2.9288445e-3, 63.721774e-3},
                                       {1.2196049e-3, 2.9022565e-3, 63.824265e-3},
                                       {1.2045996e-3, 2.9024912e-3, 64.258455e-3}};
constexpr double kNiellHydAmp[5][3] = {{0.0, 0.0, 0.0},
                                       {1.2709626e-5, 2.1414979e-5, 9.0128400e-5},
                                       {2.6523662e-5, 3.0160779e-5, 4.3497037e-5},
                                       {3.4000452e-5, 7.2562722e-5, 84.795348e-5},
                                       {4.1202191e-5, 11.723375e-5, 170.37206e-5}};
constexpr double kNiellWet[5][3] = {{5.8021897e-4, 1.4275268e-3, 4.3472961e-2},
                                    {5.6794847e-4, 1.5138625e-3, 4.6729510e-2},
                                    {5.8118019e-4, 1.4572752e-3, 4.3908931e-2},
                                    {5.9727542e-4, 1.5007428e-3, 4.4626982e-2},
                                    {6.1641693e-4, 1.7599082e-3, 5.4736038e-2}};
constexpr double kNiellHeight[3] = {2.53e-5, 5.49e-3, 1.14e-3};

// Linear interpolation in |latitude| over the 15..75 degree grid, clamped.
template <int N>
void InterpolateLat(const double (&table)[5][N], double abs_lat_deg, double out[N]) {
  if (abs_lat_deg <= kLatGrid_deg[0]) {
    for (int k = 0; k < N; ++k) out[k] = table[0][k];
    return;
  }
  if (abs_lat_deg >= kLatGrid_deg[4]) {
    for (int k = 0; k < N; ++k) out[k] = table[4][k];
    return;
  }
  const int i = static_cast<int>((abs_lat_deg - 15.0) / 15.0);
  const double f = (abs_lat_deg - kLatGrid_deg[i]) / 15.0;
  for (int k = 0; k < N; ++k) out[k] = table[i][k] + f * (table[i + 1][k] - table[i][k]);
}

// Continued-fraction mapping form of Marini as normalised by Herring.
double Marini(double sin_el, double a, double b, double c) {
  const double top = 1.0 + a / (1.0 + b / (1.0 + c));
  const double bottom = sin_el + a / (sin_el + b / (sin_el + c));
  return top / bottom;
}

// Seasonal phase: minimum on day 28 in the north, half a year later in the south.
double SeasonalCos(double lat_rad, double doy) {
  if (lat_rad < 0.0) doy += 182.625;
  return std::cos(2.0 * kPi * (doy - 28.0) / 365.25);
}

}  // namespace

ZenithDelays Unb3mZenithDelays(double lat_rad, double h_m, double doy) {
  const double abs_lat_deg = std::fabs(lat_rad) * 180.0 / kPi;
  double avg[5], amp[5];
  InterpolateLat(kUnbAvg, abs_lat_deg, avg);
  InterpolateLat(kUnbAmp, abs_lat_deg, amp);
  const double cs = SeasonalCos(lat_rad, doy);
  const double p0 = avg[0] - amp[0] * cs;
  const double t0 = avg[1] - amp[1] * cs;
  const double rh = avg[2] - amp[2] * cs;
  const double beta = (avg[3] - amp[3] * cs);  // K/m
  const double lambda1 = avg[4] - amp[4] * cs + 1.0;
  // water vapour pressure from relative humidity (IERS Conventions 2003)
  const double es = 0.01 * std::exp(1.2378847e-5 * t0 * t0 - 1.9121316e-2 * t0 + 33.93711047 - 6.3431645e3 / t0);
  const double fw = 1.00062 + 3.14e-6 * p0 + 5.6e-7 * (t0 - 273.15) * (t0 - 273.15);
  const double e0 = rh / 100.0 * es * fw;
  // sea level to the station height
  constexpr double g = 9.80665, rd = 8314.34 / 28.9644;
  const double t = t0 - beta * h_m;
  const double ep = g / (rd * beta);
  const double p = p0 * std::pow(t / t0, ep);
  const double e = e0 * std::pow(t / t0, ep * lambda1);
  // gravity at the centroid of the column (geocentric latitude)
  const double lat_c = std::atan((1.0 - 6.6943799901413e-3) * std::tan(lat_rad));
  const double dgref = 1.0 - 2.66e-3 * std::cos(2.0 * lat_c) - 2.8e-7 * h_m;
  const double gm = 9.784 * dgref;
  const double tm = t * (1.0 - beta * rd / (lambda1 * gm));
  // refractivity constants (Leandro et al. 2006)
  constexpr double k1 = 77.604, k2 = 64.79, k3 = 3.776e5;
  const double k2p = k2 - k1 * 18.0152 / 28.9644;
  ZenithDelays z;
  z.hydrostatic_m = 2.2768e-3 * p / dgref;
  z.wet_m = 1e-6 * (k2p + k3 / tm) * rd * e / (lambda1 * gm);
  return z;
}

MappingFactors NiellMapping(double el_rad, double lat_rad, double h_m, double doy) {
  const double abs_lat_deg = std::fabs(lat_rad) * 180.0 / kPi;
  double avg[3], amp[3], wet[3];
  InterpolateLat(kNiellHydAvg, abs_lat_deg, avg);
  InterpolateLat(kNiellHydAmp, abs_lat_deg, amp);
  InterpolateLat(kNiellWet, abs_lat_deg, wet);
  const double cs = SeasonalCos(lat_rad, doy);
  const double sin_el = std::sin(el_rad);
  const double a = avg[0] - amp[0] * cs, b = avg[1] - amp[1] * cs, c = avg[2] - amp[2] * cs;
  MappingFactors m;
  // hydrostatic with the height correction per km
  const double dm = 1.0 / sin_el - Marini(sin_el, kNiellHeight[0], kNiellHeight[1], kNiellHeight[2]);
  m.hydrostatic = Marini(sin_el, a, b, c) + dm * h_m / 1000.0;
  m.wet = Marini(sin_el, wet[0], wet[1], wet[2]);
  return m;
}

double SlantTroposphereDelay(double el_rad, double lat_rad, double h_m, double doy) {
  const double el = std::max(el_rad, 1.0 * kPi / 180.0);
  // the zenith delays depend on the station and the day only: every satellite of an epoch
  // asks for the same ones
  struct Zenith {
    double lat_rad = kNaNZenith, h_m = kNaNZenith, doy = kNaNZenith;
    ZenithDelays z;
  };
  thread_local Zenith last;
  if (!(last.lat_rad == lat_rad && last.h_m == h_m && last.doy == doy))
    last = {lat_rad, h_m, doy, Unb3mZenithDelays(lat_rad, h_m, doy)};
  const ZenithDelays& z = last.z;
  const MappingFactors m = NiellMapping(el, lat_rad, h_m, doy);
  return z.hydrostatic_m * m.hydrostatic + z.wet_m * m.wet;
}

}  // namespace gvo::gnss
