// Stage "channels" of the emulator (emulator.h): one channel per satellite of the navigation
// data, holding each stage's per-satellite state, and the receiver-wide streams. All the
// emulator's random streams are seeded here, each from StreamSeeds by its name (kStreamNames,
// kTrackingStreamNames, kTruthStreamNames); a satellite's stream adds the satellite's index
// (DeriveSeed(seed, SatId::Index())). The streams of the tracking model and of the TEC field
// are seeded (and draw) only when those models are on.
#pragma once

#include <map>

#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/emulator/error_process.h"
#include "sensors/gnss/emulator/multipath.h"
#include "sensors/gnss/emulator/propagation.h"
#include "sensors/gnss/emulator/satellite_truth.h"
#include "sensors/gnss/emulator/signal.h"
#include "sensors/gnss/emulator/tracking.h"

namespace gvo::gnss::emulator {

struct SatChannel {
  SatId sat;
  SatelliteTruthState truth;     // streams "orbit", "satellite_clock"
  PropagationState propagation;  // "ionosphere" (the line-of-sight residual)
  MultipathState multipath;      // "multipath"
  SignalState signal;            // "noise", "fading"
  TrackingState tracking;        // "cycle_slips", "ambiguity" and the tracking model's
};

// One channel per healthy GPS or Galileo satellite of nav that opt uses, in SatId order.
std::map<SatId, SatChannel> MakeChannels(const EmulatorOptions& opt, const NavData& nav);

// The receiver-wide streams.
struct ReceiverStreams {
  ReceiverStreams(const EmulatorOptions& opt, const NavData& nav);
  ReceiverClock clock;    // "receiver_clock"
  Atmosphere atmosphere;  // "troposphere", "ionosphere" (the common residual), "tec_waves"
  ReceiverEvents events;  // "duty_cycle", "clock_jumps"
};

}  // namespace gvo::gnss::emulator
