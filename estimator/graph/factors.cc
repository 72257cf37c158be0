#include "estimator/graph/factors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "sensors/gnss/models/range_model.h"

namespace gvo::est {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Matrix4d PoseFromBlock(const double* x) {
  const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
  return MakeTransform(q.normalized().toRotationMatrix(), Vector3d(x[4], x[5], x[6]));
}

void PoseToBlock(const Matrix4d& T, double* x) {
  Eigen::Quaterniond q(Matrix3d(T.topLeftCorner<3, 3>()));
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  x[0] = q.x();
  x[1] = q.y();
  x[2] = q.z();
  x[3] = q.w();
  x[4] = T(0, 3);
  x[5] = T(1, 3);
  x[6] = T(2, 3);
}

bool PoseManifold::Plus(const double* x, const double* delta, double* out) const {
  PoseToBlock(Se3Exp(Eigen::Map<const Vector6d>(delta)) * PoseFromBlock(x), out);
  return true;
}

bool PoseManifold::PlusJacobian(const double*, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<6>().setIdentity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* out) const {
  Eigen::Map<Vector6d>{out} = Se3Log(PoseFromBlock(y) * Se3Inverse(PoseFromBlock(x)));
  return true;
}

bool PoseManifold::MinusJacobian(const double*, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<6>().setIdentity();
  return true;
}

namespace {

// The adapter evaluates without allocating: Ceres calls it for every factor
// and iteration. Velocity blocks are written in place; pose blocks go through
// a tangent buffer that is widened to 7 columns. Not thread safe (the buffer
// is shared), as the solver runs on one thread.
class CeresFactor : public ceres::CostFunction {
 public:
  static constexpr size_t kMaxBlocks = 4;
  explicit CeresFactor(std::shared_ptr<const Factor> f) : f_(std::move(f)) {
    const std::vector<bool> is_pose = f_->BlockIsPose();
    const std::vector<int> sizes = f_->BlockSizes();
    if (is_pose.size() > kMaxBlocks) throw std::logic_error("CeresFactor: more than 4 parameter blocks");
    if (sizes.size() != is_pose.size()) throw std::logic_error("CeresFactor: BlockSizes and BlockIsPose differ");
    n_ = is_pose.size();
    set_num_residuals(f_->ResidualSize());
    for (size_t i = 0; i < n_; ++i) {
      is_pose_[i] = is_pose[i];
      mutable_parameter_block_sizes()->push_back(is_pose[i] ? kPoseSize : sizes[i]);
      if (is_pose[i]) tangent_[i].resize(f_->ResidualSize() * 6);
    }
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (!jacobians) return f_->Evaluate(parameters, residuals, nullptr);
    std::array<double*, kMaxBlocks> jt{};
    for (size_t i = 0; i < n_; ++i)
      if (jacobians[i]) jt[i] = is_pose_[i] ? tangent_[i].data() : jacobians[i];
    if (!f_->Evaluate(parameters, residuals, jt.data())) return false;
    const int m = f_->ResidualSize();
    for (size_t i = 0; i < n_; ++i) {
      if (!jacobians[i] || !is_pose_[i]) continue;
      for (int r = 0; r < m; ++r) {
        for (int c = 0; c < 6; ++c) jacobians[i][r * kPoseSize + c] = tangent_[i][r * 6 + c];
        jacobians[i][r * kPoseSize + 6] = 0.0;
      }
    }
    return true;
  }

