#include "tools/gnss_quality/gnss_stats_inputs.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensors/common/error.h"

namespace gvo::tools {

TruthSource TruthSource::Static(const Eigen::Vector3d& r_ecef_m, const std::string& description) {
  TruthSource t;
  t.static_ = true;
  TimedPoint p;
  p.r = r_ecef_m;
  t.samples_.push_back(p);
  t.description_ = description;
  return t;
}

TruthSource TruthSource::Trajectory(std::vector<TimedPoint> antenna, double max_gap_s,
                                    const std::string& description) {
  if (antenna.empty()) throw InputError(description + ": the truth has no samples");
  for (size_t i = 1; i < antenna.size(); ++i)
    if (!(antenna[i].t_s > antenna[i - 1].t_s))
      throw InputError(description + ": truth sample " + std::to_string(i + 1) + ": times must increase");
  TruthSource t;
  t.samples_ = std::move(antenna);
  t.max_gap_s_ = max_gap_s;
  t.description_ = description;
  return t;
}

TruthSource TruthSource::FromTruth(const Truth& truth, double max_gap_s) {
  const std::string d = std::string(TruthFormatName(truth.format)) + " " + truth.path;
  if (truth.is_static()) return Static(truth.antenna.at(0).r, d);
  return Trajectory(truth.antenna, max_gap_s, d);
}

bool TruthSource::PositionAt(double t_s, Eigen::Vector3d* r) const {
  if (samples_.empty()) return false;
  if (static_) {
    *r = samples_[0].r;
    return true;
  }
  return PositionAtTime(samples_, t_s, max_gap_s_, r);
}

bool TruthSource::VelocityAt(double t_s, Eigen::Vector3d* v) const {
  if (static_) {
    *v = Eigen::Vector3d::Zero();
    return !samples_.empty();
  }
  Eigen::Vector3d r0, r1;
  if (!PositionAt(t_s - 0.5, &r0) || !PositionAt(t_s + 0.5, &r1)) return false;
  *v = r1 - r0;
  return true;
}

RawLli RawPhaseLli(const gnss::ObsData& obs, const std::vector<est::EpochMeasurements>& epochs) {
  RawLli out;
  out.reserve(epochs.size());
  size_t k = 0;
  for (const auto& e : obs.epochs) {
    if (e.flag > 1) continue;  // as SelectL1
    if (k >= epochs.size()) break;
    std::map<gnss::SatId, int> lli;
    for (const auto& m : epochs[k].sats) {
      for (const auto& s : e.sats) {
        if (s.sat != m.sat) continue;
        if (const gnss::SignalObs* sig = s.Find(m.code)) lli[m.sat] = sig->phase_lli;
      }
    }
    out.push_back(std::move(lli));
    ++k;
  }
  if (out.size() != epochs.size())
    throw std::invalid_argument("RawPhaseLli: the epochs do not come from this observation data");
  return out;
}

}  // namespace gvo::tools
