#include "sensors/gnss/rinex/rinex_writer.h"

#include <algorithm>
#include <utility>
#include <cctype>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "sensors/common/atomic_file.h"
#include "sensors/gnss/rinex/rinex_fields.h"

namespace gvo::gnss {
namespace {

using rinex::kMaxObsTypes;
using rinex::kMaxSatsPerEpoch;

// ---------------------------------------------------------------------------
// times

// a time rounded to 1/ticks_per_s seconds, as calendar fields
struct RoundedTime {
  int year, month, day, hour, minute;
  int64_t sec_ticks;  // seconds of minute times ticks_per_s
};

RoundedTime Round(const GpsTime& t, int64_t ticks_per_s) {
  const int64_t week_ticks = 604800 * ticks_per_s;
  int64_t ticks = std::llround(t.tow_s() * static_cast<double>(ticks_per_s));
  int week = t.week();
  if (ticks >= week_ticks) {
    ticks -= week_ticks;
    ++week;
  }
  const int64_t day_ticks = 86400 * ticks_per_s;
  const int64_t dow = ticks / day_ticks;
  int64_t rem = ticks - dow * day_ticks;
  const Calendar c = GpsTime(week, static_cast<double>(dow) * kSecondsPerDay).ToCalendar();
  RoundedTime r;
  r.year = c.year;
  r.month = c.month;
  r.day = c.day;
  r.hour = static_cast<int>(rem / (3600 * ticks_per_s));
  rem -= r.hour * 3600 * ticks_per_s;
  r.minute = static_cast<int>(rem / (60 * ticks_per_s));
  rem -= r.minute * 60 * ticks_per_s;
  r.sec_ticks = rem;
  return r;
}

// ---------------------------------------------------------------------------
// writers

// printable text cut or blank-padded to width
std::string Field(const std::string& s, size_t width) {
  std::string out(width, ' ');
  for (size_t i = 0; i < s.size() && i < width; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out[i] = (c >= 32 && c < 127) ? static_cast<char>(c) : ' ';
  }
  return out;
}

void HeaderLine(std::string* out, const std::string& content, const char* label) {
  *out += Field(content, 60);
  *out += Field(label, 20);
  *out += '\n';
}

std::string Printf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string Printf(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof(buf), fmt, ap);
  va_end(ap);
  if (n < 0) return std::string();
  return std::string(buf, std::min<size_t>(static_cast<size_t>(n), sizeof(buf) - 1));
}

// a header coordinate that fits F14.4
double Coordinate(double v) { return std::isfinite(v) && std::fabs(v) < 1e9 ? v : 0.0; }

// F14.3, or 14 blanks when missing or too wide
std::string F143(double v) {
  if (!std::isfinite(v)) return std::string(14, ' ');
  char buf[64];
  const int n = std::snprintf(buf, sizeof(buf), "%14.3f", v);
  if (n != 14) return std::string(14, ' ');
  return buf;
}

char Digit(int d) { return d <= 0 ? ' ' : static_cast<char>('0' + std::min(d, 9)); }

struct SysTypes {
  char sys;
  std::vector<std::string> types;
};

bool Writable(const std::string& t) {
  return t.size() == 3 && (t[0] == 'C' || t[0] == 'L' || t[0] == 'D' || t[0] == 'S');
}

bool Written(const ObsEpoch& ep) { return ep.flag == 0 || ep.flag == 1; }

std::vector<SysTypes> ChooseTypes(const ObsData& data) {
  std::vector<SysTypes> out;
  for (const auto& [sys, types] : data.header.obs_types) {
    if (!IsSystemLetter(sys)) continue;
    bool dup = false;
    for (const auto& o : out) dup = dup || o.sys == sys;
    if (dup) continue;
    SysTypes st{sys, {}};
    for (const auto& t : types)
      if (Writable(t) && std::find(st.types.begin(), st.types.end(), t) == st.types.end())
        st.types.push_back(t);
    if (!st.types.empty()) out.push_back(std::move(st));
  }
  // systems of the data without a header list: the types that carry values
  std::vector<SysTypes> derived;
  for (const auto& ep : data.epochs) {
    if (!Written(ep)) continue;
    for (const auto& sat : ep.sats) {
      const char sys = static_cast<char>(sat.sat.sys);
      bool listed = false;
      for (const auto& o : out) listed = listed || o.sys == sys;
      if (listed) continue;
      SysTypes* d = nullptr;
      for (auto& o : derived)
        if (o.sys == sys) d = &o;
      if (!d) {
        derived.push_back(SysTypes{sys, {}});
        d = &derived.back();
      }
      for (const auto& s : sat.signals) {
        if (s.code.size() != 2) continue;
        const double values[4] = {s.pseudorange_m, s.phase_cyc, s.doppler_hz, s.cn0_dbhz};
        const char kinds[4] = {'C', 'L', 'D', 'S'};
        for (int k = 0; k < 4; ++k) {
          if (std::isnan(values[k])) continue;
          const std::string t = kinds[k] + s.code;
          if (std::find(d->types.begin(), d->types.end(), t) == d->types.end()) d->types.push_back(t);
        }
      }
    }
  }
  for (auto& d : derived) {
    // order the types of each code C L D S, codes by first appearance
    std::vector<std::string> codes;
    for (const auto& t : d.types)
      if (std::find(codes.begin(), codes.end(), t.substr(1)) == codes.end()) codes.push_back(t.substr(1));
    std::vector<std::string> sorted;
    for (const auto& c : codes)
      for (char k : std::string("CLDS"))
        if (std::find(d.types.begin(), d.types.end(), k + c) != d.types.end()) sorted.push_back(k + c);
    d.types = std::move(sorted);
    if (!d.types.empty()) out.push_back(std::move(d));
  }
  // a valid file declares at least one type, even without any observation
  if (out.empty()) out.push_back(SysTypes{'G', {"C1C"}});
  for (const auto& o : out)
    if (o.types.size() > static_cast<size_t>(kMaxObsTypes))
      throw std::invalid_argument("FormatRinexObs: more than 999 observation types for one system");
  return out;
}

std::string TimeLine(const GpsTime& t) {
  const RoundedTime r = Round(t, 10000000);
  return Printf("%6d%6d%6d%6d%6d%13.7f     GPS", r.year, r.month, r.day, r.hour, r.minute,
                static_cast<double>(r.sec_ticks) / 1e7);
}

std::string SystemName(char sys) {
  switch (sys) {
    case 'G': return "G: GPS";
    case 'R': return "R: GLONASS";
    case 'E': return "E: GALILEO";
    case 'C': return "C: BEIDOU";
    case 'J': return "J: QZSS";
    case 'S': return "S: SBAS";
    case 'I': return "I: IRNSS";
    default: return "M: MIXED";
  }
}

// D19.12 with an E exponent
std::string D1912(double v, const KeplerEphemeris& eph) {
  if (!std::isfinite(v))
    throw std::invalid_argument("FormatRinexNav: non-finite value in the ephemeris of " + eph.sat.ToString());
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%19.12E", v);
  // a 3-digit exponent (|v| >= 1e100 or < 1e-99): one digit less keeps 19 columns
  if (std::strlen(buf) != 19) std::snprintf(buf, sizeof(buf), "%19.11E", v);
  return buf;
}

}  // namespace

