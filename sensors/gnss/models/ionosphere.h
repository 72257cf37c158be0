// Klobuchar ionospheric model (IS-GPS-200N 20.3.3.5.2.5, Figure 20-4).
//
// Returns the L1 group delay; the carrier phase is advanced by the same
// amount (opposite sign), which the emulator applies.
#pragma once

#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::gnss {

struct KlobucharResult {
  double delay_s = 0.0;     // L1 slant group delay
  double obliquity = 1.0;   // slant factor F (slant/vertical)
};

// Receiver at geodetic position rx, satellite at azel, GPS time of week tow_s.
// The ICD's day term, AMP (1 - x^2/2 + x^4/24) for |x| < 1.57, jumps by about
// 2 % of AMP where it switches to the night floor. With `smooth` the day term
// is AMP max(0, cos x), which has no jump: the emulator's "true" ionosphere
// uses it, since the real ionosphere does not jump; estimators use the ICD form.
// The factor that scales an L1 ionospheric group delay to a signal of this wavelength:
// (lambda / lambda_L1)^2, the 1/f^2 dispersion (BeiDou B1I, 1561.098 MHz, gets 1.0306).
double IonoScaleFromL1(double wavelength_m);

KlobucharResult KlobucharDelay(const KlobucharParams& p, const Geodetic& rx, const AzEl& azel,
                               double tow_s, bool smooth = false);

}  // namespace gvo::gnss
