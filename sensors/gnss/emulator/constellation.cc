#include "sensors/gnss/emulator/constellation.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "sensors/common/error.h"
#include "sensors/gnss/constants.h"

namespace gvo::gnss {

namespace {

constexpr double kTwoPi = 2.0 * kGpsPi;

double ParseField(const std::string& line, size_t col, size_t len, const std::string& name,
                  int line_no, const char* what) {
  if (line.size() < col + len) {
    throw InputError(Where(name, line_no, std::string("TLE line too short for ") + what +
                                              " (expected columns " + std::to_string(col + 1) +
                                              "-" + std::to_string(col + len) + ")"));
  }
  const std::string s = line.substr(col, len);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  bool rest_blank = true;
  for (const char* p = end; p && *p; ++p)
    if (*p != ' ') rest_blank = false;
  if (end == s.c_str() || !rest_blank || !std::isfinite(v)) {
    throw InputError(Where(name, line_no, std::string("bad TLE ") + what + " '" + s + "'; expected a number"));
  }
  return v;
}

double WrapTwoPi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

}  // namespace

std::vector<TleElements> ParseTleSet(const std::string& text, const std::string& name) {
  std::vector<TleElements> out;
  std::istringstream in(text);
  std::string line, l1, l2;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    TleElements t;
    std::string prn = line.substr(0, line.find_first_of(" \t"));
    if (!ParseSatId(prn, &t.sat) || (t.sat.sys != System::kGps && t.sat.sys != System::kGalileo)) {
      throw InputError(Where(name, line_no, "expected a GPS or Galileo PRN line like 'G05', got '" + line + "'"));
    }
    const int l1_no = line_no + 1, l2_no = line_no + 2;
    if (!std::getline(in, l1) || !std::getline(in, l2)) {
      throw InputError(Where(name, line_no, "PRN " + prn + " is not followed by TLE lines 1 and 2"));
    }
    line_no += 2;
    if (!l1.empty() && l1.back() == '\r') l1.pop_back();
    if (!l2.empty() && l2.back() == '\r') l2.pop_back();
    if (l1.rfind("1 ", 0) != 0) throw InputError(Where(name, l1_no, "expected TLE line 1 (starting '1 ')"));
    if (l2.rfind("2 ", 0) != 0) throw InputError(Where(name, l2_no, "expected TLE line 2 (starting '2 ')"));
    // line 1: epoch year (cols 19-20) and fractional day of year (21-32)
    const int yy = static_cast<int>(ParseField(l1, 18, 2, name, l1_no, "epoch year"));
    const double doy = ParseField(l1, 20, 12, name, l1_no, "epoch day");
    const int year = yy < 57 ? 2000 + yy : 1900 + yy;
    if (doy < 1.0 || doy >= 367.0) throw InputError(Where(name, l1_no, "TLE epoch day out of range 1..366"));
    Calendar jan1{year, 1, 1, 0, 0, 0.0};
    t.epoch = GpsFromUtc(jan1) + (doy - 1.0) * kSecondsPerDay;
    // line 2: angles in degrees, eccentricity with an implied decimal point, revs per day
    // angles in degrees: inclination in [0, 180], the others in [0, 360]
    auto angle = [&](size_t col, const char* what, double max_deg) {
      const double deg = ParseField(l2, col, 8, name, l2_no, what);
      if (deg < 0.0 || deg > max_deg)
        throw InputError(Where(name, l2_no, std::string("TLE ") + what + " out of range [0, " +
                                                std::to_string(static_cast<int>(max_deg)) + "] degrees"));
      return deg * kGpsPi / 180.0;
    };
    t.inclination_rad = angle(8, "inclination", 180.0);
    t.raan_rad = angle(17, "RAAN", 360.0);
    t.eccentricity = ParseField(l2, 26, 7, name, l2_no, "eccentricity") * 1e-7;
    if (t.eccentricity < 0.0)
      throw InputError(Where(name, l2_no, "TLE eccentricity must be 7 digits with an implied leading decimal point"));
    t.arg_perigee_rad = angle(34, "argument of perigee", 360.0);
    t.mean_anomaly_rad = angle(43, "mean anomaly", 360.0);
    const double rev_per_day = ParseField(l2, 52, 11, name, l2_no, "mean motion");
    if (rev_per_day < 0.5 || rev_per_day > 17.0)
      throw InputError(Where(name, l2_no, "mean motion out of range 0.5..17 rev/day"));
    if (t.eccentricity >= 0.5) throw InputError(Where(name, l2_no, "eccentricity >= 0.5 is not a navigation orbit"));
    t.mean_motion_radps = rev_per_day * kTwoPi / kSecondsPerDay;
    out.push_back(t);
  }
  if (out.empty()) throw InputError(name + ": no satellites found; expected PRN lines each followed by two TLE lines");
  return out;
}