bool RinexWriteOptions::IsValid(std::string* why) const {
  auto printable = [](const std::string& s) {
    for (unsigned char c : s)
      if (c < 0x20 || c > 0x7e) return false;
    return true;
  };
  const std::pair<const char*, const std::string*> a20[] = {
      {"program", &program}, {"run_by", &run_by}, {"marker_type", &marker_type}, {"observer", &observer}};
  for (const auto& [name, v] : a20)
    if (v->size() > 20 || !printable(*v))
      return *why = std::string("RINEX header: ") + name + ": expected at most 20 printable characters", false;
  if (agency.size() > 40 || !printable(agency))
    return *why = "RINEX header: agency: expected at most 40 printable characters", false;
  bool date_ok = date.size() >= 16 && date.size() <= 20 && date[8] == ' ' && date[15] == ' ' && printable(date);
  for (size_t i = 0; date_ok && i < 15; ++i) date_ok = i == 8 || std::isdigit(static_cast<unsigned char>(date[i]));
  if (!date_ok) return *why = "RINEX header: date: expected \"yyyymmdd hhmmss zone\", got '" + date + "'", false;
  for (const auto& c : comments)
    if (!printable(c)) return *why = "RINEX header: a comment holds a line break or a non-printable character", false;
  return true;
}

namespace {

void CheckWriteOptions(const RinexWriteOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw std::invalid_argument(why);
}

}  // namespace

