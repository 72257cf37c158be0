#include "sensors/gnss/models/ionosphere.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/constants.h"

namespace gvo::gnss {

KlobucharResult KlobucharDelay(const KlobucharParams& p, const Geodetic& rx, const AzEl& azel,
                               double tow_s, bool smooth) {
  // everything in semicircles, as the ICD states it
  const double el = azel.el_rad / kGpsPi;
  const double lat_u = rx.lat_rad / kGpsPi;
  const double lon_u = rx.lon_rad / kGpsPi;
  // earth-centred angle to the ionospheric pierce point
  const double psi = 0.0137 / (el + 0.11) - 0.022;
  double lat_i = lat_u + psi * std::cos(azel.az_rad);
  if (lat_i > 0.416) lat_i = 0.416;
  if (lat_i < -0.416) lat_i = -0.416;
  const double lon_i = lon_u + psi * std::sin(azel.az_rad) / std::cos(lat_i * kGpsPi);
  // geomagnetic latitude of the pierce point
  const double lat_m = lat_i + 0.064 * std::cos((lon_i - 1.617) * kGpsPi);
  // local time at the pierce point
  double t = 4.32e4 * lon_i + tow_s;
  t = std::fmod(t, 86400.0);
  if (t < 0.0) t += 86400.0;
  KlobucharResult out;
  out.obliquity = 1.0 + 16.0 * std::pow(0.53 - el, 3);
  double amp = 0.0, per = 0.0, lm = 1.0;
  for (int n = 0; n < 4; ++n) {
    amp += p.alpha[n] * lm;
    per += p.beta[n] * lm;
    lm *= lat_m;
  }
  if (amp < 0.0) amp = 0.0;
  if (per < 72000.0) per = 72000.0;
  const double x = 2.0 * kGpsPi * (t - 50400.0) / per;
  if (smooth) {
    out.delay_s = out.obliquity * (5e-9 + amp * std::max(0.0, std::cos(x)));
  } else if (std::fabs(x) < 1.57) {
    const double x2 = x * x;
    out.delay_s = out.obliquity * (5e-9 + amp * (1.0 - x2 / 2.0 + x2 * x2 / 24.0));
  } else {
    out.delay_s = out.obliquity * 5e-9;
  }
  return out;
}

double IonoScaleFromL1(double wavelength_m) {
  const double r = wavelength_m / kLambdaL1_m;
  return r * r;
}

}  // namespace gvo::gnss
