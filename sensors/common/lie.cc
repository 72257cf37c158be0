#include "sensors/common/lie.h"

#include <array>
#include <cmath>

namespace gvo {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;

Matrix3d Hat(const Vector3d& v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Vector3d Vee(const Matrix3d& m) { return Vector3d(m(2, 1), m(0, 2), m(1, 0)); }

Matrix4d Hat6(const Vector6d& xi) {
  Matrix4d m = Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = Hat(xi.tail<3>());
  m.topRightCorner<3, 1>() = xi.head<3>();
  return m;
}

Matrix6d CurlyHat(const Vector6d& xi) {
  Matrix6d m = Matrix6d::Zero();
  const Matrix3d phi_hat = Hat(xi.tail<3>());
  m.topLeftCorner<3, 3>() = phi_hat;
  m.topRightCorner<3, 3>() = Hat(xi.head<3>());
  m.bottomRightCorner<3, 3>() = phi_hat;
  return m;
}

Matrix3d So3Exp(const Vector3d& phi) {
  const double angle = phi.norm();
  const Matrix3d phi_hat = Hat(phi);
  if (angle < kSmallAngle) {
    // series: I + phi^ + phi^2/2; the dropped terms are below 1e-15
    return Matrix3d::Identity() + phi_hat + 0.5 * phi_hat * phi_hat;
  }
  // rodrigues, with 1 - cos t = 2 sin^2(t/2) to avoid cancellation
  const double sh = std::sin(0.5 * angle);
  return Matrix3d::Identity() + (std::sin(angle) / angle) * phi_hat +
         (2.0 * sh * sh / (angle * angle)) * phi_hat * phi_hat;
}

Vector3d So3Log(const Matrix3d& C) {
  // via the unit quaternion, which is well conditioned at 0 and at pi
  Eigen::Quaterniond q(C);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  const Vector3d v = q.vec();
  const double vn = v.norm();
  if (vn < 1e-12) return 2.0 * v / q.w();
  return (2.0 * std::atan2(vn, q.w()) / vn) * v;
}

Matrix3d So3LeftJacobian(const Vector3d& phi) {
  const double angle = phi.norm();
  const Matrix3d phi_hat = Hat(phi);
  double a, b;  // J = I + a phi^ + b phi^2
  if (angle < kSmallAngle) {
    const double t2 = angle * angle;
    a = 0.5 - t2 / 24.0;
    b = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t2 = angle * angle;
    const double sh = std::sin(0.5 * angle);
    a = 2.0 * sh * sh / t2;
    b = (angle - std::sin(angle)) / (t2 * angle);
  }
  return Matrix3d::Identity() + a * phi_hat + b * phi_hat * phi_hat;
}

Matrix3d So3LeftJacobianInverse(const Vector3d& phi) {
  const double angle = phi.norm();
  const Matrix3d phi_hat = Hat(phi);
  double b;  // J^-1 = I - phi^/2 + b phi^2
  if (angle < kSmallAngle) {
    b = 1.0 / 12.0 + angle * angle / 720.0;
  } else {
    // 1/t^2 - cot(t/2)/(2t): finite on (0, 2 pi)
    b = 1.0 / (angle * angle) - 1.0 / (2.0 * angle * std::tan(0.5 * angle));
  }
  return Matrix3d::Identity() - 0.5 * phi_hat + b * phi_hat * phi_hat;
}

Matrix3d So3RightJacobian(const Vector3d& phi) { return So3LeftJacobian(-phi); }

Matrix4d MakeTransform(const Matrix3d& C, const Vector3d& r) {
  Matrix4d T = Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = C;
  T.topRightCorner<3, 1>() = r;
  return T;
}

Matrix4d Se3Exp(const Vector6d& xi) {
  const Vector3d phi = xi.tail<3>();
  return MakeTransform(So3Exp(phi), So3LeftJacobian(phi) * xi.head<3>());
}

Vector6d Se3Log(const Matrix4d& T) {
  Vector6d xi;
  const Vector3d phi = So3Log(T.topLeftCorner<3, 3>());
  xi.head<3>() = So3LeftJacobianInverse(phi) * T.topRightCorner<3, 1>();
  xi.tail<3>() = phi;
  return xi;
}

Matrix4d Se3Inverse(const Matrix4d& T) {
  const Matrix3d Ct = T.topLeftCorner<3, 3>().transpose();
  return MakeTransform(Ct, -Ct * T.topRightCorner<3, 1>());
}

Matrix6d Se3Adjoint(const Matrix4d& T) {
  Matrix6d ad = Matrix6d::Zero();
  const Matrix3d C = T.topLeftCorner<3, 3>();
  ad.topLeftCorner<3, 3>() = C;
  ad.topRightCorner<3, 3>() = Hat(T.topRightCorner<3, 1>()) * C;
  ad.bottomRightCorner<3, 3>() = C;
  return ad;
}

// Q(xi) of Barfoot (2017) eq. 7.86: the top-right block of the SE(3) left Jacobian.
static Matrix3d Se3Q(const Vector6d& xi) {
  const Matrix3d rh = Hat(xi.head<3>());
  const Matrix3d ph = Hat(xi.tail<3>());
  const double t = xi.tail<3>().norm();
  double c1 = 0.0, c2 = 0.0, c3 = 0.0;
  if (t < kSeriesAngle) {
    // series of the three coefficients (alternating, factorial denominators)
    const double t2 = t * t;
    double p = 1.0, f3 = 6.0, f4 = 24.0, f5 = 120.0;  // (2k+3)!, (2k+4)!, (2k+5)! for k = 0
    for (int k = 0; k < 6; ++k) {
      const double sgn = (k % 2 == 0) ? 1.0 : -1.0;
      c1 += sgn * p / f3;
      c2 += sgn * p / f4;
      c3 += sgn * p * (2.0 * k + 2.0) / (2.0 * f5);
      p *= t2;
      f3 *= (2 * k + 4) * (2 * k + 5);
      f4 *= (2 * k + 5) * (2 * k + 6);
      f5 *= (2 * k + 6) * (2 * k + 7);
    }
  } else {
    const double s = std::sin(t), c = std::cos(t);
    const double t2 = t * t, t3 = t2 * t;
    c1 = (t - s) / t3;
    c2 = (t2 + 2.0 * c - 2.0) / (2.0 * t2 * t2);
    c3 = (2.0 * t - 3.0 * s + t * c) / (2.0 * t3 * t2);
  }
  const Matrix3d prp = ph * rh * ph;
  return 0.5 * rh + c1 * (ph * rh + rh * ph + prp) + c2 * (ph * ph * rh + rh * ph * ph - 3.0 * prp) +
         c3 * (prp * ph + ph * prp);
}

Matrix6d Se3LeftJacobian(const Vector6d& xi) {
  Matrix6d J = Matrix6d::Zero();
  const Matrix3d Jso3 = So3LeftJacobian(xi.tail<3>());
  J.topLeftCorner<3, 3>() = Jso3;
  J.bottomRightCorner<3, 3>() = Jso3;
  J.topRightCorner<3, 3>() = Se3Q(xi);
  return J;
}

Matrix6d Se3LeftJacobianInverse(const Vector6d& xi) {
  Matrix6d J = Matrix6d::Zero();
  const Matrix3d Jinv = So3LeftJacobianInverse(xi.tail<3>());
  J.topLeftCorner<3, 3>() = Jinv;
  J.bottomRightCorner<3, 3>() = Jinv;
  J.topRightCorner<3, 3>() = -Jinv * Se3Q(xi) * Jinv;
  return J;
}

namespace {

constexpr int kBernoulliTerms = 48;

// c_n = B_n / n!, the Taylor coefficients of x / (e^x - 1): c_0 = 1, c_1 = -1/2,
// c_n = 0 for odd n > 1 and c_2j = (-1)^(j+1) 2 zeta(2j) / (2 pi)^(2j).
const std::array<double, kBernoulliTerms>& BernoulliOverFactorial() {
  static const std::array<double, kBernoulliTerms> c = [] {
    std::array<double, kBernoulliTerms> a{};
    a[0] = 1.0;
    a[1] = -0.5;
    const double pi2 = M_PI * M_PI;
    for (int n = 2; n < kBernoulliTerms; n += 2) {
      double zeta = 0.0;
      if (n == 2) {
        zeta = pi2 / 6.0;
      } else if (n == 4) {
        zeta = pi2 * pi2 / 90.0;
      } else if (n == 6) {
        zeta = pi2 * pi2 * pi2 / 945.0;
      } else {
        // the tail beyond k = 400 is below 1e-19; small terms first
        for (int k = 400; k >= 1; --k) zeta += std::pow(static_cast<double>(k), -n);
      }
      a[n] = ((n / 2) % 2 == 1 ? 2.0 : -2.0) * zeta / std::pow(2.0 * M_PI, n);
    }
    return a;
  }();
  return c;
}

}  // namespace

Matrix6d Se3LeftJacobianInverseDerivative(const Vector6d& xi, const Vector6d& w) {
  const double angle = xi.tail<3>().norm();
  if (angle > kSeriesDerivativeAngle) {
    // central differences of the closed form
    Matrix6d D;
    constexpr double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Vector6d xp = xi, xm = xi;
      xp[i] += h;
      xm[i] -= h;
      D.col(i) = (Se3LeftJacobianInverse(xp) * w - Se3LeftJacobianInverse(xm) * w) / (2.0 * h);
    }
    return D;
  }
  // J^-1 w = sum_n c_n A^n w with A = xi^curlywedge. A is linear in xi and
  // d(A) u = -u^curlywedge d, so d(A^n w) = -sum_{k<n} A^k (A^(n-1-k) w)^curlywedge d.
  // Collected by powers of A: D = -sum_k A^k v_k^curlywedge with
  // v_k = sum_m c_(m+k+1) A^m w, evaluated by Horner's rule.
  // The terms of order n fall as (angle / 2 pi)^n (at angle 0, A^2 = 0): keep
  // n <= N with (angle / 2 pi)^N < 1e-16 (a double's rounding), plus two for the factor n of the
  // translation rows.
  int N = 2;
  if (angle > 0.0) N += static_cast<int>(std::ceil(std::log(1e-16) / std::log(angle / (2.0 * M_PI))));
  N = std::min(std::max(N, 2), kBernoulliTerms - 1);
  const auto& c = BernoulliOverFactorial();
  // A, every v^curlywedge and so every sum of their products has the block form
  // [X Y; 0 X] (3x3 blocks): kept as the pair (X, Y), a product costs three 3x3 products
  // instead of one 6x6: [a b; 0 a] [x y; 0 x] = [ax, ay + bx; 0, ax].
  const Matrix3d a_rot = Hat(xi.tail<3>()), a_tr = Hat(xi.head<3>());
  std::array<Vector6d, kBernoulliTerms> u;  // u_m = A^m w
  u[0] = w;
  for (int m = 1; m < N; ++m) {
    u[m].head<3>() = a_rot * u[m - 1].head<3>() + a_tr * u[m - 1].tail<3>();
    u[m].tail<3>() = a_rot * u[m - 1].tail<3>();
  }
  Matrix3d mx = Matrix3d::Zero(), my = Matrix3d::Zero();
  for (int k = N - 1; k >= 0; --k) {
    Vector6d v = Vector6d::Zero();
    for (int m = 0; m + k + 1 <= N; ++m)
      if (c[m + k + 1] != 0.0) v += c[m + k + 1] * u[m];
    // M = v^curlywedge + A M
    const Matrix3d nx = Hat(v.tail<3>()) + a_rot * mx;
    my = Hat(v.head<3>()) + a_rot * my + a_tr * mx;
    mx = nx;
  }
  Matrix6d D;
  D.topLeftCorner<3, 3>() = -mx;
  D.topRightCorner<3, 3>() = -my;
  D.bottomLeftCorner<3, 3>().setZero();
  D.bottomRightCorner<3, 3>() = -mx;
  return D;
}

}  // namespace gvo