double GreenwichMeanSiderealAngle(const GpsTime& t) {
  // seconds of UT1 (taken as UTC) since J2000.0 = 2000-01-01 12:00 UTC
  const GpsTime j2000 = GpsFromUtc({2000, 1, 1, 12, 0, 0.0});
  const double du = t - j2000 - (GpsToUtcOffset(t) - GpsToUtcOffset(j2000));
  const double tc = du / (86400.0 * 36525.0);
  const double gmst_s = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * tc + 0.093104 * tc * tc -
                        6.2e-6 * tc * tc * tc;
  return WrapTwoPi(std::fmod(gmst_s, 86400.0) / 86400.0 * kTwoPi);
}

bool ConstellationOptions::IsValid(std::string* why) const {
  if (!(set_interval_s >= 600.0 && set_interval_s <= 14400.0)) {
    *why = "set_interval_s must be in [600, 14400]";
    return false;
  }
  return true;
}

KeplerEphemeris MasterEphemeris(const TleElements& tle, Rng* rng) {
  KeplerEphemeris e;
  e.sat = tle.sat;
  const double mu = GravitationalConstant(tle.sat.sys);
  const double n = tle.mean_motion_radps;
  const double a = std::cbrt(mu / (n * n));
  const double p = a * (1.0 - tle.eccentricity * tle.eccentricity);
  const double k = kJ2 * (kWgs84A_m / p) * (kWgs84A_m / p);
  const double ci = std::cos(tle.inclination_rad);
  const double node_rate = -1.5 * n * k * ci;
  const double perigee_rate = 0.75 * n * k * (5.0 * ci * ci - 1.0);
  // toe: the whole hour nearest the TLE epoch
  GpsTime toe(tle.epoch.week(), std::round(tle.epoch.tow_s() / 3600.0) * 3600.0);
  const double dt = toe - tle.epoch;
  e.toe = toe;
  e.toc = toe;
  e.sqrt_a = std::sqrt(a);
  e.e = tle.eccentricity;
  e.i0_rad = tle.inclination_rad;
  e.omega_rad = tle.arg_perigee_rad;
  e.m0_rad = WrapTwoPi(tle.mean_anomaly_rad + (n + perigee_rate) * dt);
  e.delta_n_radps = perigee_rate;
  e.omega_dot_radps = node_rate;
  // longitude of the node at toe, plus the week term the broadcast model subtracts
  const double raan_toe = tle.raan_rad + node_rate * dt;
  e.omega0_rad = WrapTwoPi(raan_toe - GreenwichMeanSiderealAngle(toe) + kOmegaEarth_radps * toe.tow_s());
  if (e.omega0_rad > kGpsPi) e.omega0_rad -= kTwoPi;
  e.idot_radps = rng->Uniform(-5e-10, 5e-10);
  // second-harmonic terms of broadcast magnitudes
  e.crc_m = rng->Uniform(150.0, 350.0);
  e.crs_m = rng->Uniform(-120.0, 120.0);
  e.cuc_rad = rng->Uniform(-7e-6, 7e-6);
  e.cus_rad = rng->Uniform(-1e-5, 1e-5);
  e.cic_rad = rng->Uniform(-1.5e-7, 1.5e-7);
  e.cis_rad = rng->Uniform(-1.5e-7, 1.5e-7);
  // clock: a bias of up to 0.5 ms, a drift of up to 1.2e-11 s/s, group delay on the 2^-31 s
  // grid. The drift's RMS, 6.9e-12, is that of the broadcast af1 of the 44 GPS satellites in
  // the shared real navigation files (hksc1180.19n, 2019: 31; Nagoya base.nav, 2024: 13),
  // 7.0e-12 s/s, with 80 % of them within 1e-11 (Galileo takes the same; its broadcast drifts
  // in Nagoya's file are larger, RMS 3.5e-11 over 14, and are not modelled)
  e.af0_s = rng->Uniform(-5e-4, 5e-4);
  e.af1_sps = rng->Uniform(-1.2e-11, 1.2e-11);
  e.af2_sps2 = 0.0;
  e.tgd_s = std::round(rng->Uniform(-1.2e-8, 1.2e-8) / 4.656612873077393e-10) * 4.656612873077393e-10;
  if (e.sat.sys == System::kGalileo) {
    e.bgd_e5a_s = e.tgd_s * 0.9;
    e.accuracy_m = 3.12;
    e.fit_interval_h = 0.0;
  }
  e.iode = e.iodc = 0;
  return e;
}

