// Low-level field parsing shared by the RINEX readers (rinex_obs.cc,
// rinex_nav.cc) and the bounds the writer shares with them. Internal to
// sensors/gnss: the public API is rinex.h.
//
// RINEX is a fixed-column format: fields are taken by column (Sub), never by
// whitespace, short lines read as blank-padded, and blank fields are reported
// as such (Num::kBlank) so that each reader decides what a missing value means.
#pragma once

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include "sensors/gnss/gps_time.h"

namespace gvo::gnss::rinex {

using std::string_view;

// bounds implied by the field widths (I3)
constexpr int kMaxSatsPerEpoch = 999;
constexpr int kMaxObsTypes = 999;

// the lines of text, without "\n" or "\r\n"
std::vector<string_view> SplitLines(const std::string& text);

// columns [pos, pos + n) of s, clipped to the line (short lines are blank-padded)
inline string_view Sub(string_view s, size_t pos, size_t n) {
  if (pos >= s.size()) return {};
  return s.substr(pos, std::min(n, s.size() - pos));
}

inline string_view Trim(string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

inline bool IsBlank(string_view s) { return Trim(s).empty(); }

inline char At(string_view s, size_t pos) { return pos < s.size() ? s[pos] : ' '; }

// the header label of columns 61-80
inline string_view Label(string_view line) { return Trim(Sub(line, 60, 20)); }

// a printable excerpt of a line for error messages
std::string Quote(string_view s);

inline std::string Str(string_view s) { return std::string(s); }

enum class Num { kBlank, kOk, kBad };

// a Fortran number (I, F, E or D format); locale independent
Num ToDouble(string_view f, double* v);

// a decimal integer of at most 9 digits
Num ToInt(string_view f, int* v);

// a double that holds an integer flag or count (no UB on huge values)
bool DoubleToInt(double v, int* out);

// The lines of a file being read, and its name for the error messages. The
// text must outlive the Reader (the lines are views into it).
class Reader {
 public:
  Reader(const std::string& text, const std::string& name) : name_(name), lines_(SplitLines(text)) {}
  size_t size() const { return lines_.size(); }
  string_view operator[](size_t i) const { return lines_[i]; }
  // throws "NAME:LINE: message" for the 0-based line index i
  [[noreturn]] void Fail(size_t i, const std::string& message) const;
  const std::string& name() const { return name_; }

 private:
  const std::string& name_;
  std::vector<string_view> lines_;
};

struct VersionLine {
  double version = 0.0;
  int major = 0;
  char file_type = ' ';
  char sys = ' ';
};

// The RINEX VERSION / TYPE line (line 1): version 2.xx or 3.00-3.05, file
// type (column 21) and satellite system (column 41); otherwise Fail.
VersionLine ParseVersionLine(const Reader& r);

// calendar fields within the ranges a RINEX time can hold
bool ValidCalendar(const Calendar& c);

}  // namespace gvo::gnss::rinex