std::string FormatRinexObs(const ObsData& data, const RinexWriteOptions& opt) {
  CheckWriteOptions(opt);
  const std::vector<SysTypes> types = ChooseTypes(data);
  const ObsHeader& h = data.header;
  std::string out;
  HeaderLine(&out,
             Printf("%9.2f%11s", 3.03, "") + Field("OBSERVATION DATA", 20) +
                 Field(types.size() == 1 ? SystemName(types[0].sys) : "M: MIXED", 20),
             "RINEX VERSION / TYPE");
  HeaderLine(&out, Field(opt.program, 20) + Field(opt.run_by, 20) + Field(opt.date, 20),
             "PGM / RUN BY / DATE");
  for (const auto& c : opt.comments) HeaderLine(&out, c, "COMMENT");
  HeaderLine(&out, h.marker_name, "MARKER NAME");
  HeaderLine(&out, opt.marker_type, "MARKER TYPE");
  HeaderLine(&out, Field(opt.observer, 20) + Field(opt.agency, 40), "OBSERVER / AGENCY");
  HeaderLine(&out, Field("", 20) + Field(h.receiver_type, 20) + Field("", 20), "REC # / TYPE / VERS");
  HeaderLine(&out, Field("", 20) + Field(h.antenna_type, 20), "ANT # / TYPE");
  HeaderLine(&out,
             Printf("%14.4f%14.4f%14.4f", Coordinate(h.approx_x_m), Coordinate(h.approx_y_m),
                    Coordinate(h.approx_z_m)),
             "APPROX POSITION XYZ");
  HeaderLine(&out, Printf("%14.4f%14.4f%14.4f", 0.0, 0.0, 0.0), "ANTENNA: DELTA H/E/N");
  for (const auto& st : types) {
    for (size_t k = 0; k < st.types.size(); k += 13) {
      std::string line = k == 0 ? Printf("%c  %3d", st.sys, static_cast<int>(st.types.size()))
                                : std::string(6, ' ');
      for (size_t m = k; m < st.types.size() && m < k + 13; ++m) line += " " + st.types[m];
      HeaderLine(&out, line, "SYS / # / OBS TYPES");
    }
  }
  HeaderLine(&out, "DBHZ", "SIGNAL STRENGTH UNIT");
  if (h.interval_s > 0.0 && h.interval_s < 1e6) HeaderLine(&out, Printf("%10.3f", h.interval_s), "INTERVAL");
  const ObsEpoch* first = nullptr;
  const ObsEpoch* last = nullptr;
  for (const auto& ep : data.epochs) {
    if (!Written(ep)) continue;
    if (!first) first = &ep;
    last = &ep;
  }
  if (first) {
    HeaderLine(&out, TimeLine(first->t), "TIME OF FIRST OBS");
    HeaderLine(&out, TimeLine(last->t), "TIME OF LAST OBS");
  }
  for (const auto& st : types)
    for (const auto& t : st.types)
      if (t[0] == 'L') HeaderLine(&out, Printf("%c %s %8.5f", st.sys, t.c_str(), 0.0), "SYS / PHASE SHIFT");
  bool glonass = false;
  for (const auto& st : types) glonass = glonass || st.sys == 'R';
  if (glonass) HeaderLine(&out, "  0", "GLONASS SLOT / FRQ #");
  HeaderLine(&out, "", "GLONASS COD/PHS/BIS");
  HeaderLine(&out, "", "END OF HEADER");

  for (const auto& ep : data.epochs) {
    if (!Written(ep)) continue;
    std::vector<const SatObs*> sats;
    for (const auto& sat : ep.sats)
      for (const auto& st : types)
        if (st.sys == static_cast<char>(sat.sat.sys)) sats.push_back(&sat);
    if (sats.size() > static_cast<size_t>(kMaxSatsPerEpoch))
      throw std::invalid_argument("FormatRinexObs: more than 999 satellites in the epoch at " + ep.t.ToString());
    const RoundedTime r = Round(ep.t, 10000000);
    out += Printf("> %04d %02d %02d %02d %02d%11.7f  %d%3d\n", r.year, r.month, r.day, r.hour, r.minute,
                  static_cast<double>(r.sec_ticks) / 1e7, ep.flag, static_cast<int>(sats.size()));
    for (const SatObs* sat : sats) {
      const SysTypes* st = nullptr;
      for (const auto& s : types)
        if (s.sys == static_cast<char>(sat->sat.sys)) st = &s;
      std::string line = Printf("%c%02d", static_cast<char>(sat->sat.sys), std::clamp(sat->sat.prn, 0, 99));
      for (const auto& t : st->types) {
        const SignalObs* s = sat->Find(t.substr(1));
        double v = kNaN;
        int lli = 0, ssi = 0;
        if (s) {
          switch (t[0]) {
            case 'C': v = s->pseudorange_m; break;
            case 'L': v = s->phase_cyc; lli = s->phase_lli & 7; break;
            case 'D': v = s->doppler_hz; break;
            case 'S': v = s->cn0_dbhz; break;
            default: break;
          }
          if ((t[0] == 'C' || t[0] == 'L') && std::isfinite(s->cn0_dbhz))
            ssi = std::min(std::max(static_cast<int>(std::clamp(s->cn0_dbhz, 0.0, 100.0) / 6.0), 1), 9);
        }
        const std::string f = F143(v);
        if (f[13] == ' ') {  // blank value: no flags either
          line += std::string(16, ' ');
        } else {
          line += f;
          line += Digit(lli);
          line += Digit(ssi);
        }
      }
      while (line.size() > 3 && line.back() == ' ') line.pop_back();
      out += line;
      out += '\n';
    }
  }
  return out;
}