KeplerEphemeris ReexpressEphemeris(const KeplerEphemeris& m, const GpsTime& toe, int iod) {
  KeplerEphemeris e = m;
  const double dt = toe - m.toe;
  const double n0 = std::sqrt(GravitationalConstant(m.sat.sys)) / (m.sqrt_a * m.sqrt_a * m.sqrt_a);
  e.toe = toe;
  e.m0_rad = WrapTwoPi(m.m0_rad + (n0 + m.delta_n_radps) * dt);
  if (e.m0_rad > kGpsPi) e.m0_rad -= kTwoPi;
  e.omega0_rad = m.omega0_rad + m.omega_dot_radps * dt -
                 kOmegaEarth_radps * kSecondsPerWeek * (toe.week() - m.toe.week());
  e.omega0_rad = WrapTwoPi(e.omega0_rad);
  if (e.omega0_rad > kGpsPi) e.omega0_rad -= kTwoPi;
  e.i0_rad = m.i0_rad + m.idot_radps * dt;
  const double dc = toe - m.toc;
  e.toc = toe;
  e.af0_s = m.af0_s + m.af1_sps * dc + m.af2_sps2 * dc * dc;
  e.af1_sps = m.af1_sps + 2.0 * m.af2_sps2 * dc;
  e.iode = iod % 256;
  e.iodc = iod % 1024;
  e.transmit_tow_s = std::fmod(toe.tow_s() - 3600.0 + kSecondsPerWeek, kSecondsPerWeek);
  return e;
}

NavData GenerateBroadcast(const std::vector<KeplerEphemeris>& masters, const GpsTime& start,
                          const GpsTime& end, const ConstellationOptions& opt) {
  NavData nav;
  nav.gps_iono = opt.iono;
  nav.leap_seconds = GpsToUtcOffset(start);
  const double step = opt.set_interval_s;
  // sets aligned to the week: the last set at or before start, through the first after end
  GpsTime toe(start.week(), std::floor(start.tow_s() / step) * step);
  const GpsTime last = end + step;
  for (; toe <= last; toe = toe + step) {
    const int iod = static_cast<int>(std::lround(toe.tow_s() / step)) + 1;
    for (const auto& m : masters) {
      if (m.sat.sys == System::kGalileo && !opt.galileo) continue;
      nav.ephemerides.push_back(ReexpressEphemeris(m, toe, iod));
    }
  }
  return nav;
}

}  // namespace gvo::gnss
