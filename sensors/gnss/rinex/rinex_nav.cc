#include "sensors/gnss/rinex/rinex_nav.h"

#include <array>
#include <cmath>
#include <string_view>

#include "sensors/common/atomic_file.h"
#include "sensors/gnss/rinex/rinex_fields.h"

namespace gvo::gnss {
namespace {

using namespace rinex;  // NOLINT: the field helpers of rinex_fields.h

// ---------------------------------------------------------------------------
// navigation reader

class NavParser {
 public:
  NavParser(const std::string& text, const std::string& name) : r_(text, name) {}

  NavData Parse() {
    v_ = ParseVersionLine(r_);
    if (v_.major == 2 && v_.file_type != 'N')
      r_.Fail(0, "unsupported RINEX 2 navigation file type " + Quote(string_view(&v_.file_type, 1)) +
                     "; expected 'N' (GPS navigation data) in column 21");
    if (v_.major == 3 && v_.file_type != 'N')
      r_.Fail(0, "file type " + Quote(string_view(&v_.file_type, 1)) +
                     " is not navigation data; expected 'N' in column 21");
    size_t i = ParseHeader() + 1;
    bool in_skipped = false;  // the previous record is of a system that is skipped
    while (i < r_.size()) {
      const string_view l = r_[i];
      if (IsBlank(l)) {
        ++i;
        continue;
      }
      if (IsContinuation(l)) {
        if (in_skipped) {  // e.g. the 5th line of a RINEX 3.05 GLONASS record
          ++i;
          continue;
        }
        r_.Fail(i, "unexpected continuation line " + Quote(l) +
                       "; expected the first line of a navigation record (the previous record has "
                       "too many lines)");
      }
      SatId sat;
      if (v_.major == 3) {
        if (!IsSystemLetter(l[0]) || !ParseSatId(Str(Sub(l, 0, 3)), &sat))
          r_.Fail(i, "bad navigation record line " + Quote(l) +
                         "; expected 'Snn yyyy mm dd hh mm ss' with a system letter in column 1");
      } else {
        int prn = 0;
        if (ToInt(Sub(l, 0, 2), &prn) != Num::kOk || prn < 1 || prn > 99)
          r_.Fail(i, "bad navigation record line " + Quote(l) +
                         "; expected 'nn yy mm dd hh mm ss.s' with the PRN in columns 1-2");
        sat.sys = System::kGps;
        sat.prn = prn;
      }
      const bool keep = sat.sys == System::kGps || sat.sys == System::kGalileo ||
                        (sat.sys == System::kBeidou && v_.major == 3);
      int lines = 8;
      if (sat.sys == System::kGlonass || sat.sys == System::kSbas) lines = 4;
      for (int k = 1; k < lines; ++k) {
        if (i + k >= r_.size() || !IsContinuation(r_[i + k]))
          r_.Fail(i, "navigation record of " + sat.ToString() + " has " + std::to_string(k) +
                         " lines; expected " + std::to_string(lines) + " (truncated record)");
      }
      if (keep) ReadKepler(i, sat);
      in_skipped = !keep;
      i += lines;
    }
    return std::move(nav_);
  }

 private:
  bool IsContinuation(string_view l) const {
    const size_t n = v_.major == 3 ? 4 : 3;
    return IsBlank(Sub(l, 0, n));
  }

  size_t ParseHeader() {
    bool alpha = false, beta = false;
    for (size_t i = 1; i < r_.size(); ++i) {
      const string_view l = r_[i];
      const string_view label = Label(l);
      if (label == "END OF HEADER") {
        nav_.gps_iono.valid = alpha && beta;
        return i;
      }
      if (label == "IONOSPHERIC CORR" && v_.major == 3) {
        const string_view type = Trim(Sub(l, 0, 4));
        if (type == "GPSA" || type == "GPSB") {
          auto& dst = type == "GPSA" ? nav_.gps_iono.alpha : nav_.gps_iono.beta;
          ReadIono(i, l, 5, &dst);
          (type == "GPSA" ? alpha : beta) = true;
        }
      } else if (v_.major == 2 && (label == "ION ALPHA" || label == "ION BETA")) {
        auto& dst = label == "ION ALPHA" ? nav_.gps_iono.alpha : nav_.gps_iono.beta;
        ReadIono(i, l, 2, &dst);
        (label == "ION ALPHA" ? alpha : beta) = true;
      } else if (label == "LEAP SECONDS") {
        int leap = 0;
        const Num n = ToInt(Sub(l, 0, 6), &leap);
        if (n == Num::kBad || (n == Num::kOk && (leap < 0 || leap > 1000)))
          r_.Fail(i, "bad LEAP SECONDS " + Quote(l) + "; expected I6 in columns 1-6");
        if (n == Num::kOk) nav_.leap_seconds = leap;
      }
    }
    r_.Fail(r_.size() - 1,
            "missing END OF HEADER; expected a line labelled END OF HEADER in columns 61-80 "
            "before the navigation records");
  }

