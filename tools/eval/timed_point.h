// A position at a time: the sample type that the evaluation modules share.
#pragma once

#include <Eigen/Core>

namespace gvo::tools {

// A position at a time; t_s is GPS seconds since 1980-01-06 (week * 604800 + tow).
struct TimedPoint {
  double t_s = 0.0;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
};

}  // namespace gvo::tools