 private:
  std::shared_ptr<const Factor> f_;
  size_t n_ = 0;
  std::array<bool, kMaxBlocks> is_pose_{};
  mutable std::array<std::vector<double>, kMaxBlocks> tangent_;
};

}  // namespace

ceres::CostFunction* MakeCeresCost(std::shared_ptr<const Factor> factor) { return new CeresFactor(std::move(factor)); }

// ---------------------------------------------------------------- WNOA

WnoaFactor::WnoaFactor(double dt, const Vector6d& qc)
    : dt_(dt),
      a_(std::sqrt(12.0 / (dt * dt * dt))),
      b_(-std::sqrt(3.0 / dt)),
      c_(std::sqrt(1.0 / dt)),
      s_(qc.cwiseInverse().cwiseSqrt()) {}

Vector12d WnoaFactor::Error(const Matrix4d& T1, const Vector6d& w1, const Matrix4d& T2, const Vector6d& w2) const {
  const Vector6d xi = Se3Log(T2 * Se3Inverse(T1));
  Vector12d e;
  e.head<6>() = xi + dt_ * w1;
  e.tail<6>() = w1 - Se3LeftJacobianInverse(xi) * w2;
  return e;
}

void WnoaFactor::Whiten(const Matrix6d& top, const Matrix6d& bottom, double* out) const {
  Eigen::Map<Eigen::Matrix<double, 12, 6, Eigen::RowMajor>> J(out);
  J.topRows<6>() = s_.asDiagonal() * (a_ * top + b_ * bottom);
  J.bottomRows<6>() = (c_ * s_).asDiagonal() * bottom;
}

bool WnoaFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const Matrix4d T1 = PoseFromBlock(b[0]), T2 = PoseFromBlock(b[2]);
  const Eigen::Map<const Vector6d> w1(b[1]), w2(b[3]);
  const Matrix4d T21 = T2 * Se3Inverse(T1);
  const Vector6d xi = Se3Log(T21);
  const Matrix6d Jinv = Se3LeftJacobianInverse(xi);
  // xi_dot(t2) - xi_dot(t1), with xi_dot = -J^-1(xi) w: the sign that pairs with Q's
  // positive cross term (the opposite sign makes the prior extrapolate backwards)
  const Vector6d e_pose = xi + dt_ * w1, e_vel = w1 - Jinv * w2;
  Eigen::Map<Vector12d> r(residual);
  r.head<6>() = s_.cwiseProduct(a_ * e_pose + b_ * e_vel);
  r.tail<6>() = (c_ * s_).cwiseProduct(e_vel);
  if (!jac) return true;
  // d(J^-1(xi) w2)/d xi: the Bernoulli series (numeric beyond 2 rad per interval)
  const Matrix6d D = Se3LeftJacobianInverseDerivative(xi, w2);
  const Matrix6d dxi_d1 = -Jinv * Se3Adjoint(T21);
  const Matrix6d& dxi_d2 = Jinv;
  const Matrix6d I = Matrix6d::Identity();
  if (jac[0]) Whiten(dxi_d1, -D * dxi_d1, jac[0]);
  if (jac[1]) Whiten(dt_ * I, I, jac[1]);
  if (jac[2]) Whiten(dxi_d2, -D * dxi_d2, jac[2]);
  if (jac[3]) Whiten(Matrix6d::Zero(), -Jinv, jac[3]);
  return true;
}

// ---------------------------------------------------------------- nonholonomic

NonholonomicFactor::NonholonomicFactor(double sy, double sz, double sr, double sp)
    : inv_{1.0 / sy, 1.0 / sz, 1.0 / sr, 1.0 / sp} {}

bool NonholonomicFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const double* w = b[0];
  for (int i = 0; i < 4; ++i) residual[i] = inv_[i] * w[i + 1];
  if (jac && jac[0]) {
    Eigen::Map<Eigen::Matrix<double, 4, 6, Eigen::RowMajor>> J(jac[0]);
    J.setZero();
    for (int i = 0; i < 4; ++i) J(i, i + 1) = inv_[i];
  }
  return true;
}

// ---------------------------------------------------------------- level ground

LevelGroundFactor::LevelGroundFactor(double sigma_rad, double deadband) : inv_(1.0 / sigma_rad), deadband_(deadband) {}

bool LevelGroundFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const Vector3d u = PoseFromBlock(b[0]).topLeftCorner<3, 3>().col(2);
  bool active[2];
  for (int i = 0; i < 2; ++i) {
    const double excess = std::fabs(u[i]) - deadband_;
    active[i] = excess > 0.0;
    residual[i] = active[i] ? inv_ * std::copysign(excess, u[i]) : 0.0;
  }
  if (jac && jac[0]) {
    // T <- Exp(d) T turns u into Exp(phi) u: du = phi x u = -u^ phi; inside the deadband the
    // residual is flat
    Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> J(jac[0]);
    J.setZero();
    const Eigen::Matrix3d du = -Hat(u);
    for (int i = 0; i < 2; ++i)
      if (active[i]) J.row(i).tail<3>() = inv_ * du.row(i);
  }
  return true;
}

