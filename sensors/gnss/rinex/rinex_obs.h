// RINEX observation files: the reader, versions 2.xx (2.10, 2.11; GPS or
// mixed) and 3.00-3.05 (any constellation mix).
//
// Contract:
//   - malformed input throws gvo::InputError "FILE:LINE: what is wrong;
//     expected ...". Any byte sequence either parses or throws InputError:
//     the reader never reads out of bounds and never allocates more than a
//     small multiple of the input size (counts in the file are bounded by
//     their field widths: at most 999 satellites per epoch, 999 observation
//     types per system).
//   - blank fields are missing values (NaN). A signal is stored when at least
//     one of its C/L/D/S values is present; a satellite when at least one of
//     its signals is. Observation types other than C, L, D and S (such as
//     "X1", the receiver channel) stay in the header list but are not stored.
//   - phase_lli is the LLI digit of the phase field when the phase value is
//     present. Some receivers write an LLI with a blank phase value: the phase
//     is then NaN and the LLI is dropped (a consumer must treat any missing
//     phase as a break of continuity anyway).
//   - RINEX 2 observation types become RINEX 3 band+attribute codes:
//     C1 L1 D1 S1 -> "1C", P1 -> "1P", P2 L2 D2 S2 -> "2P", C2 -> "2C"
//     (L2 D2 S2 -> "2C" when the file has C2 but no P2; likewise L1 D1 S1 ->
//     "1P" when the file has P1 but no C1), band 5/6/7/8 -> "5X"/"6X"/...
//     ObsHeader::obs_types then lists the translated codes ("C1C", "C2P",
//     ...), per system present (per system seen in the data for mixed files).
//   - RINEX 3.00/3.01 BeiDou band "1" (B1) is renamed to "2" as in 3.02.
//   - epoch flags 0 and 1 are stored; epochs with flags 2-5 (events: their
//     special records are skipped using the record count, but new observation
//     type lists in them are applied) and 6 (cycle slip records) are skipped.
//   - epoch times are converted to GPS time. The time system comes from
//     "TIME OF FIRST OBS" (GPS, GAL, QZS and IRN are GPS time; BDT is
//     GPST - 14 s; GLO is UTC(SU) + 3 h); when it is blank the file's system
//     decides (GPS for GPS and mixed files).
#pragma once

#include <string>

#include "sensors/gnss/observation.h"

namespace gvo::gnss {

// Parses a RINEX 2.xx or 3.0x observation file held in text; name_for_errors
// is the file name used in error messages.
ObsData ParseRinexObs(const std::string& text, const std::string& name_for_errors);
// Reads and parses a file; throws InputError if it cannot be read.
ObsData ReadRinexObs(const std::string& path);

}  // namespace gvo::gnss
