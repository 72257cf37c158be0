#include "estimator/graph/wnoa_interpolation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gvo::est {

WnoaState InterpolateWnoa(const WnoaState& a, const WnoaState& b, double t_s) {
  const double dt = b.t_s - a.t_s;
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("InterpolateWnoa: the second state must come after the first");
  if (!(t_s >= a.t_s && t_s <= b.t_s))
    throw std::invalid_argument("InterpolateWnoa: t = " + std::to_string(t_s) + " is outside [" +
                                std::to_string(a.t_s) + ", " + std::to_string(b.t_s) + "]");
  // the endpoint states of the local variable xi = Log(T T1^-1)
  const Vector6d xi21 = Se3Log(b.T_vg * Se3Inverse(a.T_vg));
  const Vector6d xi_dot1 = -a.w;
  const Vector6d xi_dot2 = -(Se3LeftJacobianInverse(xi21) * b.w);
  // cubic Hermite basis (xi1 = 0 drops h00) and its derivative, s in [0, 1]
  const double s = (t_s - a.t_s) / dt, s2 = s * s, s3 = s2 * s;
  const double h10 = s3 - 2.0 * s2 + s, h01 = -2.0 * s3 + 3.0 * s2, h11 = s3 - s2;
  const double d10 = 3.0 * s2 - 4.0 * s + 1.0, d01 = 6.0 * (s - s2), d11 = 3.0 * s2 - 2.0 * s;
  const Vector6d xi = h10 * dt * xi_dot1 + h01 * xi21 + h11 * dt * xi_dot2;
  const Vector6d xi_dot = d10 * xi_dot1 + (d01 / dt) * xi21 + d11 * xi_dot2;
  // back to the pose and the body velocity
  WnoaState out;
  out.t_s = t_s;
  out.T_vg = Se3Exp(xi) * a.T_vg;
  out.w = -(Se3LeftJacobian(xi) * xi_dot);
  return out;
}

}  // namespace gvo::est