  void ReadIono(size_t i, string_view l, size_t start, std::array<double, 4>* dst) {
    for (int k = 0; k < 4; ++k) {
      double v = 0.0;
      if (ToDouble(Sub(l, start + 12 * k, 12), &v) == Num::kBad)
        r_.Fail(i, "non-numeric ionosphere coefficient " + Quote(Sub(l, start + 12 * k, 12)) +
                       "; expected D12.4");
      (*dst)[k] = v;  // blank reads as 0
    }
  }

  void ReadKepler(size_t i, const SatId& sat) {
    const string_view l0 = r_[i];
    // time of clock
    Calendar c;
    bool ok;
    size_t first;  // column of the first value on the first line
    if (v_.major == 3) {
      int sec = 0;
      ok = ToInt(Sub(l0, 4, 4), &c.year) == Num::kOk && ToInt(Sub(l0, 9, 2), &c.month) == Num::kOk &&
           ToInt(Sub(l0, 12, 2), &c.day) == Num::kOk && ToInt(Sub(l0, 15, 2), &c.hour) == Num::kOk &&
           ToInt(Sub(l0, 18, 2), &c.minute) == Num::kOk && ToInt(Sub(l0, 21, 2), &sec) == Num::kOk;
      c.second = sec;
      first = 23;
    } else {
      int yy = 0;
      ok = ToInt(Sub(l0, 3, 2), &yy) == Num::kOk && ToInt(Sub(l0, 6, 2), &c.month) == Num::kOk &&
           ToInt(Sub(l0, 9, 2), &c.day) == Num::kOk && ToInt(Sub(l0, 12, 2), &c.hour) == Num::kOk &&
           ToInt(Sub(l0, 15, 2), &c.minute) == Num::kOk &&
           ToDouble(Sub(l0, 17, 5), &c.second) == Num::kOk && yy >= 0 && yy <= 99;
      c.year = yy < 80 ? 2000 + yy : 1900 + yy;
      first = 22;
    }
    if (!ok || !ValidCalendar(c))
      r_.Fail(i, "bad time of clock in " + Quote(l0) + "; expected " +
                     (v_.major == 3 ? "'Snn yyyy mm dd hh mm ss'" : "'nn yy mm dd hh mm ss.s'"));
    // the 31 values: 3 on the first line, 4 on each of the next 7
    double v[31];
    bool blank[31];
    const size_t cont = v_.major == 3 ? 4 : 3;
    for (int k = 0; k < 31; ++k) {
      const size_t li = k < 3 ? i : i + 1 + (k - 3) / 4;
      const size_t col = k < 3 ? first + 19 * k : cont + 19 * ((k - 3) % 4);
      const string_view f = Sub(r_[li], col, 19);
      v[k] = 0.0;
      const Num n = ToDouble(f, &v[k]);
      if (n == Num::kBad)
        r_.Fail(li, "non-numeric field " + Quote(f) + " in the navigation record of " + sat.ToString() +
                        "; expected a D19.12 number in columns " + std::to_string(col + 1) + "-" +
                        std::to_string(col + 19));
      blank[k] = n == Num::kBlank;
    }
    const int required[] = {10, 11, 21};  // sqrt(A), Toe, week
    for (int k : required) {
      if (blank[k]) {
        const size_t li = i + 1 + (k - 3) / 4;
        r_.Fail(li, "blank " + std::string(k == 10 ? "sqrt(A)" : k == 11 ? "Toe" : "week") +
                        " in the navigation record of " + sat.ToString() + "; expected a D19.12 number");
      }
    }
    KeplerEphemeris e;
    e.sat = sat;
    // BeiDou records are in BDT: GPST = BDT + 14 s, GPS week = BDT week + 1356
    const bool bds = sat.sys == System::kBeidou;
    e.toc = GpsTime::FromCalendar(c) + (bds ? 14.0 : 0.0);
    e.af0_s = v[0];
    e.af1_sps = v[1];
    e.af2_sps2 = v[2];
    e.crs_m = v[4];
    e.delta_n_radps = v[5];
    e.m0_rad = v[6];
    e.cuc_rad = v[7];
    e.e = v[8];
    e.cus_rad = v[9];
    e.sqrt_a = v[10];
    e.cic_rad = v[12];
    e.omega0_rad = v[13];
    e.cis_rad = v[14];
    e.i0_rad = v[15];
    e.crc_m = v[16];
    e.omega_rad = v[17];
    e.omega_dot_radps = v[18];
    e.idot_radps = v[19];
    e.accuracy_m = v[23];
    e.transmit_tow_s = v[27];
    int week = 0;
    const size_t line5 = i + 5, line6 = i + 6;
    if (!DoubleToInt(v[21], &week) || week < 0 || week > 100000)
      r_.Fail(line5, "week out of range in the navigation record of " + sat.ToString() +
                         "; expected 0 to 100000");
    if (!(std::fabs(v[11]) <= 2.0 * kSecondsPerWeek))
      r_.Fail(i + 3, "Toe out of range in the navigation record of " + sat.ToString() +
                         "; expected seconds of week");
    // toe in the week nearest toc
    GpsTime toe = bds ? GpsTime(week + 1356, v[11] + 14.0) : GpsTime(week, v[11]);
    const double k = std::round((toe - e.toc) / kSecondsPerWeek);
    e.toe = GpsTime(toe.week() - static_cast<int>(k), toe.tow_s());
    const auto to_int = [&](int index, size_t line, const char* what, int* out) {
      if (!DoubleToInt(v[index], out))
        r_.Fail(line, std::string(what) + " out of range in the navigation record of " + sat.ToString() +
                          "; expected an integer below 2e9 in magnitude");
    };
    to_int(3, i + 1, "IODE", &e.iode);
    to_int(24, line6, "health", &e.health);
    if (sat.sys == System::kGps) {
      to_int(20, line5, "codes on L2", &e.codes_on_l2);
      to_int(22, line5, "L2 P flag", &e.l2p_flag);
      to_int(26, line6, "IODC", &e.iodc);
      e.tgd_s = v[25];
      e.fit_interval_h = (blank[28] || v[28] == 0.0) ? 4.0 : v[28];
    } else if (bds) {
      to_int(28, i + 7, "AODC", &e.iodc);
      e.tgd_s = v[25];  // TGD1: B1I/B3I, the single-frequency B1I correction
      e.fit_interval_h = 2.0;
    } else {  // Galileo
      e.iodc = e.iode;
      e.data_sources = v[20];
      e.bgd_e5a_s = v[25];
      e.tgd_s = v[26];
    }
    if (!(e.e >= 0.0 && e.e < 1.0) || !(e.sqrt_a > 0.0)) return;  // cannot be evaluated
    nav_.ephemerides.push_back(e);
  }

  Reader r_;
  VersionLine v_;
  NavData nav_;
};

}  // namespace

NavData ParseRinexNav(const std::string& text, const std::string& name_for_errors) {
  return NavParser(text, name_for_errors).Parse();
}

NavData ReadRinexNav(const std::string& path) { return ParseRinexNav(ReadFileOrThrow(path), path); }

NavData ReadRinexNavFiles(const std::vector<std::string>& paths) {
  NavData nav;
  for (const std::string& path : paths) {
    if (path.empty()) continue;  // e.g. a trailing comma in a list
    NavData part = ReadRinexNav(path);
    nav.ephemerides.insert(nav.ephemerides.end(), part.ephemerides.begin(), part.ephemerides.end());
    if (!nav.gps_iono.valid && part.gps_iono.valid) nav.gps_iono = part.gps_iono;
    if (nav.leap_seconds < 0) nav.leap_seconds = part.leap_seconds;
  }
  nav.BuildIndex();
  return nav;
}

}  // namespace gvo::gnss
