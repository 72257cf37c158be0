// The shipped default constellation, for tests that need a sky.
#pragma once

#include <string>
#include <vector>

#include "sensors/common/atomic_file.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/constellation.h"

namespace gvo::testing {

inline std::string DefaultTlePath() { return std::string(GVO_SOURCE_DIR) + "/scenarios/data/gnss_tle_20201201.txt"; }

inline std::vector<gnss::KeplerEphemeris> DefaultMasters() {
  const auto tles = gnss::ParseTleSet(ReadFileOrThrow(DefaultTlePath()), DefaultTlePath());
  Rng rng(20201201);
  std::vector<gnss::KeplerEphemeris> out;
  for (const auto& t : tles) out.push_back(gnss::MasterEphemeris(t, &rng));
  return out;
}

inline gnss::NavData DefaultBroadcast(const gnss::GpsTime& start, const gnss::GpsTime& end) {
  return gnss::GenerateBroadcast(DefaultMasters(), start, end, gnss::ConstellationOptions{});
}

}  // namespace gvo::testing
