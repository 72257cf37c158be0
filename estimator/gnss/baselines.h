// The paper's two single-receiver baselines, run on the same data and scored
// the same way as TDCP:
// - SPP: each epoch's pseudorange position on its own;
// - Doppler: the Doppler velocity integrated (trapezoidal rule) from the
//   first valid SPP position. Epochs without a velocity carry the last one;
//   epochs without a fix are timed by the last fix's clock and drift.
// Both report the antenna; the vehicle pose is the antenna minus the lever
// arm at the heading of the velocity (orientation is not estimated).
#pragma once

#include <vector>

#include "estimator/gnss/observables.h"
#include "estimator/gnss/spp.h"
#include "estimator/trajectory.h"

namespace gvo::est {

Trajectory RunSppTrajectory(const std::vector<EpochMeasurements>& epochs, const gnss::NavData& nav,
                            const Eigen::Vector3d& r_rv_inv, const SppOptions& opt);

Trajectory RunDopplerTrajectory(const std::vector<EpochMeasurements>& epochs, const gnss::NavData& nav,
                                const Eigen::Vector3d& r_rv_inv, const SppOptions& opt);

}  // namespace gvo::est