void WriteRinexObs(const std::string& path, const ObsData& data, const RinexWriteOptions& opt) {
  const std::string text = FormatRinexObs(data, opt);
  AtomicFile f(path);
  f.stream() << text;
  f.Commit();
}

std::string FormatRinexNav(const NavData& nav, const RinexWriteOptions& opt) {
  CheckWriteOptions(opt);
  bool gps = false, gal = false, bds = false;
  for (const auto& e : nav.ephemerides) {
    gps = gps || e.sat.sys == System::kGps;
    gal = gal || e.sat.sys == System::kGalileo;
    bds = bds || e.sat.sys == System::kBeidou;
  }
  const int systems = int{gps} + int{gal} + int{bds};
  const std::string sys = systems > 1 ? "M: MIXED" : gal ? "E: GALILEO" : bds ? "C: BEIDOU" : "G: GPS";
  std::string out;
  HeaderLine(&out, Printf("%9.2f%11s", 3.03, "") + Field("N: GNSS NAV DATA", 20) + Field(sys, 20),
             "RINEX VERSION / TYPE");
  HeaderLine(&out, Field(opt.program, 20) + Field(opt.run_by, 20) + Field(opt.date, 20),
             "PGM / RUN BY / DATE");
  for (const auto& c : opt.comments) HeaderLine(&out, c, "COMMENT");
  if (nav.gps_iono.valid) {
    const auto iono = [](const char* name, const std::array<double, 4>& c) {
      std::string s = name;
      s += ' ';
      for (double x : c) {
        const std::string f = Printf("%12.4E", std::isfinite(x) && std::fabs(x) < 1e99 ? x : 0.0);
        s += f.size() == 12 ? f : Printf("%12.4E", 0.0);
      }
      return s;
    };
    HeaderLine(&out, iono("GPSA", nav.gps_iono.alpha), "IONOSPHERIC CORR");
    HeaderLine(&out, iono("GPSB", nav.gps_iono.beta), "IONOSPHERIC CORR");
  }
  if (nav.leap_seconds >= 0 && nav.leap_seconds < 1000)
    HeaderLine(&out, Printf("%6d", nav.leap_seconds), "LEAP SECONDS");
  HeaderLine(&out, "", "END OF HEADER");

  for (const auto& e : nav.ephemerides) {
    const bool is_gps = e.sat.sys == System::kGps;
    const bool is_bds = e.sat.sys == System::kBeidou;
    if (!is_gps && !is_bds && e.sat.sys != System::kGalileo) continue;
    // BeiDou records are written in BDT (GPST - 14 s, week - 1356)
    const RoundedTime toc = Round(is_bds ? e.toc - 14.0 : e.toc, 1);
    out += Printf("%c%02d %04d %02d %02d %02d %02d %02d", static_cast<char>(e.sat.sys),
                  std::clamp(e.sat.prn, 0, 99), toc.year, toc.month, toc.day, toc.hour, toc.minute,
                  static_cast<int>(toc.sec_ticks));
    out += D1912(e.af0_s, e) + D1912(e.af1_sps, e) + D1912(e.af2_sps2, e) + "\n";
    const auto line = [&](std::initializer_list<double> values) {
      out += "    ";
      for (double x : values) out += D1912(x, e);
      out += '\n';
    };
    line({static_cast<double>(e.iode), e.crs_m, e.delta_n_radps, e.m0_rad});
    line({e.cuc_rad, e.e, e.cus_rad, e.sqrt_a});
    const GpsTime toe_sys = is_bds ? e.toe - 14.0 : e.toe;
    const int week_sys = is_bds ? toe_sys.week() - 1356 : toe_sys.week();
    line({toe_sys.tow_s(), e.cic_rad, e.omega0_rad, e.cis_rad});
    line({e.i0_rad, e.crc_m, e.omega_rad, e.omega_dot_radps});
    if (is_bds) {
      line({e.idot_radps, 0.0, static_cast<double>(week_sys), 0.0});
      line({e.accuracy_m, static_cast<double>(e.health), e.tgd_s, 0.0});
      line({e.transmit_tow_s, static_cast<double>(e.iodc)});
    } else if (is_gps) {
      line({e.idot_radps, static_cast<double>(e.codes_on_l2), static_cast<double>(e.toe.week()),
            static_cast<double>(e.l2p_flag)});
      line({e.accuracy_m, static_cast<double>(e.health), e.tgd_s, static_cast<double>(e.iodc)});
      line({e.transmit_tow_s, e.fit_interval_h});
    } else {
      line({e.idot_radps, e.data_sources, static_cast<double>(e.toe.week())});
      line({e.accuracy_m, static_cast<double>(e.health), e.bgd_e5a_s, e.tgd_s});
      line({e.transmit_tow_s});
    }
  }
  return out;
}

void WriteRinexNav(const std::string& path, const NavData& nav, const RinexWriteOptions& opt) {
  const std::string text = FormatRinexNav(nav, opt);
  AtomicFile f(path);
  f.stream() << text;
  f.Commit();
}

}  // namespace gvo::gnss