// ---------------------------------------------------------------- zero velocity

ZeroVelocityFactor::ZeroVelocityFactor(double sl, double sa) : inv_lin_(1.0 / sl), inv_ang_(1.0 / sa) {}

bool ZeroVelocityFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  for (int i = 0; i < 6; ++i) residual[i] = (i < 3 ? inv_lin_ : inv_ang_) * b[0][i];
  if (jac && jac[0]) {
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> J(jac[0]);
    J.setZero();
    for (int i = 0; i < 6; ++i) J(i, i) = i < 3 ? inv_lin_ : inv_ang_;
  }
  return true;
}

DopplerVelocityFactor::DopplerVelocityFactor(const Vector3d& v_g, const Vector3d& r_rv_inv, double sigma)
    : v_g_(v_g), r_rv_inv_(r_rv_inv), W_(Matrix3d::Identity() / sigma) {}

DopplerVelocityFactor::DopplerVelocityFactor(const Vector3d& v_g, const Vector3d& r_rv_inv, const Matrix3d& Sigma_g)
    : v_g_(v_g), r_rv_inv_(r_rv_inv) {
  const Eigen::LLT<Matrix3d> llt(Sigma_g);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("DopplerVelocityFactor: covariance not positive definite");
  W_ = llt.matrixL().solve(Matrix3d::Identity());
}

bool DopplerVelocityFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  // C_gv u with u = nu + omega x r the antenna velocity in v; under the pose's left perturbation
  // C_vg <- (I + phi^) C_vg, C_gv u <- C_gv u + C_gv u^ phi
  const Matrix3d C_gv = PoseFromBlock(b[0]).topLeftCorner<3, 3>().transpose();
  const Eigen::Map<const Vector3d> nu(b[1]), omega(b[1] + 3);
  const Vector3d u = nu + omega.cross(r_rv_inv_);
  Eigen::Map<Vector3d>{residual} = W_ * (v_g_ - C_gv * u);
  if (!jac) return true;
  const Matrix3d WC = W_ * C_gv;
  if (jac[0]) {
    Eigen::Map<Eigen::Matrix<double, 3, 6, Eigen::RowMajor>> J(jac[0]);
    J.leftCols<3>().setZero();
    J.rightCols<3>() = -WC * Hat(u);
  }
  if (jac[1]) {
    Eigen::Map<Eigen::Matrix<double, 3, 6, Eigen::RowMajor>> J(jac[1]);
    J.leftCols<3>() = -WC;
    J.rightCols<3>() = WC * Hat(r_rv_inv_);
  }
  return true;
}

ZeroMotionFactor::ZeroMotionFactor(double sm, double sr) : inv_m_(1.0 / sm), inv_rad_(1.0 / sr) {}

bool ZeroMotionFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const Matrix4d Ta = PoseFromBlock(b[0]), Tb = PoseFromBlock(b[1]);
  const Matrix4d Tba = Tb * Se3Inverse(Ta);
  const Vector6d xi = Se3Log(Tba);
  Vector6d w;
  w << Vector3d::Constant(inv_m_), Vector3d::Constant(inv_rad_);
  Eigen::Map<Vector6d>{residual} = w.asDiagonal() * xi;
  if (!jac) return true;
  const Matrix6d Jinv = Se3LeftJacobianInverse(xi);
  if (jac[0]) Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>{jac[0]} = -(w.asDiagonal() * Jinv * Se3Adjoint(Tba));
  if (jac[1]) Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>{jac[1]} = w.asDiagonal() * Jinv;
  return true;
}

// ---------------------------------------------------------------- TDCP

