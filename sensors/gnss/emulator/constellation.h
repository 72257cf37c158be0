// A default constellation: broadcast ephemerides generated from two-line
// element sets, so that a scenario runs with no navigation file.
//
// Each satellite gets one "master" Keplerian ephemeris built from its TLE:
// semi-major axis from the mean motion, the node precession of J2 in
// OMEGADOT, the perigee precession of J2 folded into delta-n (the broadcast
// model has no perigee rate), second-harmonic corrections and clock terms of
// the magnitudes real broadcast messages carry. Broadcast sets at any toe are
// exact re-expressions of that master, so consecutive sets describe the same
// continuous orbit and clock: an emulator that draws its "true" orbit from
// them sees no jump at a set change.
//
// Pitfalls: TLE elements are SGP4 mean elements in TEME; treating them as
// osculating Kepler elements places satellites within a few km of where they
// were on the TLE epoch, which is what a simulated sky needs and no more. The
// further the scenario date is from the TLE epoch, the less the sky resembles
// the real one of that date (it stays a valid constellation).
#pragma once

#include <string>
#include <vector>

#include "sensors/common/rng.h"
#include "sensors/gnss/ephemeris.h"

namespace gvo::gnss {

struct TleElements {
  SatId sat;
  GpsTime epoch;
  double inclination_rad = 0.0;
  double raan_rad = 0.0;       // in TEME, at epoch
  double eccentricity = 0.0;
  double arg_perigee_rad = 0.0;
  double mean_anomaly_rad = 0.0;
  double mean_motion_radps = 0.0;
};

// Parses the project's TLE subset format: a PRN line ("G05") then TLE lines 1
// and 2; '#' lines are comments. Throws InputError naming file and line.
std::vector<TleElements> ParseTleSet(const std::string& text, const std::string& name);

// Greenwich mean sidereal angle (IAU 1982, UT1 taken as UTC) at a GPS time.
double GreenwichMeanSiderealAngle(const GpsTime& t);

struct ConstellationOptions {
  // Broadcast set spacing (toe every N seconds, aligned to the GPS week).
  double set_interval_s = 7200.0;
  // Include Galileo satellites (E) as well as GPS (G).
  bool galileo = true;
  // Klobuchar coefficients written to the navigation header (RTKLIB's
  // default set, from a 2004 broadcast message).
  KlobucharParams iono = {{0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06},
                          {0.1167e+06, -0.2294e+06, -0.1311e+06, 0.1049e+07},
                          true};
  bool IsValid(std::string* why) const;
};

// The master ephemeris of one satellite, at toe = the GPS-week-aligned set
// time nearest the TLE epoch. The clock and harmonic terms come from rng.
KeplerEphemeris MasterEphemeris(const TleElements& tle, Rng* rng);

// Re-expresses an ephemeris at another toe (and toc = toe): the same orbit
// and clock, exactly, as far as the IS-GPS-200 model is concerned.
KeplerEphemeris ReexpressEphemeris(const KeplerEphemeris& eph, const GpsTime& toe, int iod);

// Broadcast sets for every satellite covering [start, end] (one set before
// start and one after end included).
NavData GenerateBroadcast(const std::vector<KeplerEphemeris>& masters, const GpsTime& start,
                          const GpsTime& end, const ConstellationOptions& opt);

}  // namespace gvo::gnss
