// RINEX writers: RINEX 3.03 observation and navigation files that RTKLIB
// 2.4.3 reads. The output depends only on the input and the options (fixed
// column formatting through snprintf in the "C" number format; the creation
// date is an option), so the same input gives the same bytes.
//
// Pitfalls:
//   - observations are F14.3: values that do not fit (below -999999999.999 or
//     above 9999999999.999) and NaN are written blank; values are rounded to
//     1e-3. Epoch times are rounded to 1e-7 s.
//   - the observation types written per system are those of
//     ObsHeader::obs_types restricted to C/L/D/S types; systems that appear in
//     the epochs but not in obs_types get "C L D S" for every code seen, in
//     order of first appearance (types that carry at least one value). Signals
//     whose type is not in the list are not written; without any type at all,
//     "G C1C" is declared so that the file stays valid. Epochs with flags other
//     than 0 and 1 are not written.
//   - the LLI is written on the phase field only (0 is written blank); the
//     SSI on pseudorange and phase is derived from C/N0:
//     min(max(int(cn0 / 6), 1), 9).
//   - navigation: only GPS and Galileo ephemerides are written (others are
//     skipped); toc is rounded to whole seconds (RINEX 3 has integer seconds);
//     values are printed with 13 significant digits. The header iono
//     coefficients are D12.4 (5 significant digits) by the format.
//     A fit interval of 0 h reads back as 4 h.
#pragma once

#include <string>
#include <vector>

#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/observation.h"

namespace gvo::gnss {

struct RinexWriteOptions {
  std::string program = "gvo-testbed";  // PGM / RUN BY / DATE, A20 each
  std::string run_by = "gvo";
  // "yyyymmdd hhmmss zone" creation date; supplied by the caller so that the
  // output is reproducible.
  std::string date = "19800106 000000 UTC";
  std::string marker_type = "NON_GEODETIC";
  std::string observer = "gvo";
  std::string agency = "gvo";
  std::vector<std::string> comments;  // one COMMENT line each (A60, cut)
  // The header fields fit their columns (program, run_by, marker_type, observer: 20
  // characters; agency 40), the date is "yyyymmdd hhmmss zone", and no field or comment
  // holds a line break or a non-printable character; false with the field named.
  bool IsValid(std::string* why) const;
};

// The RINEX 3.03 observation file of data, as text.
std::string FormatRinexObs(const ObsData& data, const RinexWriteOptions& opt = {});
// Writes FormatRinexObs() through gvo::AtomicFile: the file appears whole or
// not at all. Throws std::runtime_error on I/O failure.
void WriteRinexObs(const std::string& path, const ObsData& data,
                   const RinexWriteOptions& opt = {});

// The RINEX 3.03 navigation file of nav ("G: GPS", "E: GALILEO" or
// "M: MIXED"). Throws std::invalid_argument on a non-finite ephemeris value.
std::string FormatRinexNav(const NavData& nav, const RinexWriteOptions& opt = {});
void WriteRinexNav(const std::string& path, const NavData& nav,
                   const RinexWriteOptions& opt = {});

}  // namespace gvo::gnss