namespace {
// d e / d xi of a pose T for an error e with d e / d p_b = g^T C_eg^T (g in g-coordinates):
// with u = C_vg g, scale * [u^T, (r x u)^T] (Antenna(): d p / d xi = -C_eg C_vg^T [I, -r^]).
void TdcpJacobianRow(const Matrix4d& T, const Vector3d& g, const Vector3d& r_rv_inv, double scale, double* out) {
  const Vector3d u = T.topLeftCorner<3, 3>() * g;
  Eigen::Map<Eigen::Matrix<double, 1, 6>> J(out);
  J.head<3>() = scale * u.transpose();
  J.tail<3>() = scale * r_rv_inv.cross(u).transpose();
}

// The antenna displacement p_b - p_a in ECEF, from the small g-frame coordinates.
Vector3d AntennaDisplacementEcef(const TdcpGeometry& geo, const Matrix4d& Ta, const Matrix4d& Tb) {
  auto in_g = [&](const Matrix4d& T) {
    return Vector3d(T.topLeftCorner<3, 3>().transpose() * (geo.r_rv_inv - T.topRightCorner<3, 1>()));
  };
  return geo.C_eg * (in_g(Tb) - in_g(Ta));
}
}  // namespace

TdcpFactor::TdcpFactor(const TdcpGeometry& geo, const Vector3d& anchor, const Vector3d& s_ka, const Vector3d& s_kb,
                       const Vector3d& s_ra, const Vector3d& s_rb, double dd, double sigma)
    : geo_(geo), anchor_(anchor), s_ka_(s_ka), s_kb_(s_kb), s_ra_(s_ra), s_rb_(s_rb), dd_(dd), inv_sigma_(1.0 / sigma) {}

Vector3d TdcpFactor::Antenna(const Matrix4d& T, Eigen::Matrix<double, 3, 6>* J) const {
  const Matrix3d Ct = T.topLeftCorner<3, 3>().transpose();
  const Vector3d p_g = Ct * (geo_.r_rv_inv - T.topRightCorner<3, 1>());
  if (J) {
    Eigen::Matrix<double, 3, 6> A;
    A << Matrix3d::Identity(), -Hat(geo_.r_rv_inv);
    *J = -geo_.C_eg * Ct * A;
  }
  return geo_.r_origin_ecef + geo_.C_eg * p_g;
}

bool TdcpFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const Matrix4d Ta = PoseFromBlock(b[0]), Tb = PoseFromBlock(b[1]);
  const Vector3d dp = AntennaDisplacementEcef(geo_, Ta, Tb);
  const Vector3d dka = s_ka_ - anchor_, dkb = s_kb_ - anchor_ - dp, dra = s_ra_ - anchor_, drb = s_rb_ - anchor_ - dp;
  const double rho_dd =
      gnss::RangeChange(dka, dkb, s_kb_ - s_ka_, dp) - gnss::RangeChange(dra, drb, s_rb_ - s_ra_, dp);
  residual[0] = inv_sigma_ * (dd_ - rho_dd);
  if (!jac || (!jac[0] && !jac[1])) return true;
  // d e / d dp = g^T C_eg^T, and dp = p_b - p_a with d p / d xi = -C_eg C_vg^T [I, -r^]
  // (Antenna()): with u = C_vg g, (d e / d dp)(d p / d xi) = -[u^T, (r x u)^T]
  const Vector3d g = geo_.C_eg.transpose() * (dkb / dkb.norm() - drb / drb.norm());
  if (jac[0]) TdcpJacobianRow(Ta, g, geo_.r_rv_inv, inv_sigma_, jac[0]);
  if (jac[1]) TdcpJacobianRow(Tb, g, geo_.r_rv_inv, -inv_sigma_, jac[1]);
  return true;
}

TdcpClockFreeGroup::TdcpClockFreeGroup(const TdcpGeometry& geo, const Vector3d& anchor_ecef,
                                       std::vector<TdcpPhaseChange> sats, const ceres::LossFunction* loss)
    : geo_(geo), anchor_(anchor_ecef), sats_(std::move(sats)), loss_(loss) {
  if (sats_.size() < 2) throw std::invalid_argument("TdcpClockFreeGroup: 2 satellites or more");
  for (const TdcpPhaseChange& s : sats_) {
    w_.push_back(1.0 / (s.sigma_m * s.sigma_m));
    sum_w_ += w_.back();
  }
}

std::shared_ptr<const TdcpClockFreeGroup> TdcpClockFreeGroup::Without(int k) const {
  std::vector<TdcpPhaseChange> sats = sats_;
  sats.erase(sats.begin() + k);
  return std::make_shared<TdcpClockFreeGroup>(geo_, anchor_, std::move(sats), loss_);
}

