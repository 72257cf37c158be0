#include "sensors/gnss/rinex/rinex_obs.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "sensors/common/atomic_file.h"
#include "sensors/gnss/rinex/rinex_fields.h"

namespace gvo::gnss {
namespace {

using namespace rinex;  // NOLINT: the field helpers of rinex_fields.h

std::string VersionString(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

// ---------------------------------------------------------------------------
// times

enum class TimeScale { kGps, kBdt, kGlo };

GpsTime ToGpsTime(const Calendar& c, TimeScale ts) {
  const GpsTime t = GpsTime::FromCalendar(c);
  switch (ts) {
    case TimeScale::kGps: return t;
    case TimeScale::kBdt: return t + 14.0;  // GPST = BDT + 14 s
    case TimeScale::kGlo: return GpsFromUtc((t - 3.0 * 3600.0).ToCalendar());  // UTC(SU) + 3 h
  }
  return t;
}

// ---------------------------------------------------------------------------
// observation reader

// RINEX 2 type ("L1") to a RINEX 3 type ("L1C"); "" if it has none here
std::string MapV2Type(const std::string& t, const std::vector<std::string>& all) {
  if (t.size() != 2) return "";
  const auto has = [&all](const char* x) { return std::find(all.begin(), all.end(), x) != all.end(); };
  const char kind = t[0], band = t[1];
  std::string attr;
  if (band == '1') {
    attr = (has("P1") && !has("C1")) ? "P" : "C";
  } else if (band == '2') {
    attr = (has("C2") && !has("P2")) ? "C" : "P";
  } else if (band == '5' || band == '6' || band == '7' || band == '8') {
    attr = "X";
  } else {
    return "";
  }
  switch (kind) {
    case 'C':
      if (band == '1' || band == '2') return std::string("C") + band + "C";
      return std::string("C") + band + attr;
    case 'P':
      if (band == '1' || band == '2') return std::string("C") + band + "P";
      return "";
    case 'L': case 'D': case 'S':
      return std::string(1, kind) + band + attr;
    default:
      return "";
  }
}

// one observation slot of a satellite record
struct Slot {
  char kind = 0;     // 'C', 'L', 'D', 'S', or 0 when not stored
  std::string code;  // band + attribute
};

// an observation type list of the header, as read
struct TypeList {
  char sys = ' ';  // ' ' for the RINEX 2 list shared by all systems
  int announced = 0;
  size_t first_line = 0;
  std::vector<std::string> types;  // RINEX 3 types (RINEX 2: the raw 2-char types)
};

class ObsParser {
 public:
  ObsParser(const std::string& text, const std::string& name) : r_(text, name) {}

  ObsData Parse() {
    const VersionLine v = ParseVersionLine(r_);
    if (v.file_type != 'O')
      r_.Fail(0, "file type " + Quote(string_view(&v.file_type, 1)) +
                     " is not observation data; expected 'O' in column 21");
    v_ = v;
    data_.header.version = VersionString(v.version);
    data_.header.marker_name.clear();  // what the file says, not the default
    const size_t end = ParseHeader();
    CheckTypeLists(end);
    BuildLayouts();
    if (v_.major == 3) {
      ParseBodyV3(end + 1);
    } else {
      ParseBodyV2(end + 1);
    }
    FillHeaderTypes();
    return std::move(data_);
  }

 private:
  size_t ParseHeader() {
    std::string time_sys;
    for (size_t i = 1; i < r_.size(); ++i) {
      const string_view l = r_[i];
      const string_view label = Label(l);
      if (label == "END OF HEADER") {
        SetTimeScale(time_sys, time_line_);
        return i;
      }
      if (label == "MARKER NAME") {
        data_.header.marker_name = Str(Trim(Sub(l, 0, 60)));
      } else if (label == "REC # / TYPE / VERS") {
        data_.header.receiver_type = Str(Trim(Sub(l, 20, 20)));
      } else if (label == "ANT # / TYPE") {
        data_.header.antenna_type = Str(Trim(Sub(l, 20, 20)));
      } else if (label == "APPROX POSITION XYZ") {
        double* xyz[3] = {&data_.header.approx_x_m, &data_.header.approx_y_m,
                          &data_.header.approx_z_m};
        for (int k = 0; k < 3; ++k) {
          if (ToDouble(Sub(l, 14 * k, 14), xyz[k]) == Num::kBad)
            r_.Fail(i, "non-numeric APPROX POSITION XYZ " + Quote(l) + "; expected 3F14.4");
        }
      } else if (label == "INTERVAL") {
        double dt = 0.0;
        const Num n = ToDouble(Sub(l, 0, 10), &dt);
        if (n == Num::kBad || (n == Num::kOk && dt < 0.0))
          r_.Fail(i, "bad INTERVAL " + Quote(l) + "; expected F10.3 seconds >= 0");
        if (n == Num::kOk) data_.header.interval_s = dt;
      } else if (label == "TIME OF FIRST OBS") {
        time_sys = Str(Trim(Sub(l, 48, 3)));
        time_line_ = i;
      } else {
        HandleTypeLine(i, l, label);
      }
    }
    r_.Fail(r_.size() - 1,
            "missing END OF HEADER; expected a line labelled END OF HEADER in columns 61-80 "
            "before the observations");
  }

  void SetTimeScale(const std::string& ts, size_t line) {
    if (ts.empty()) {
      time_scale_ = v_.sys == 'R' ? TimeScale::kGlo : v_.sys == 'C' ? TimeScale::kBdt : TimeScale::kGps;
    } else if (ts == "GPS" || ts == "GAL" || ts == "QZS" || ts == "IRN") {
      time_scale_ = TimeScale::kGps;
    } else if (ts == "BDT") {
      time_scale_ = TimeScale::kBdt;
    } else if (ts == "GLO") {
      time_scale_ = TimeScale::kGlo;
    } else {
      r_.Fail(line, "unsupported time system " + Quote(ts) +
                        " in TIME OF FIRST OBS; expected GPS, GAL, QZS, IRN, BDT or GLO");
    }
  }

  // observation type lines, in the header or in event records (flags 3, 4)
  void HandleTypeLine(size_t i, string_view l, string_view label) {
    if (v_.major == 3 && label == "SYS / # / OBS TYPES") {
      HandleTypesV3(i, l);
    } else if (v_.major == 2 && label == "# / TYPES OF OBSERV") {
      HandleTypesV2(i, l);
    }
  }

  TypeList* ListOf(char sys) {
    for (auto& t : lists_)
      if (t.sys == sys) return &t;
    return nullptr;
  }

  void HandleTypesV3(size_t i, string_view l) {
    const char sys = At(l, 0);
    TypeList* list = nullptr;
    if (sys != ' ') {
      if (!IsSystemLetter(sys))
        r_.Fail(i, "unknown satellite system " + Quote(string_view(&sys, 1)) +
                       " in SYS / # / OBS TYPES; expected one of G R E C J S I");
      int n = 0;
      if (ToInt(Sub(l, 3, 3), &n) != Num::kOk || n < 1 || n > kMaxObsTypes)
        r_.Fail(i, "bad number of observation types " + Quote(Sub(l, 3, 3)) +
                       "; expected I3 in columns 4-6, 1 to 999");
      list = ListOf(sys);
      if (!list) {
        lists_.push_back(TypeList{});
        list = &lists_.back();
      }
      list->sys = sys;
      list->announced = n;
      list->first_line = i;
      list->types.clear();
      pending_ = sys;
    } else {
      list = pending_ == 0 ? nullptr : ListOf(pending_);
      if (!list || static_cast<int>(list->types.size()) >= list->announced)
        r_.Fail(i, "SYS / # / OBS TYPES continuation line without a pending list; expected a "
                   "system letter in column 1");
    }
    for (int k = 0; k < 13 && static_cast<int>(list->types.size()) < list->announced; ++k) {
      const string_view t = Trim(Sub(l, 7 + 4 * k, 3));
      if (t.empty()) break;
      // "X1" (receiver channel, RINEX 3.04) has no attribute
      if (t.size() < 2 || t[0] < 'A' || t[0] > 'Z' || t[1] < '0' || t[1] > '9' ||
          (t.size() == 3 && !std::isalnum(static_cast<unsigned char>(t[2]))))
        r_.Fail(i, "bad observation type " + Quote(t) + " in SYS / # / OBS TYPES; expected a "
                   "RINEX 3 type such as C1C in columns " + std::to_string(8 + 4 * k) + "-" +
                   std::to_string(10 + 4 * k));
      std::string type(t);
      // RINEX 3.00/3.01 named BeiDou B1 band 1; 3.02 and later name it 2
      if (sys == 'C' && v_.version < 3.015 && type.size() == 3 && type[1] == '1') type[1] = '2';
      list->types.push_back(type);
    }
  }

  void HandleTypesV2(size_t i, string_view l) {
    TypeList* list = ListOf(' ');
    if (!IsBlank(Sub(l, 0, 6))) {
      int n = 0;
      if (ToInt(Sub(l, 0, 6), &n) != Num::kOk || n < 1 || n > kMaxObsTypes)
        r_.Fail(i, "bad number of observation types " + Quote(Sub(l, 0, 6)) +
                       "; expected I6 in columns 1-6, 1 to 999");
      if (!list) {
        lists_.push_back(TypeList{});
        list = &lists_.back();
      }
      list->announced = n;
      list->first_line = i;
      list->types.clear();
    } else if (!list || static_cast<int>(list->types.size()) >= list->announced) {
      r_.Fail(i, "# / TYPES OF OBSERV continuation line without a pending list; expected the "
                 "number of types in columns 1-6");
    }
    for (int k = 0; k < 9 && static_cast<int>(list->types.size()) < list->announced; ++k) {
      const string_view t = Trim(Sub(l, 10 + 6 * k, 2));
      if (t.empty()) break;
      if (t.size() != 2 || t[0] < 'A' || t[0] > 'Z' || t[1] < '0' || t[1] > '9')
        r_.Fail(i, "bad observation type " + Quote(t) + " in # / TYPES OF OBSERV; expected a "
                   "RINEX 2 type such as L1 in columns " + std::to_string(11 + 6 * k) + "-" +
                   std::to_string(12 + 6 * k));
      list->types.emplace_back(t);
    }
  }

  void CheckTypeLists(size_t at) {
    if (lists_.empty())
      r_.Fail(at, std::string("no observation types in the header; expected ") +
                      (v_.major == 3 ? "SYS / # / OBS TYPES" : "# / TYPES OF OBSERV") +
                      " lines before END OF HEADER");
    for (const auto& t : lists_) {
      if (static_cast<int>(t.types.size()) != t.announced) {
        std::string who = t.sys == ' ' ? std::string() : std::string(" of system ") + t.sys;
        r_.Fail(t.first_line, "observation type list" + who + " announces " +
                                  std::to_string(t.announced) + " types but lists " +
                                  std::to_string(t.types.size()) +
                                  "; expected continuation lines with the missing types");
      }
    }
  }

  void BuildLayouts() {
    layouts_.clear();
    for (const auto& t : lists_) {
      std::vector<Slot> slots;
      slots.reserve(t.types.size());
      for (const auto& raw : t.types) {
        const std::string type = v_.major == 2 ? MapV2Type(raw, t.types) : raw;
        Slot s;
        if (type.size() == 3 &&
            (type[0] == 'C' || type[0] == 'L' || type[0] == 'D' || type[0] == 'S')) {
          s.kind = type[0];
          s.code = type.substr(1);
        }
        slots.push_back(s);
      }
      layouts_.emplace_back(t.sys, std::move(slots));
    }
  }

  const std::vector<Slot>* LayoutOf(char sys) const {
    for (const auto& l : layouts_)
      if (l.first == sys || l.first == ' ') return &l.second;
    return nullptr;
  }

  // one observation field (F14.3, LLI, SSI) into sat
  void ReadField(size_t i, string_view field, const Slot& slot, int index, SatObs* sat) {
    double v = kNaN;
    const Num n = ToDouble(Sub(field, 0, 14), &v);
    const char lli = At(field, 14), ssi = At(field, 15);
    const bool bad_flag = (lli != ' ' && (lli < '0' || lli > '9')) ||
                          (ssi != ' ' && (ssi < '0' || ssi > '9'));
    if (n == Num::kBad || bad_flag)
      r_.Fail(i, "non-numeric observation field " + std::to_string(index + 1) + " of " +
                     sat->sat.ToString() + " " + Quote(field) +
                     "; expected F14.3 followed by an LLI and an SSI digit");
    if (n != Num::kOk || slot.kind == 0) return;
    SignalObs* s = sat->Find(slot.code);
    if (!s) {
      sat->signals.emplace_back();
      s = &sat->signals.back();
      s->code = slot.code;
    }
    switch (slot.kind) {
      case 'C': s->pseudorange_m = v; break;
      case 'L':
        s->phase_cyc = v;
        s->phase_lli = lli == ' ' ? 0 : lli - '0';
        break;
      case 'D': s->doppler_hz = v; break;
      case 'S': s->cn0_dbhz = v; break;
      default: break;
    }
  }

  // the satellite of a record; false for a system this project does not know (RINEX 2 only)
  bool ReadSatId(size_t i, string_view id, SatId* out) {
    std::string s(Sub(id, 0, 3));
    s.resize(3, ' ');
    if (s[0] == ' ' && v_.major == 2) s[0] = 'G';  // RINEX 2: blank is GPS
    if (v_.major == 2 && !IsSystemLetter(s[0]) && s[0] >= 'A' && s[0] <= 'Z') return false;
    if (!ParseSatId(s, out))
      r_.Fail(i, "bad satellite " + Quote(s) + "; expected a system letter and a 2-digit PRN such as G05");
    return true;
  }

  Calendar ReadEpochTime(size_t i, string_view l, const char* expected) {
    Calendar c;
    bool ok;
    if (v_.major == 3) {
      ok = ToInt(Sub(l, 2, 4), &c.year) == Num::kOk && ToInt(Sub(l, 7, 2), &c.month) == Num::kOk &&
           ToInt(Sub(l, 10, 2), &c.day) == Num::kOk && ToInt(Sub(l, 13, 2), &c.hour) == Num::kOk &&
           ToInt(Sub(l, 16, 2), &c.minute) == Num::kOk &&
           ToDouble(Sub(l, 18, 11), &c.second) == Num::kOk;
    } else {
      int yy = 0;
      ok = ToInt(Sub(l, 1, 2), &yy) == Num::kOk && ToInt(Sub(l, 4, 2), &c.month) == Num::kOk &&
           ToInt(Sub(l, 7, 2), &c.day) == Num::kOk && ToInt(Sub(l, 10, 2), &c.hour) == Num::kOk &&
           ToInt(Sub(l, 13, 2), &c.minute) == Num::kOk &&
           ToDouble(Sub(l, 15, 11), &c.second) == Num::kOk && yy >= 0 && yy <= 99;
      c.year = yy < 80 ? 2000 + yy : 1900 + yy;
    }
    if (!ok || !ValidCalendar(c))
      r_.Fail(i, "bad epoch time in " + Quote(l) + "; expected " + expected);
    return c;
  }

  // special records of an event epoch (flags 2-5): new type lists take effect
  void ReadSpecialRecords(size_t i, int count) {
    if (i + count >= r_.size())
      r_.Fail(i, "event epoch announces " + std::to_string(count) + " special records but the file "
                 "ends after " + std::to_string(r_.size() - 1 - i) + "; expected all of them (truncated record)");
    bool changed = false;
    for (int k = 1; k <= count; ++k) {
      const string_view l = r_[i + k];
      const string_view label = Label(l);
      if (label == "SYS / # / OBS TYPES" || label == "# / TYPES OF OBSERV") {
        HandleTypeLine(i + k, l, label);
        changed = true;
      }
    }
    if (changed) {
      CheckTypeLists(i + count);
      BuildLayouts();
    }
  }

  void ParseBodyV3(size_t i) {
    static const char* kExpected = "'> yyyy mm dd hh mm ss.sssssss  f nnn'";
    int last_count = -1;
    size_t last_epoch = 0;
    while (i < r_.size()) {
      const string_view l = r_[i];
      if (IsBlank(l)) {
        ++i;
        continue;
      }
      if (l[0] != '>') {
        SatId dummy;
        if (last_count >= 0 && l.size() >= 3 && IsSystemLetter(l[0]) && ParseSatId(Str(Sub(l, 0, 3)), &dummy))
          r_.Fail(i, "satellite count mismatch: the epoch at line " + std::to_string(last_epoch + 1) +
                         " announces " + std::to_string(last_count) +
                         " satellites but more satellite lines follow; expected an epoch line starting with '>'");
        r_.Fail(i, "bad epoch line " + Quote(l) + "; expected " + kExpected);
      }
      int flag = 0, count = 0;
      if (ToInt(Sub(l, 31, 1), &flag) != Num::kOk || flag < 0 || flag > 6)
        r_.Fail(i, "bad epoch flag in " + Quote(l) + "; expected a digit 0-6 in column 32 of " + kExpected);
      if (ToInt(Sub(l, 32, 3), &count) != Num::kOk || count < 0 || count > kMaxSatsPerEpoch)
        r_.Fail(i, "bad satellite count in " + Quote(l) + "; expected 0-999 in columns 33-35 of " + kExpected);
      if (flag >= 2 && flag <= 5) {
        ReadSpecialRecords(i, count);
        i += count + 1;
        last_count = -1;
        continue;
      }
      const Calendar c = ReadEpochTime(i, l, kExpected);
      if (i + count >= r_.size())
        r_.Fail(i, "epoch announces " + std::to_string(count) + " satellites but the file ends after " +
                       std::to_string(r_.size() - 1 - i) + "; expected one line per satellite (truncated record)");
      ObsEpoch ep;
      ep.t = ToGpsTime(c, time_scale_);
      ep.flag = flag;
      ep.sats.reserve(count);
      for (int k = 1; k <= count; ++k) {
        const string_view sl = r_[i + k];
        if (!sl.empty() && sl[0] == '>')
          r_.Fail(i + k, "satellite count mismatch: the epoch at line " + std::to_string(i + 1) +
                             " announces " + std::to_string(count) + " satellites, found " +
                             std::to_string(k - 1) + "; expected one line per satellite");
        if (flag == 6) continue;  // cycle slip records: not stored
        SatObs sat;
        ReadSatId(i + k, sl, &sat.sat);
        const std::vector<Slot>* layout = LayoutOf(static_cast<char>(sat.sat.sys));
        if (!layout)
          r_.Fail(i + k, "satellite " + sat.sat.ToString() + " of a system without SYS / # / OBS TYPES; "
                         "expected an observation type list for '" + static_cast<char>(sat.sat.sys) +
                         "' in the header");
        for (size_t m = 0; m < layout->size(); ++m) {
          const size_t pos = 3 + 16 * m;
          if (pos >= sl.size()) break;
          ReadField(i + k, Sub(sl, pos, 16), (*layout)[m], static_cast<int>(m), &sat);
        }
        Keep(std::move(sat), &ep);
      }
      if (flag != 6) data_.epochs.push_back(std::move(ep));
      last_count = count;
      last_epoch = i;
      i += count + 1;
    }
  }

  void ParseBodyV2(size_t i) {
    static const char* kExpected = "' yy mm dd hh mm ss.sssssss  f nnn' followed by the satellite list";
    while (i < r_.size()) {
      const string_view l = r_[i];
      if (IsBlank(l)) {
        ++i;
        continue;
      }
      int flag = 0, count = 0;
      if (ToInt(Sub(l, 28, 1), &flag) != Num::kOk || flag < 0 || flag > 6)
        r_.Fail(i, "bad epoch line " + Quote(l) + "; expected an epoch flag 0-6 in column 29 of " + kExpected);
      if (ToInt(Sub(l, 29, 3), &count) != Num::kOk || count < 0 || count > kMaxSatsPerEpoch)
        r_.Fail(i, "bad satellite count in " + Quote(l) + "; expected 0-999 in columns 30-32 of " + kExpected);
      if (flag >= 2 && flag <= 5) {
        ReadSpecialRecords(i, count);
        i += count + 1;
        continue;
      }
      const Calendar c = ReadEpochTime(i, l, kExpected);
      const std::vector<Slot>& layout = layouts_.front().second;
      const size_t lines_per_sat = (layout.size() + 4) / 5;
      const size_t list_lines = count <= 12 ? 1 : (count + 11) / 12;
      const size_t total = list_lines + count * lines_per_sat;
      if (i + total > r_.size())
        r_.Fail(i, "epoch announces " + std::to_string(count) + " satellites (" + std::to_string(total) +
                       " lines) but the file ends after " + std::to_string(r_.size() - i) +
                       " lines; expected the complete record (truncated record)");
      ObsEpoch ep;
      ep.t = ToGpsTime(c, time_scale_);
      ep.flag = flag;
      ep.sats.reserve(count);
      std::vector<SatObs> sats(count);
      std::vector<bool> known(count, true);
      for (int s = 0; s < count; ++s) {
        const size_t li = i + s / 12;
        const string_view ll = r_[li];
        if (li > i && !IsBlank(Sub(ll, 0, 32)))
          r_.Fail(li, "satellite count mismatch: the epoch at line " + std::to_string(i + 1) +
                          " announces " + std::to_string(count) + " satellites; expected a continuation "
                          "of the satellite list (32 blanks, then 12 satellites per line)");
        const string_view id = Sub(ll, 32 + 3 * (s % 12), 3);
        if (IsBlank(id))
          r_.Fail(li, "satellite count mismatch: the epoch at line " + std::to_string(i + 1) +
                          " announces " + std::to_string(count) + " satellites but lists " +
                          std::to_string(s) + "; expected " + kExpected);
        known[s] = ReadSatId(li, id, &sats[s].sat);
      }
      size_t j = i + list_lines;
      for (int s = 0; s < count; ++s) {
        for (size_t q = 0; q < lines_per_sat; ++q, ++j) {
          if (!known[s]) continue;
          const string_view dl = r_[j];
          for (size_t m = 0; m < 5; ++m) {
            const size_t idx = q * 5 + m;
            if (idx >= layout.size() || 16 * m >= dl.size()) break;
            ReadField(j, Sub(dl, 16 * m, 16), layout[idx], static_cast<int>(idx), &sats[s]);
          }
        }
        if (known[s] && flag != 6) Keep(std::move(sats[s]), &ep);
      }
      if (flag != 6) data_.epochs.push_back(std::move(ep));
      i = j;
    }
  }

  // drops signals without values and satellites without signals
  static void Keep(SatObs sat, ObsEpoch* ep) {
    auto empty = [](const SignalObs& s) {
      return std::isnan(s.pseudorange_m) && std::isnan(s.phase_cyc) && std::isnan(s.doppler_hz) &&
             std::isnan(s.cn0_dbhz);
    };
    sat.signals.erase(std::remove_if(sat.signals.begin(), sat.signals.end(), empty), sat.signals.end());
    if (!sat.signals.empty()) ep->sats.push_back(std::move(sat));
  }

  void FillHeaderTypes() {
    auto& out = data_.header.obs_types;
    out.clear();
    if (v_.major == 3) {
      for (const auto& t : lists_) out.emplace_back(t.sys, t.types);
      return;
    }
    std::vector<std::string> mapped;
    for (const auto& raw : lists_.front().types) {
      const std::string m = MapV2Type(raw, lists_.front().types);
      if (!m.empty()) mapped.push_back(m);
    }
    std::vector<char> systems;
    if (v_.sys == ' ' || v_.sys == 'G') {
      systems.push_back('G');
    } else if (v_.sys != 'M' && IsSystemLetter(v_.sys)) {
      systems.push_back(v_.sys);
    } else {
      for (char s : std::string("GRESCJI")) {
        bool seen = false;
        for (const auto& ep : data_.epochs) {
          for (const auto& sat : ep.sats) seen = seen || static_cast<char>(sat.sat.sys) == s;
          if (seen) break;
        }
        if (seen) systems.push_back(s);
      }
    }
    for (char s : systems) out.emplace_back(s, mapped);
  }

  Reader r_;
  VersionLine v_;
  ObsData data_;
  std::vector<TypeList> lists_;
  std::vector<std::pair<char, std::vector<Slot>>> layouts_;
  char pending_ = 0;
  size_t time_line_ = 0;
  TimeScale time_scale_ = TimeScale::kGps;
};


}  // namespace

ObsData ParseRinexObs(const std::string& text, const std::string& name_for_errors) {
  return ObsParser(text, name_for_errors).Parse();
}

ObsData ReadRinexObs(const std::string& path) { return ParseRinexObs(ReadFileOrThrow(path), path); }

}  // namespace gvo::gnss
