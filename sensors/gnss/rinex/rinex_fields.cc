#include "sensors/gnss/rinex/rinex_fields.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "sensors/common/error.h"

namespace gvo::gnss::rinex {

// the lines of text, without "\n" or "\r\n"
std::vector<string_view> SplitLines(const std::string& text) {
  std::vector<string_view> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    string_view l(text.data() + start, end - start);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back(l);
    start = end + 1;
  }
  return lines;
}

// a printable excerpt of a line for error messages
std::string Quote(string_view s) {
  std::string q = "\"";
  const size_t n = std::min<size_t>(s.size(), 80);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    q += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  if (s.size() > n) q += "...";
  return q + "\"";
}

// a Fortran number (I, F, E or D format); locale independent
Num ToDouble(string_view f, double* v) {
  f = Trim(f);
  if (f.empty()) return Num::kBlank;
  char buf[64];
  if (f.size() >= sizeof(buf)) return Num::kBad;
  size_t i = 0;
  if (f[0] == '+') {
    i = 1;
    if (f.size() == 1 || f[1] == '+' || f[1] == '-') return Num::kBad;
  }
  size_t n = 0;
  for (; i < f.size(); ++i) {
    const char c = f[i];
    buf[n++] = (c == 'D' || c == 'd') ? 'E' : c;
  }
  double x = 0.0;
  const auto r = std::from_chars(buf, buf + n, x, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != buf + n || !std::isfinite(x)) return Num::kBad;
  *v = x;
  return Num::kOk;
}

// a decimal integer of at most 9 digits
Num ToInt(string_view f, int* v) {
  f = Trim(f);
  if (f.empty()) return Num::kBlank;
  size_t i = 0;
  bool neg = false;
  if (f[0] == '-' || f[0] == '+') {
    neg = f[0] == '-';
    i = 1;
  }
  if (i == f.size() || f.size() - i > 9) return Num::kBad;
  int x = 0;
  for (; i < f.size(); ++i) {
    if (f[i] < '0' || f[i] > '9') return Num::kBad;
    x = x * 10 + (f[i] - '0');
  }
  *v = neg ? -x : x;
  return Num::kOk;
}

// a double that holds an integer flag or count (no UB on huge values)
bool DoubleToInt(double v, int* out) {
  if (!(v > -2e9 && v < 2e9)) return false;
  *out = static_cast<int>(std::llround(v));
  return true;
}

void Reader::Fail(size_t i, const std::string& message) const {
  throw InputError(Where(name_, static_cast<int>(std::min<size_t>(i + 1, 2000000000)), message));
}

VersionLine ParseVersionLine(const Reader& r) {
  if (r.size() == 0) r.Fail(0, "empty file; expected a RINEX header starting with RINEX VERSION / TYPE");
  const string_view l = r[0];
  if (Label(l) != "RINEX VERSION / TYPE")
    r.Fail(0, "first line " + Quote(l) +
                  " is not a RINEX VERSION / TYPE line; expected the label in columns 61-80");
  VersionLine v;
  if (ToDouble(Sub(l, 0, 9), &v.version) != Num::kOk)
    r.Fail(0, "bad RINEX version " + Quote(Sub(l, 0, 9)) + "; expected F9.2 in columns 1-9");
  if (v.version >= 2.0 && v.version < 2.995) {
    v.major = 2;
  } else if (v.version >= 2.995 && v.version < 3.055) {
    v.major = 3;
  } else {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.2f", v.version);
    r.Fail(0, std::string("unsupported RINEX version ") + buf +
                  "; expected 2.xx (such as 2.10, 2.11) or 3.00-3.05");
  }
  v.file_type = At(l, 20);
  v.sys = At(l, 40);
  return v;
}

bool ValidCalendar(const Calendar& c) {
  return c.year >= 1980 && c.year <= 2199 && c.month >= 1 && c.month <= 12 && c.day >= 1 &&
         c.day <= 31 && c.hour >= 0 && c.hour <= 23 && c.minute >= 0 && c.minute <= 59 &&
         c.second >= 0.0 && c.second < 61.0;
}

}  // namespace gvo::gnss::rinex
