// Small text helpers shared by the file readers and reports of tools/.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "sensors/gnss/wgs84.h"

namespace gvo::tools {

// Removes leading and trailing spaces, tabs and carriage returns.
std::string Trim(const std::string& s);
// Splits a line at commas and trims each field ("a, b," gives {"a", "b", ""}).
std::vector<std::string> SplitComma(const std::string& line);
// Splits a line at runs of whitespace ("a  b\tc" gives {"a", "b", "c"}).
std::vector<std::string> SplitSpace(const std::string& line);

// A whole field as a finite number (strtod syntax, nothing left over).
bool ParseFinite(const std::string& field, double* v);
// A whole non-negative number of at most `digits` digits.
bool ParseWhole(const std::string& field, size_t digits, int* v);
// gps_week and tow_s fields -> GPS seconds since the epoch: a whole week in
// [0, 10000] and tow in [0, 604800).
bool ParseWeekTow(const std::string& week_field, const std::string& tow_field, double* t_s);
// lat_deg, lon_deg and h_m fields -> a geodetic point: latitude in [-90, 90], longitude in
// [-180, 360], ellipsoidal height in [-1e4, 1e6] m.
bool ParseGeodetic(const std::string& lat_field, const std::string& lon_field, const std::string& h_field,
                   gnss::Geodetic* g);
// The same from one "lat_deg lon_deg h_m" string (three fields separated by whitespace).
bool ParseLatLonHeight(const std::string& text, gnss::Geodetic* g);

// The lines of a regular file, each without a trailing '\r'. A folder or a
// missing file throws InputError "PATH: ...; <expected>".
std::vector<std::string> ReadLines(const std::string& path, const std::string& expected);
// True for a trimmed line that the readers skip: empty or a '#' comment.
bool Skippable(const std::string& trimmed);
// A CSV file with an exact header line; blank and '#' lines are skipped, and
// every later line goes to `row` as its trimmed comma-separated fields with its
// line number (row throws InputError on a bad row). A file without the header
// throws InputError.
void ReadHeaderCsv(const std::string& path, const std::string& header,
                   const std::function<void(const std::vector<std::string>& fields, int line)>& row);

// v with `decimals` decimals ("%.*f").
std::string FormatFixed(double v, int decimals);
// The same, "n/a" for NaN and infinities (tables of figures that may be missing).
std::string FormatFixedOrNa(double v, int decimals);

}  // namespace gvo::tools
