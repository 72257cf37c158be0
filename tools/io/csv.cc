#include "tools/io/csv.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/gnss/gps_time.h"

namespace gvo::tools {

namespace fs = std::filesystem;

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> f;
  for (size_t b = 0;;) {
    const size_t e = line.find(',', b);
    f.push_back(Trim(line.substr(b, e == std::string::npos ? std::string::npos : e - b)));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return f;
}

std::vector<std::string> SplitSpace(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> f;
  for (std::string w; in >> w;) f.push_back(w);
  return f;
}

bool ParseFinite(const std::string& field, double* v) {
  if (field.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size() && std::isfinite(*v);
}

bool ParseGeodetic(const std::string& lat_f, const std::string& lon_f, const std::string& h_f, gnss::Geodetic* g) {
  double lat, lon, h;
  if (!ParseFinite(lat_f, &lat) || !ParseFinite(lon_f, &lon) || !ParseFinite(h_f, &h)) return false;
  if (lat < -90 || lat > 90 || lon < -180 || lon > 360 || h < -1e4 || h > 1e6) return false;
  g->lat_rad = gnss::DegToRad(lat);
  g->lon_rad = gnss::DegToRad(lon);
  g->h_m = h;
  return true;
}

bool ParseLatLonHeight(const std::string& text, gnss::Geodetic* g) {
  const std::vector<std::string> f = SplitSpace(text);
  return f.size() == 3 && ParseGeodetic(f[0], f[1], f[2], g);
}

bool ParseWhole(const std::string& field, size_t digits, int* v) {
  if (field.empty() || field.size() > digits) return false;
  for (char c : field)
    if (c < '0' || c > '9') return false;
  *v = std::stoi(field);
  return true;
}

bool ParseWeekTow(const std::string& week_field, const std::string& tow_field, double* t_s) {
  int week = 0;
  double tow = 0;
  if (!ParseWhole(week_field, 5, &week) || week > 10000 || !ParseFinite(tow_field, &tow) || tow < 0 ||
      tow >= gnss::kSecondsPerWeek)
    return false;
  *t_s = week * gnss::kSecondsPerWeek + tow;
  return true;
}

std::vector<std::string> ReadLines(const std::string& path, const std::string& expected) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file; " + expected);
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": not a regular file; " + expected);
  std::istringstream in(ReadFileOrThrow(path));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
  }
  return lines;
}

bool Skippable(const std::string& trimmed) { return trimmed.empty() || trimmed[0] == '#'; }

void ReadHeaderCsv(const std::string& path, const std::string& header,
                   const std::function<void(const std::vector<std::string>& fields, int line)>& row) {
  const std::vector<std::string> lines = ReadLines(path, "expected a CSV file with the header '" + header + "'");
  bool have_header = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int n = static_cast<int>(i) + 1;
    const std::string t = Trim(lines[i]);
    if (Skippable(t)) continue;
    if (!have_header) {
      if (t != header) throw InputError(Where(path, n, "expected the header '" + header + "'"));
      have_header = true;
      continue;
    }
    row(SplitComma(t), n);
  }
  if (!have_header) throw InputError(path + ": empty file; expected the header '" + header + "'");
}

std::string FormatFixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string FormatFixedOrNa(double v, int decimals) { return std::isfinite(v) ? FormatFixed(v, decimals) : "n/a"; }

}  // namespace gvo::tools