double TdcpClockFreeGroup::LossProbe() const {
  if (!loss_) return 1.0;
  double rho[3];
  loss_->Evaluate(1.0, rho);
  return rho[0] + 3.0 * rho[1];
}

void TdcpClockFreeGroup::Solve(const Vector3d& dp) const {
  // (the loss is a wrapper that graduated non-convexity resets: its probe is part of the key)
  const double probe = LossProbe();
  if (cached_ && dp == cached_dp_ && probe == cached_probe_) return;
  const size_t n = sats_.size();
  e_.resize(n);
  g_.resize(n);
  W_.resize(n);
  double mean = 0.0;
  for (size_t j = 0; j < n; ++j) {
    const TdcpPhaseChange& s = sats_[j];
    const Vector3d d_a = s.s_a - anchor_, d_b = s.s_b - anchor_ - dp;
    e_[j] = s.sd_m - gnss::RangeChange(d_a, d_b, s.s_b - s.s_a, dp);
    g_[j] = d_b / d_b.norm();  // d e_j / d dp
    mean += w_[j] * e_[j];
  }
  double c = mean / sum_w_;
  if (!loss_) {
    W_ = w_;
  } else {
    auto rho_at = [&](size_t j, double cc, double rho[3]) { loss_->Evaluate(w_[j] * (e_[j] - cc) * (e_[j] - cc), rho); };
    // the start: of the weighted mean and each satellite's own e_j, the one of least cost
    // (a weighted median can sit on one heavy satellite that disagrees with all the others);
    // then reweighting to the minimum of sum rho((e_j - c)^2 w_j) nearest to it
    auto cost = [&](double cc) {
      double total = 0.0, rho[3];
      for (size_t j = 0; j < n; ++j) {
        rho_at(j, cc, rho);
        total += rho[0];
      }
      return total;
    };
    double best = cost(c);
    for (size_t j = 0; j < n; ++j) {
      const double cj = cost(e_[j]);
      if (cj < best) {
        best = cj;
        c = e_[j];
      }
    }
    for (int it = 0; it < 500; ++it) {
      double num = 0.0, den = 0.0, rho[3];
      for (size_t j = 0; j < n; ++j) {
        rho_at(j, c, rho);
        num += w_[j] * rho[1] * (e_[j] - c);
        den += w_[j] * rho[1];
      }
      // (the step as a weighted mean of the e_j - c: c itself can be 1e5 m of clock drift)
      const double step = num / den;
      c += step;
      if (std::fabs(step) <= 1e-12) break;
    }
    // W_j = d^2 cost / d c d e_j (up to a factor), and the reweighting's weights w_j rho'_j
    std::vector<double> irls(n);
    double sum_W = 0.0, sum_irls = 0.0;
    for (size_t j = 0; j < n; ++j) {
      double rho[3];
      rho_at(j, c, rho);
      const double s2 = w_[j] * (e_[j] - c) * (e_[j] - c);
      W_[j] = w_[j] * (rho[1] + 2.0 * rho[2] * s2);
      irls[j] = w_[j] * rho[1];
      sum_W += W_[j];
      sum_irls += irls[j];
    }
    // at a flat minimum (two clusters of equal weight) the implicit derivative is unbounded:
    // the reweighting's weights then stand in for it
    if (!(sum_W > 1e-3 * sum_irls)) W_ = irls;
  }
  double sum_W = 0.0;
  Vector3d g_mean = Vector3d::Zero();
  for (size_t j = 0; j < n; ++j) {
    sum_W += W_[j];
    g_mean += W_[j] * g_[j];
  }
  c_hat_ = c;
  g_mean_ = g_mean / sum_W;
  cached_dp_ = dp;
  cached_probe_ = probe;
  cached_ = true;
}

void TdcpClockFreeGroup::Evaluate(const Vector3d& dp, int k, double* r_k, Vector3d* dr_k_ddp) const {
  Solve(dp);
  const double inv_sigma = 1.0 / sats_[static_cast<size_t>(k)].sigma_m;
  *r_k = inv_sigma * (e_[static_cast<size_t>(k)] - c_hat_);
  if (dr_k_ddp) *dr_k_ddp = inv_sigma * (g_[static_cast<size_t>(k)] - g_mean_);
}

