// What `gvo gnss-stats` scores besides the epochs and the navigation data
// (tools/gnss_quality/gnss_stats.h): the truth, the raw LLI digits, and the inputs as the
// report names them.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/gnss/observables.h"
#include "sensors/gnss/observation.h"
#include "tools/eval/evaluate.h"

namespace gvo::tools {

// Where the antenna was: a static point, or a trajectory interpolated linearly.
class TruthSource {
 public:
  TruthSource() = default;
  static TruthSource Static(const Eigen::Vector3d& r_ecef_m, const std::string& description);
  // antenna: ECEF, times strictly increasing (InputError otherwise). Samples
  // further apart than max_gap_s are not interpolated across.
  static TruthSource Trajectory(std::vector<TimedPoint> antenna, double max_gap_s, const std::string& description);
  // A loaded truth (evaluate.h): static point or trajectory of antenna positions.
  static TruthSource FromTruth(const Truth& truth, double max_gap_s);

  bool is_static() const { return static_; }
  const std::string& description() const { return description_; }
  const std::vector<TimedPoint>& samples() const { return samples_; }
  // Antenna position at t_s (GPS seconds since 1980-01-06); false outside the
  // coverage or inside a gap.
  bool PositionAt(double t_s, Eigen::Vector3d* r_ecef_m) const;
  // Central difference over +-0.5 s (zero for a static point); false when
  // either end is not covered.
  bool VelocityAt(double t_s, Eigen::Vector3d* v_ecef_mps) const;

 private:
  bool static_ = false;
  std::vector<TimedPoint> samples_;
  double max_gap_s_ = 2.5;
  std::string description_;
};

// The LLI digits of the phase of each satellite of SelectL1's output, on the
// signal SelectL1 picked: one map per EpochMeasurements (parallel vectors).
using RawLli = std::vector<std::map<gnss::SatId, int>>;
RawLli RawPhaseLli(const gnss::ObsData& obs, const std::vector<est::EpochMeasurements>& epochs);

// The inputs as the report names them.
struct GnssStatsInputs {
  std::string obs, nav, truth;
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();
  bool lever_arm_given = false;
};

}  // namespace gvo::tools
