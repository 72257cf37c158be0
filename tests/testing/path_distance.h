// The distance from a point to a waypoint path, by brute force over the path
// sampled every centimetre: an independent check on the follower's own
// nearest-point search (sim/path_follower.cc).
#pragma once

#include <algorithm>

#include <Eigen/Core>

#include "sim/path_trajectory.h"

namespace gvo::testing {

inline double DistanceToPath(const sim::PathTrajectory& path, const Eigen::Vector2d& p) {
  double best = 1e300;
  for (double s = 0.0; s <= path.path_length_m() + 0.005; s += 0.01) {
    Eigen::Vector3d q, t;
    path.PointAt(s, &q, &t);
    best = std::min(best, (q.head<2>() - p).norm());
  }
  return best;
}

}  // namespace gvo::testing
