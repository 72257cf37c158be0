// SO(3) and SE(3): exponential and logarithm maps and their Jacobians.
//
// Conventions follow Barfoot, "State Estimation for Robotics" (2017):
// - A rotation C_ab maps coordinates in frame b to frame a. Exp(phi) returns
//   the rotation matrix of the rotation vector phi (right-handed, active).
// - A transformation T_ab = [C_ab r_ba_ina; 0 1] maps homogeneous points in b
//   to a. An se(3) vector is xi = [rho; phi]: translation part first.
// - Perturbations are on the left: T = Exp(dxi) * T_bar. The left Jacobians
//   J satisfy Exp(x + dx) ~= Exp(J(x) dx) Exp(x) for small dx.
// Pitfalls:
// - Log returns an angle in [0, pi]; near pi the axis sign is arbitrary (both
//   are correct rotation vectors). The left Jacobian inverse is singular at
//   2 pi only, so it is well defined on Log's whole range.
// - Small angles use series expansions below kSmallAngle; tests compare the
//   closed forms with the series on both sides of the switch.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gvo {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kSmallAngle = 1e-5;
// Below this angle the SE(3) Q coefficients use their series (their closed
// forms lose digits as 1/angle^4).
constexpr double kSeriesAngle = 0.1;

// Skew-symmetric matrix v^ such that v^ w = v x w.
Eigen::Matrix3d Hat(const Eigen::Vector3d& v);
// Inverse of Hat for a skew-symmetric matrix.
Eigen::Vector3d Vee(const Eigen::Matrix3d& m);
// 4x4 matrix xi^ of an se(3) vector.
Eigen::Matrix4d Hat6(const Vector6d& xi);
// 6x6 matrix xi^curlywedge (the se(3) adjoint of xi).
Matrix6d CurlyHat(const Vector6d& xi);

// SO(3).
Eigen::Matrix3d So3Exp(const Eigen::Vector3d& phi);
Eigen::Vector3d So3Log(const Eigen::Matrix3d& C);
Eigen::Matrix3d So3LeftJacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d So3LeftJacobianInverse(const Eigen::Vector3d& phi);
// Right Jacobians: J_r(phi) = J_l(-phi).
Eigen::Matrix3d So3RightJacobian(const Eigen::Vector3d& phi);

// SE(3).
Eigen::Matrix4d Se3Exp(const Vector6d& xi);
Vector6d Se3Log(const Eigen::Matrix4d& T);
Eigen::Matrix4d Se3Inverse(const Eigen::Matrix4d& T);
// Adjoint Ad(T) such that Ad(T) xi = Vee6(T xi^ T^-1).
Matrix6d Se3Adjoint(const Eigen::Matrix4d& T);
Matrix6d Se3LeftJacobian(const Vector6d& xi);
Matrix6d Se3LeftJacobianInverse(const Vector6d& xi);
// d(J^-1(xi) w) / d xi for a fixed w: the Bernoulli series
// J^-1(xi) = sum_n B_n / n! (xi^curlywedge)^n differentiated term by term and
// summed until the terms fall below double precision (a few terms for small
// rotations). The series converges for rotation angles below 2 pi, slowly
// near it: beyond kSeriesDerivativeAngle this falls back to central
// differences of the closed form (accurate to ~1e-9).
constexpr double kSeriesDerivativeAngle = 2.0;
Matrix6d Se3LeftJacobianInverseDerivative(const Vector6d& xi, const Vector6d& w);
// Builds T from a rotation and a translation.
Eigen::Matrix4d MakeTransform(const Eigen::Matrix3d& C, const Eigen::Vector3d& r);

}  // namespace gvo
