// The factors of the odometry graph, with analytic Jacobians.
//
// State of epoch k: a pose T_k = T_vg (vehicle from the ENU frame g; stored
// as 7 doubles [qx qy qz qw | r], C_vg from q and r = r_gv_inv, the
// translation of T_vg) and the body velocity w_k = [nu; omega] (6 doubles:
// the vehicle's own linear and angular velocity in v, so driving forward is
// nu_x > 0). With constant w, T_vg(t) = Exp(-t w) T_vg(0): STEAM's
// body-centric velocity is -w.
//
// Perturbations are on the left: T <- Exp(d) T, d = [rho; phi]. Every
// Evaluate() returns Jacobians with respect to these 6-dof tangent spaces
// (and the 6 velocity components); CeresFactor adapts them to Ceres, whose
// pose manifold (PoseManifold) declares PlusJacobian = [I_6; 0], so that an
// ambient Jacobian [J_tangent | 0] yields J_tangent in the solver.
//
// Factors are whitened: residual = sqrt(information) * error.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "sensors/common/lie.h"

namespace gvo::est {

using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;

constexpr int kPoseSize = 7;     // ambient
constexpr int kPoseDof = 6;      // tangent
constexpr int kVelocitySize = 6;

// Pose block <-> 4x4 transformation.
Eigen::Matrix4d PoseFromBlock(const double* x);
void PoseToBlock(const Eigen::Matrix4d& T, double* x);

// Left-perturbation manifold of a 7-double pose block.
class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseSize; }
  int TangentSize() const override { return kPoseDof; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// A factor in tangent-space form.
class Factor {
 public:
  virtual ~Factor() = default;
  virtual int ResidualSize() const = 0;
  // For each block: true for a pose (7 ambient / 6 tangent), false for a vector
  // block (a velocity, or a point: see BlockSizes()).
  virtual std::vector<bool> BlockIsPose() const = 0;
  // The tangent size of each block: 6 for poses and velocities (the default);
  // a factor with a 3-vector block (a landmark) overrides it. A vector block's
  // ambient and tangent sizes are equal.
  virtual std::vector<int> BlockSizes() const { return std::vector<int>(BlockIsPose().size(), 6); }
  // residual[ResidualSize()]; jacobians[i] (may be null, or an entry null) is
  // ResidualSize() x tangent size of block i, row-major.
  virtual bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const = 0;
};

// Wraps a Factor as a Ceres cost function (pose Jacobians padded to 7 columns).
ceres::CostFunction* MakeCeresCost(std::shared_ptr<const Factor> factor);

// White-noise-on-acceleration prior between (T_1, w_1) and (T_2, w_2), dt
// apart (Anderson and Barfoot, IROS 2015, "Full STEAM ahead"), written for
// w = -(STEAM's velocity). With xi = ln(T_2 T_1^-1) and the local rate
// xi_dot = -J^-1(xi) w, the error is the local state's departure from a
// constant rate, [xi(t2) - xi(t1) - dt xi_dot(t1); xi_dot(t2) - xi_dot(t1)]:
//   e = [ xi + dt w_1 ;  w_1 - J^-1(xi) w_2 ],
//   Q = [ dt^3/3 Qc, dt^2/2 Qc ; dt^2/2 Qc, dt Qc ].
// Pitfall: the sign of the velocity row must match Q's positive cross term.
// With the other sign (J^-1 w_2 - w_1) the factor is still zero at constant
// velocity, but its conditional mean from rest after moving d forward is
// w_2 = -1.5 d/dt: the prior then amplifies velocity errors. The conditional-
// mean test in factors_test.cc checks this against the cubic Hermite spline.
// Blocks: T_1, w_1, T_2, w_2.
class WnoaFactor : public Factor {
 public:
  WnoaFactor(double dt_s, const Vector6d& qc_diag);
  int ResidualSize() const override { return 12; }
  std::vector<bool> BlockIsPose() const override { return {true, false, true, false}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;
  // The unwhitened error (for tests and diagnostics).
  Vector12d Error(const Eigen::Matrix4d& T1, const Vector6d& w1, const Eigen::Matrix4d& T2, const Vector6d& w2) const;

 private:
  // residual = R e with R^T R = Q^-1. Q^-1 is [12/dt^3, -6/dt^2; -6/dt^2, 4/dt]
  // (x) Qc^-1, so R = [a S, b S; 0, c S] with S = Qc^-1/2 and [a, b; 0, c] the
  // Cholesky factor of the 2x2 matrix: a = sqrt(12/dt^3), b = -sqrt(3/dt),
  // c = sqrt(1/dt). Applying it as diagonal scalings costs a GEMM less per block.
  void Whiten(const Matrix6d& top, const Matrix6d& bottom, double* out_rowmajor) const;
  double dt_;
  double a_, b_, c_;
  Vector6d s_;
};

// Nonholonomic constraint of a skid-steer vehicle: small lateral and vertical
// velocity and small roll and pitch rates. Block: w.
class NonholonomicFactor : public Factor {
 public:
  // sigmas of nu_y, nu_z (m/s) and omega_x, omega_y (rad/s)
  NonholonomicFactor(double sigma_y, double sigma_z, double sigma_roll, double sigma_pitch);
  int ResidualSize() const override { return 4; }
  std::vector<bool> BlockIsPose() const override { return {false}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  double inv_[4];
};

// Level-ground prior of a ground vehicle (beyond the paper): the up axis of g seen in v,
// u = C_vg e_z, has small forward and lateral components, the sines of the ground's grade
// and cross-slope under the vehicle: e = [u_x, u_y] / sigma. It holds pitch and roll where
// the phases and the Doppler leave the vertical weak (a street canyon's high satellites).
// Block: T.
// With a deadband d > 0 each component counts only beyond it, sign(u) max(0, |u| - d) / sigma:
// grades up to sin^-1 d cost nothing, steeper ones are pulled back.
class LevelGroundFactor : public Factor {
 public:
  explicit LevelGroundFactor(double sigma_rad, double deadband = 0.0);
  int ResidualSize() const override { return 2; }
  std::vector<bool> BlockIsPose() const override { return {true}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  double inv_, deadband_;
};

// Zero velocity while the vehicle stands still (a "ZUPT"): the whole body
// velocity is pulled to zero. Block: w.
class ZeroVelocityFactor : public Factor {
 public:
  ZeroVelocityFactor(double sigma_linear_mps, double sigma_angular_radps);
  int ResidualSize() const override { return 6; }
  std::vector<bool> BlockIsPose() const override { return {false}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  double inv_lin_, inv_ang_;
};

// The antenna velocity from Doppler (v_g: the single-epoch least-squares
// velocity, in g) against the state, in g: e = W (v_g - C_gv (nu + omega x r_rv_inv)), with W
// the inverse of a Cholesky factor of the velocity's covariance in g (Sigma = L L^T, W = L^-1),
// or I / sigma. Blocks: T (rotation only), w.
class DopplerVelocityFactor : public Factor {
 public:
  DopplerVelocityFactor(const Eigen::Vector3d& v_antenna_g, const Eigen::Vector3d& r_rv_inv, double sigma_mps);
  // Sigma_g: the covariance of v_antenna_g (m^2/s^2), symmetric positive definite
  DopplerVelocityFactor(const Eigen::Vector3d& v_antenna_g, const Eigen::Vector3d& r_rv_inv,
                        const Eigen::Matrix3d& Sigma_g);
  int ResidualSize() const override { return 3; }
  std::vector<bool> BlockIsPose() const override { return {true, false}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  Eigen::Vector3d v_g_, r_rv_inv_;
  Eigen::Matrix3d W_;  // whitening, in g
};

// No motion between two standstill epochs: ln(T_b T_a^-1) = 0, with sigmas on
// the translation (m) and the rotation (rad). Blocks: T_a, T_b.
class ZeroMotionFactor : public Factor {
 public:
  ZeroMotionFactor(double sigma_m, double sigma_rad);
  int ResidualSize() const override { return 6; }
  std::vector<bool> BlockIsPose() const override { return {true, true}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  double inv_m_, inv_rad_;
};

// Time-differenced, between-satellite L1 phase (TDCP) between epochs a and b,
// for satellite k against a reference satellite r:
//   e = dd_measured - ([|s_kb - (q + dp)| - |s_ka - q|] - [|s_rb - (q + dp)| - |s_ra - q|])
// with dp = p_b - p_a the antenna displacement (p = r0 + C_eg T^-1 r_rv_inv,
// the antenna in ECEF), q a fixed anchor for p_a (the estimate of p_a when
// the factor is made), and s the satellites at their transmit times, rotated
// into the ECEF of reception. dd_measured carries the satellite clock and
// troposphere corrections.
// The anchor keeps the factor a function of the relative pose only: the exact
// double difference also depends on the absolute position, through the
// change of the lines of sight over the epoch (~1e-4 m per metre), and that
// weak dependence would let a window's absolute position wander far to
// absorb millimetre-level systematic errors.
// Blocks: T_a, T_b.
struct TdcpGeometry {
  Eigen::Vector3d r_origin_ecef;    // r0: the origin of g
  Eigen::Matrix3d C_eg;             // rotation g -> ECEF
  Eigen::Vector3d r_rv_inv;         // antenna lever arm in v
};

class TdcpFactor : public Factor {
 public:
  TdcpFactor(const TdcpGeometry& geo, const Eigen::Vector3d& anchor_ecef, const Eigen::Vector3d& s_ka,
             const Eigen::Vector3d& s_kb, const Eigen::Vector3d& s_ra, const Eigen::Vector3d& s_rb,
             double dd_measured_m, double sigma_m);
  int ResidualSize() const override { return 1; }
  std::vector<bool> BlockIsPose() const override { return {true, true}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;
  // The antenna position in ECEF of a pose, and its Jacobian w.r.t. the left perturbation.
  Eigen::Vector3d Antenna(const Eigen::Matrix4d& T_vg, Eigen::Matrix<double, 3, 6>* J) const;

 private:
  TdcpGeometry geo_;
  Eigen::Vector3d anchor_, s_ka_, s_kb_, s_ra_, s_rb_;
  double dd_, inv_sigma_;
};

// The double differences of one system between epochs a and b with their full covariance
// (tdcp.dd_covariance: full). Against a reference satellite r, the double differences
// d_k = e_k - e_r of the single (time-differenced) phase errors e_j = sd_j - drho_j(dp) are
// correlated through e_r: Cov(d) = D Sigma D^T with Sigma = diag(sigma_j^2). The same
// information comes without choosing a reference by estimating the receiver clock change c
// common to every e_j: with w_j = sigma_j^-2 and c_hat = sum w_j e_j / sum w_j,
//   min_c sum_j (e_j - c)^2 / sigma_j^2 = sum_j r_j^2,  r_j = (e_j - c_hat) / sigma_j,
// and this equals d^T (D Sigma D^T)^-1 d for any differencing D whose rows sum to zero
// (the equivalence of differenced and undifferenced least squares with a free clock;
// Schaffrin and Grafarend, manuscripta geodaetica 11:262-271, 1986). factors_test checks the
// sum against that Mahalanobis distance.
// One factor per satellite k, each returning r_k, so that the robust loss acts on each
// satellite. With a loss, c_hat is the clock change that minimises sum_j rho(r_j^2) (iterated
// reweighting from the best of the weighted mean and the satellites' own e_j), so that an outlier moves neither the clock nor the
// other satellites' residuals; a plain weighted mean would pass w_k / sum w of it to every
// other satellite (with three satellites, a third of a slip). The Jacobian carries c_hat's
// derivative, sum W_j g_j / sum W_j with W_j = w_j (rho'_j + 2 rho''_j r_j^2) (the implicit
// function theorem at the minimum). The range changes are those of TdcpFactor (anchored,
// relative pose only). Blocks: T_a, T_b.
struct TdcpPhaseChange {
  Eigen::Vector3d s_a, s_b;  // the satellite at its transmit times, ECEF of reception
  double sd_m = 0.0;         // lambda dL + c d(dts) - d(tropo) [+ d(iono)]
  double sigma_m = 0.0;      // its sigma
};

class TdcpClockFreeGroup {
 public:
  // loss: the robust loss the solver applies to each of the group's factors (null: none); it
  // must outlive the group (the filter's LossFunctionWrapper). Two satellites or more.
  TdcpClockFreeGroup(const TdcpGeometry& geo, const Eigen::Vector3d& anchor_ecef, std::vector<TdcpPhaseChange> sats,
                     const ceres::LossFunction* loss);
  const std::vector<TdcpPhaseChange>& sats() const { return sats_; }
  // The same group without satellite k.
  std::shared_ptr<const TdcpClockFreeGroup> Without(int k) const;
  // Satellite k's residual r_k and d r_k / d dp (ECEF), at the antenna displacement dp.
  void Evaluate(const Eigen::Vector3d& dp, int k, double* r_k, Eigen::Vector3d* dr_k_ddp) const;
  const TdcpGeometry& geo() const { return geo_; }

 private:
  void Solve(const Eigen::Vector3d& dp) const;  // fills the cache for dp
  double LossProbe() const;
  TdcpGeometry geo_;
  Eigen::Vector3d anchor_;
  std::vector<TdcpPhaseChange> sats_;
  const ceres::LossFunction* loss_;
  std::vector<double> w_;  // sigma_j^-2
  double sum_w_ = 0.0;
  // the last evaluation: the n factors of a group are evaluated at the same dp in turn
  mutable bool cached_ = false;
  mutable Eigen::Vector3d cached_dp_;
  mutable double cached_probe_ = 0.0;
  mutable double c_hat_ = 0.0;
  mutable Eigen::Vector3d g_mean_;
  mutable std::vector<double> e_;
  mutable std::vector<Eigen::Vector3d> g_;
  mutable std::vector<double> W_;  // the weights of c_hat's derivative
};

class TdcpClockFreeFactor : public Factor {
 public:
  TdcpClockFreeFactor(std::shared_ptr<const TdcpClockFreeGroup> group, int k);
  int ResidualSize() const override { return 1; }
  std::vector<bool> BlockIsPose() const override { return {true, true}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;
  const std::shared_ptr<const TdcpClockFreeGroup>& group() const { return group_; }
  int index() const { return k_; }

 private:
  std::shared_ptr<const TdcpClockFreeGroup> group_;
  int k_;
};

// A measured relative pose T_ba_meas = T_b T_a^-1 (from VO: frame a to frame
// b) with its square-root information R (6x6, on the left perturbation):
//   e = R ln(T_b T_a^-1 T_ba_meas^-1). Blocks: T_a, T_b.
class RelativePoseFactor : public Factor {
 public:
  RelativePoseFactor(const Eigen::Matrix4d& T_ba_meas, const Matrix6d& sqrt_info);
  int ResidualSize() const override { return 6; }
  std::vector<bool> BlockIsPose() const override { return {true, true}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  Eigen::Matrix4d T_ab_meas_;  // the inverse of the measurement
  Matrix6d R_;
};

// A Gaussian prior on (T, w) about (T_bar, w_bar):
//   e = R [ ln(T T_bar^-1) ; w - w_bar ] + b,
// with R upper triangular (sqrt information) and b an offset (from
// marginalisation; zero for a plain prior). Blocks: T, w.
class PoseVelocityPriorFactor : public Factor {
 public:
  PoseVelocityPriorFactor(const Eigen::Matrix4d& T_bar, const Vector6d& w_bar, const Matrix12d& sqrt_info,
                          const Vector12d& offset);
  int ResidualSize() const override { return 12; }
  std::vector<bool> BlockIsPose() const override { return {true, false}; }
  bool Evaluate(const double* const* blocks, double* residual, double** jacobians) const override;

 private:
  Eigen::Matrix4d T_bar_;
  Vector6d w_bar_;
  Matrix12d R_;
  Vector12d b_;
};

// Dynamic covariance scaling (Agarwal et al., ICRA 2013) as a robust loss on
// the squared whitened residual s: rho(s) = s for s <= phi, else
// phi (3 s - phi) / (s + phi); its weight rho'(s) = 4 phi^2 / (s + phi)^2
// is the DCS scale squared. phi = k^2.
class DcsLoss : public ceres::LossFunction {
 public:
  explicit DcsLoss(double k) : phi_(k * k) {}
  void Evaluate(double s, double rho[3]) const override;

 private:
  double phi_;
};

}  // namespace gvo::est
