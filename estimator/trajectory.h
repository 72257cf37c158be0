// What every estimator returns: one estimate per epoch, in the local ENU
// frame g whose origin the estimator chose from the data.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::est {

struct EstimatedEpoch {
  gnss::GpsTime t;                                   // the epoch's reception time
  Eigen::Matrix4d T_vg = Eigen::Matrix4d::Identity();  // vehicle from g
  bool has_orientation = false;                      // false: orientation is not estimated
  Eigen::Vector3d r_antenna_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();  // body [nu; omega]
  int satellites = 0;                                // satellites used at this epoch
  double update_us = 0.0;                            // time spent on this epoch
};

struct Trajectory {
  std::string method;
  gnss::LocalFrame frame;                            // g
  Eigen::Vector3d r_rv_inv = Eigen::Vector3d::Zero();  // lever arm used
  // true: EstimatedEpoch::velocity is estimated and the states are joined by
  // the WNOA motion prior, whose posterior mean (wnoa_interpolation.h) is the
  // trajectory between epochs (TDCP). SPP and Doppler estimate no angular
  // rate and no motion model joins their epochs: false, velocity left zero.
  bool has_velocity = false;
  std::vector<EstimatedEpoch> epochs;
};

}  // namespace gvo::est
