// The TDCP filter's continuous-time trajectory between two estimated states:
// the posterior mean of the white-noise-on-acceleration (WNOA) prior on SE(3)
// (Anderson and Barfoot, IROS 2015, "Full STEAM ahead"; Barfoot, "State
// Estimation for Robotics", sec. 11.3), in this repository's conventions.
//
// Conventions (factors.h): T = T_vg (vehicle from g), w = [nu; omega] the
// body velocity of the vehicle in v, with dT/dt T^-1 = -w^ (so a constant w
// gives T(t) = Exp(-t w) T(0)). Between the states (t1, T1, w1) and
// (t2, T2, w2) the local variable xi(tau) = Log(T(tau) T1^-1) has
//   xi(t1) = 0,                       xi_dot(t1) = -w1,
//   xi(t2) = xi21 = Log(T2 T1^-1),    xi_dot(t2) = -J^-1(xi21) w2,
// the endpoint states of WnoaFactor's error. Under WNOA each degree of
// freedom of xi is once-integrated white noise; with a diagonal Qc the
// posterior mean given the two endpoint states,
//   gamma(tau) = Lambda(tau) gamma1 + Psi(tau) gamma2,   gamma = [xi; xi_dot],
//   Psi = Q(tau - t1) Phi(t2, tau)^T Q(t2 - t1)^-1,
//   Lambda = Phi(tau, t1) - Psi Phi(t2, t1),
// does not depend on Qc and is the cubic Hermite spline through the endpoint
// values and slopes. Then T(tau) = Exp(xi(tau)) T1 and
// w(tau) = -J(xi(tau)) xi_dot(tau).
//
// Pitfalls:
// - xi21 is Log's rotation of at most pi: the interval must hold less than
//   half a turn (the filter assumes the same; 1 Hz vehicles turn far less).
// - Times are doubles; GPS seconds since 1980 resolve 2.4e-7 s, which moves
//   a vehicle by well under a micrometre at road speeds.
#pragma once

#include <Eigen/Core>

#include "sensors/common/lie.h"

namespace gvo::est {

// A state of the trajectory at a time.
struct WnoaState {
  double t_s = 0.0;                                    // time, seconds
  Eigen::Matrix4d T_vg = Eigen::Matrix4d::Identity();  // pose: vehicle from g
  Vector6d w = Vector6d::Zero();                       // body velocity [nu; omega], in v
};

// The posterior mean at t_s between the states a and b (a.t_s <= t_s <= b.t_s,
// a.t_s < b.t_s); the result's t_s is t_s. Exact for a constant body
// velocity; returns a at t1, and b (to rounding) at t2. Throws std::invalid_argument
// for a t_s outside the interval or an empty interval.
WnoaState InterpolateWnoa(const WnoaState& a, const WnoaState& b, double t_s);

}  // namespace gvo::est
