// Receiver profiles: named sets of the emulator's error-model parameters
// (gnss.receiver_profile in a scenario; docs/scenario.md). A profile is
// applied to the defaults before the scenario's own keys, so every key can
// still be overridden.
//
// - survey: today's defaults (a geodetic receiver in the open; the phase is
//   present whenever the code is). Calibration target: the Nagoya mosaic-X5
//   log (docs/gnss_stats.md).
// - ublox: a u-blox M8T-class receiver with a patch antenna on a car in an
//   urban canyon: low C/N0 with deep fades, phase lock lost at low C/N0, the
//   half-cycle bit (LLI bit 1) on about half the phase epochs, rare
//   undetected slips. Calibration target: the UrbanNav log (MEASURED.md).
// - phone: a smartphone (Pixel-class) in a car's cabin: a flat gain pattern,
//   the roof blocking the sky above the windows (CabinOptions),
//   accumulated-delta-range resets every few epochs, duty cycling, half cycles
//   that the log does not flag, receiver clock discontinuities. Calibration
//   target: the phone drive of MEASURED.md (its eight published statistics).
//
// The calibration is on per-satellite tracking statistics (gvo gnss-stats);
// see docs/scenario.md for the table and what does not match.
#pragma once

#include <string>
#include <vector>

#include "sensors/gnss/emulator/emulator.h"

namespace gvo::gnss {

// survey, ublox, phone (the first is the default).
const std::vector<std::string>& ReceiverProfileNames();

// Sets the profile's parameters in *o (on top of what is there). Returns
// false, leaving *o unchanged, for an unknown name.
bool ApplyReceiverProfile(const std::string& name, EmulatorOptions* o);

}  // namespace gvo::gnss
