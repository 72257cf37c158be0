// Tropospheric delay: UNB3m zenith delays with the Niell (1996) mapping
// functions.
//
// UNB3m: Leandro, Santos and Langley, "UNB neutral atmosphere models:
// development and performance", ION NTM 2006; meteorological parameters
// interpolated in latitude and varied with day of year. Niell: "Global mapping
// functions for the atmosphere delay at radio wavelengths", JGR 101(B2), 1996.
// Latitudes in radians, heights in metres above the ellipsoid (the models
// assume orthometric height; the geoid difference is ignored here and is
// below 1 mm of delay per metre of height).
#pragma once

namespace gvo::gnss {

struct ZenithDelays {
  double hydrostatic_m = 0.0;
  double wet_m = 0.0;
};

struct MappingFactors {
  double hydrostatic = 1.0;
  double wet = 1.0;
};

ZenithDelays Unb3mZenithDelays(double lat_rad, double h_m, double day_of_year);
MappingFactors NiellMapping(double el_rad, double lat_rad, double h_m, double day_of_year);

// Slant delay = zhd * mh + zwd * mw. Elevations below 1 degree use 1 degree.
double SlantTroposphereDelay(double el_rad, double lat_rad, double h_m, double day_of_year);

}  // namespace gvo::gnss
