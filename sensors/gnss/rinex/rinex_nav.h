// RINEX navigation files: the reader, version 2.xx GPS ("N") and 3.00-3.05
// (GPS, Galileo, BeiDou or mixed). GPS, Galileo and (RINEX 3) BeiDou records are
// stored, BeiDou's BDT toe and toc moved to GPS time; GLONASS, SBAS, QZSS and IRNSS
// records are read past and dropped (GLONASS's state vectors are not Keplerian).
//
// Contract:
//   - malformed input throws gvo::InputError "FILE:LINE: what is wrong;
//     expected ...". Any byte sequence either parses or throws InputError:
//     the reader never reads out of bounds and never allocates more than a
//     small multiple of the input size.
//   - exponents may be written with 'D' or 'E'; fields are read by
//     fixed columns (19 wide from column 5 in RINEX 3, column 4 in RINEX 2),
//     never by whitespace, since values may touch each other. Toe takes the
//     week number of the record, then moves by whole weeks to the week
//     nearest toc (some writers give the week of transmission). Blank fields
//     read as 0 (sqrt(A), Toe and the week must be present), a blank or zero
//     fit interval as 4 h. Galileo: IODnav goes to
//     iode and iodc, BGD E5b/E1 to tgd_s, BGD E5a/E1 to bgd_e5a_s, the GAL
//     week (aligned with GPS weeks) to toe. Records that cannot be evaluated
//     (eccentricity outside [0, 1) or sqrt(A) <= 0) are dropped.
#pragma once

#include <string>
#include <vector>

#include "sensors/gnss/ephemeris.h"

namespace gvo::gnss {

// Parses a RINEX 2.xx GPS or 3.0x navigation file.
NavData ParseRinexNav(const std::string& text, const std::string& name_for_errors);
// Reads and parses a file; throws InputError if it cannot be read.
NavData ReadRinexNav(const std::string& path);
// Reads several files (one per constellation, as stations publish them) into one,
// indexed (NavData::BuildIndex): the ephemerides in the files' order, the first file's
// ionosphere parameters and leap seconds that has them. Empty paths are skipped.
NavData ReadRinexNavFiles(const std::vector<std::string>& paths);

}  // namespace gvo::gnss
