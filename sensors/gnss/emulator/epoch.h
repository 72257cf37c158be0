// What every stage of the emulator (emulator.h) knows about the receiver at one epoch, and the
// argument of the processes that run in time or in distance travelled.
#pragma once

#include <Eigen/Core>

#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::gnss::emulator {

// The step of the finite differences that give the geometric rates (s).
constexpr double kRateStep_s = 0.01;

// The argument of a process that runs in time (speed_ref 0) or in time_rate t + distance /
// speed_ref: integrated by the trapezoid over the epochs' speeds; rate is its derivative.
struct ProcessArgument {
  double speed_ref_mps = 0.0, time_rate = 0.0;
  double value = 0.0, rate = 1.0;
  void Advance(bool first, double t_rel, double speed_mps, double interval_s) {
    if (speed_ref_mps <= 0.0) {
      value = t_rel;
      rate = 1.0;
      return;
    }
    const double now = time_rate + speed_mps / speed_ref_mps;
    if (!first) value += 0.5 * (now + rate) * interval_s;
    rate = now;
  }
};

// The receiver at one epoch, as the driver (emulator.cc) fills it before the stages run.
struct ReceiverEpoch {
  GpsTime T;                   // the receiver's time tag
  GpsTime t;                   // the true reception time, T - bias_s
  double t_rel = 0.0;          // t minus the first tag, s
  double bias_s = 0.0;         // receiver clock bias (with the tracking model's jumps), s
  double drift = 0.0;          // and drift, s/s
  Eigen::Vector3d r_rx = Eigen::Vector3d::Zero();  // antenna position at t, ECEF, m
  Eigen::Vector3d v_rx = Eigen::Vector3d::Zero();  // and velocity, m/s
  Geodetic geo;                // the antenna's geodetic position
  LocalFrame local;            // and its ENU frame
  double mp_arg_s = 0.0;       // the multipath processes' argument (EmulatorOptions::mp_speed_ref_mps)
  double mp_arg_rate = 1.0;    // and its rate
  double fade_arg_s = 0.0;     // the fading's argument (TrackingOptions::fading_speed_ref_mps)
  double motion_factor = 0.0;  // min(1, speed / TrackingOptions::motion_loss_speed_mps)
  // the share of the satellites above the mask whose line of sight the world blocks, and the
  // scale it gives the fading and the motion deficit (TrackingOptions::clutter_ref_share; 1: off)
  double blocked_share = 0.0;
  double clutter = 1.0;
  bool duty_off = false;       // duty cycling: no phase at all at this epoch
  // the antenna's attitude (antenna to ECEF; the vehicle's frame) at t and kRateStep_s on; only
  // when wind-up, the vehicle's scatterers or the cabin ask for it and the trajectory has one
  bool have_attitude = false;
  Eigen::Matrix3d C_ea = Eigen::Matrix3d::Identity(), C_ea_next = Eigen::Matrix3d::Identity();
};

}  // namespace gvo::gnss::emulator