TdcpClockFreeFactor::TdcpClockFreeFactor(std::shared_ptr<const TdcpClockFreeGroup> group, int k)
    : group_(std::move(group)), k_(k) {}

bool TdcpClockFreeFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const TdcpGeometry& geo = group_->geo();
  const Matrix4d Ta = PoseFromBlock(b[0]), Tb = PoseFromBlock(b[1]);
  const Vector3d dp = AntennaDisplacementEcef(geo, Ta, Tb);
  const bool want_jac = jac && (jac[0] || jac[1]);
  Vector3d dr_ddp;
  group_->Evaluate(dp, k_, residual, want_jac ? &dr_ddp : nullptr);
  if (!want_jac) return true;
  // as in TdcpFactor, with the gradient of (e_k - c_hat) / sigma_k
  const Vector3d g = geo.C_eg.transpose() * dr_ddp;
  if (jac[0]) TdcpJacobianRow(Ta, g, geo.r_rv_inv, 1.0, jac[0]);
  if (jac[1]) TdcpJacobianRow(Tb, g, geo.r_rv_inv, -1.0, jac[1]);
  return true;
}

// ---------------------------------------------------------------- relative pose

RelativePoseFactor::RelativePoseFactor(const Matrix4d& T_ba_meas, const Matrix6d& sqrt_info)
    : T_ab_meas_(Se3Inverse(T_ba_meas)), R_(sqrt_info) {}

bool RelativePoseFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const Matrix4d Ta = PoseFromBlock(b[0]), Tb = PoseFromBlock(b[1]);
  const Matrix4d Tba = Tb * Se3Inverse(Ta);
  const Vector6d xi = Se3Log(Tba * T_ab_meas_);
  Eigen::Map<Vector6d>{residual} = R_ * xi;
  if (!jac) return true;
  // left perturbations: Exp(d_b) T_b T_a^-1 M gives J^-1(xi) d_b; T_b T_a^-1 Exp(-d_a) M
  // gives -J^-1(xi) Ad(T_b T_a^-1) d_a
  const Matrix6d Jinv = Se3LeftJacobianInverse(xi);
  if (jac[0]) Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>{jac[0]} = -R_ * Jinv * Se3Adjoint(Tba);
  if (jac[1]) Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>{jac[1]} = R_ * Jinv;
  return true;
}

// ---------------------------------------------------------------- prior

PoseVelocityPriorFactor::PoseVelocityPriorFactor(const Matrix4d& T_bar, const Vector6d& w_bar,
                                                 const Matrix12d& sqrt_info, const Vector12d& offset)
    : T_bar_(T_bar), w_bar_(w_bar), R_(sqrt_info), b_(offset) {}

bool PoseVelocityPriorFactor::Evaluate(const double* const* b, double* residual, double** jac) const {
  const Matrix4d T = PoseFromBlock(b[0]);
  const Eigen::Map<const Vector6d> w(b[1]);
  const Vector6d xi = Se3Log(T * Se3Inverse(T_bar_));
  Vector12d e;
  e.head<6>() = xi;
  e.tail<6>() = w - w_bar_;
  Eigen::Map<Vector12d>{residual} = R_ * e + b_;
  if (!jac) return true;
  if (jac[0])
    Eigen::Map<Eigen::Matrix<double, 12, 6, Eigen::RowMajor>>{jac[0]} = R_.leftCols<6>() * Se3LeftJacobianInverse(xi);
  if (jac[1]) Eigen::Map<Eigen::Matrix<double, 12, 6, Eigen::RowMajor>>{jac[1]} = R_.rightCols<6>();
  return true;
}

// ---------------------------------------------------------------- DCS

void DcsLoss::Evaluate(double s, double rho[3]) const {
  if (s <= phi_) {
    rho[0] = s;
    rho[1] = 1.0;
    rho[2] = 0.0;
    return;
  }
  const double d = s + phi_;
  rho[0] = phi_ * (3.0 * s - phi_) / d;
  rho[1] = 4.0 * phi_ * phi_ / (d * d);
  rho[2] = -8.0 * phi_ * phi_ / (d * d * d);
}

}  // namespace gvo::est
