// Internal to tools/gnss_quality: what the gnss-stats modules share. The statistic families
// (gnss_stats_tracking, _doppler, _dd, _motion) read one system's SystemScope and fill its
// SystemStats; ComputeGnssStats (gnss_stats.cc) builds the scope. Not part of the public
// interface (tools/gnss_quality/gnss_stats.h).
#pragma once

#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/gnss/observables.h"
#include "estimator/tdcp/measurements.h"
#include "sensors/gnss/constants.h"
#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/wgs84.h"
#include "tools/gnss_quality/gnss_stats_inputs.h"
#include "tools/gnss_quality/gnss_stats_types.h"

namespace gvo::tools::gnss_stats_internal {

using gnss::kNaN;
constexpr double kC = gnss::kSpeedOfLight_mps;

inline bool ValidPhase(const est::SatMeasurement& m) { return std::isfinite(m.phase_cyc) && m.phase_cyc != 0.0; }

// The receiver position and clock of one epoch.
struct EpochContext {
  double t_s = 0.0;                 // receiver tag, GPS seconds
  bool has_position = false;
  bool from_truth = false;          // position interpolated from the truth
  bool spp_valid = false;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  double clock_m = 0.0;             // c * receiver clock offset
  gnss::GpsTime t_true;             // tag minus clock
};

// One scored-system satellite of one epoch, seen from the epoch's position.
struct SatGeo {
  const est::SatMeasurement* m = nullptr;
  const gnss::KeplerEphemeris* eph = nullptr;
  bool ok = false;                  // ephemeris and position known
  gnss::RangeSolution range;
  double el_rad = 0.0;
  int raw_lli = 0;
  est::tdcp::PhaseSat phase;        // with ok: the phase at the geometric transmit time, for the DDs
};

// The bin of x among increasing lower edges: the last edge at or below x (the first bin also
// takes what lies below it).
inline size_t EdgeBin(const std::vector<double>& lower_edges, double x) {
  size_t b = 0;
  while (b + 1 < lower_edges.size() && x >= lower_edges[b + 1]) ++b;
  return b;
}

// The antenna's motion over the epoch pair ending at an epoch, from the truth (truth mode).
struct PairMotion {
  bool truth = false;     // the truth covers both epochs and the pair has no gap
  bool moving = false;    // 0.5 m/s or more
  double speed_mps = 0.0;
  double turn_dps = kNaN; // against the previous pair, when both move
  Eigen::Vector3d disp = Eigen::Vector3d::Zero();
};
constexpr double kMovingMps = 0.5;

// Each satellite's phase arc at an epoch (arcs as in figure 2): its age in epochs, this one
// included, and whether LLI bit 1 is set. One map per epoch (PhaseArcStates).
struct ArcState {
  int age = 0;
  bool half = false;
};
using ArcStates = std::vector<std::map<gnss::SatId, ArcState>>;

// What every statistic family of one system reads.
struct SystemScope {
  gnss::System sys;
  const std::vector<est::EpochMeasurements>& epochs;
  const std::vector<EpochContext>& ctx;          // parallel to epochs
  const std::vector<std::vector<SatGeo>>& geo;   // parallel to epochs: the scored systems' satellites
  const TruthSource* truth;                      // null without a truth
  const std::vector<PairMotion>& motion;         // parallel to epochs (TruthPairMotion; all false without a truth)
  const GnssStatsOptions& o;
  double max_gap_s;                              // an epoch pair breaks at a longer gap
  bool have_raw;                                 // raw LLI digits given
  double mask;                                   // elevation mask (rad)
  const est::tdcp::PhaseModel& phase_model;      // the DDs' phase model (mask included)
  const gnss::KlobucharParams& iono;             // the navigation data's GPS coefficients
};

// The key of a system in stats.json and in the plot names: "G", "E", "C".
inline std::string SysKey(gnss::System s) { return std::string(1, static_cast<char>(s)); }

}  // namespace gvo::tools::gnss_stats_internal
