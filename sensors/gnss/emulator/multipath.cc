#include "sensors/gnss/emulator/multipath.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::gnss::emulator {

namespace {

// The ground ray (assigned, the first term) and the code process.
MultipathTerms GroundAndCode(const EmulatorOptions& opt, const MultipathState& st, const ReceiverEpoch& ep,
                             double el, double el_dot) {
  const double fm = opt.multipath.Factor();
  MultipathTerms mp;
  if (fm > 0.0 && opt.mp_phase_alpha > 0.0) {
    const double fall = std::exp(-RadToDeg(el) / opt.mp_elevation_scale_deg);
    const double alpha = std::min(0.99, fm * opt.mp_phase_alpha * fall);
    const double alpha_rate = alpha < 0.99 ? -alpha * RadToDeg(1.0) / opt.mp_elevation_scale_deg * el_dot : 0.0;
    double wander, wander_rate;
    st.phase.ValueAndRate(ep.mp_arg_s, &wander, &wander_rate);
    wander_rate *= ep.mp_arg_rate;
    const double k_h = 4.0 * M_PI * opt.mp_reflector_height_m / kLambdaL1_m;
    const double psi = k_h * std::sin(el) + st.phase0 + 2.0 * M_PI * wander;
    const double psi_rate = k_h * std::cos(el) * el_dot + 2.0 * M_PI * wander_rate;
    const TwoRay ray = TwoRayPhase(alpha, psi, psi_rate, alpha_rate);
    mp.phase_m = ray.phase_m;
    mp.rate_mps = ray.rate_mps;
  }
  mp.code_m = fm * std::exp(-RadToDeg(el) / opt.mp_elevation_scale_deg) * st.code.Value(ep.mp_arg_s);
  return mp;
}

// A wall's specular reflection: a second ray whose excess path delta follows the geometry (and
// so the vehicle's motion); its rate by a difference over kRateStep_s of the same geometry.
void AddWall(const EmulatorOptions& opt, const MultipathState& st, const ReceiverEpoch& ep,
             const SkyOcclusion* occlusion, const LineOfSight& los, bool nlos, MultipathTerms* mp) {
  const double fm = opt.multipath.Factor();
  double delta = 0.0;
  if (!(!nlos && fm > 0.0 && opt.mp_wall_alpha > 0.0 && occlusion && occlusion->Reflection(ep.t, ep.r_rx, los.u, &delta)))
    return;
  double delta2 = delta;
  // the receiver and the line of sight kRateStep_s on
  if (!occlusion->Reflection(ep.t + kRateStep_s, ep.r_rx + kRateStep_s * ep.v_rx, los.u_next, &delta2)) delta2 = delta;
  const double lambda = kLambdaL1_m;
  const double alpha = std::min(0.99, fm * opt.mp_wall_alpha);
  const TwoRay ray = TwoRayPhase(alpha, 2.0 * M_PI * delta / lambda + st.phase0 + 1.0,
                                 2.0 * M_PI * (delta2 - delta) / kRateStep_s / lambda);
  mp->phase_m += ray.phase_m;
  mp->rate_mps += ray.rate_mps;
  // the DLL sees the delayed ray up to about half its correlator spacing
  const double half_spacing = 0.5 * opt.correlator_spacing_chips * kChipCa_m;
  mp->code_m += alpha * std::min(delta, half_spacing) * ray.cos_psi / (1.0 + alpha * ray.cos_psi);
}

// Scatterers on the vehicle, fixed in its frame; rate by a difference over kRateStep_s.
void AddBody(const EmulatorOptions& opt, const ReceiverEpoch& ep, const LineOfSight& los,
             const std::array<Eigen::Vector3d, 4>& body, MultipathTerms* mp) {
  const double fm = opt.multipath.Factor();
  if (!(fm > 0.0 && opt.mp_body_alpha > 0.0 && ep.have_attitude)) return;
  const double lambda = kLambdaL1_m;
  const double alpha = std::min(0.99, fm * opt.mp_body_alpha);
  for (const Eigen::Vector3d& p_a : body) {
    const double delta = p_a.norm() - los.u.dot(ep.C_ea * p_a);
    const double delta_next = p_a.norm() - los.u_next.dot(ep.C_ea_next * p_a);
    const TwoRay ray = TwoRayPhase(alpha, 2.0 * M_PI * delta / lambda,
                                   2.0 * M_PI * (delta_next - delta) / kRateStep_s / lambda);
    mp->phase_m += ray.phase_m;
    mp->rate_mps += ray.rate_mps;
    // (each ray as if it were alone, as for the wall; delta is a few metres, far inside the
    // correlator's half spacing, so the code sees all of it)
    mp->code_m += alpha * delta * ray.cos_psi / (1.0 + alpha * ray.cos_psi);
  }
}

}  // namespace

TwoRay TwoRayPhase(double alpha, double psi, double psi_rate, double alpha_rate) {
  const double sp = std::sin(psi), cp = std::cos(psi);
  const double den = 1.0 + 2.0 * alpha * cp + alpha * alpha;
  TwoRay r;
  r.phase_m = kLambdaL1_m / (2.0 * M_PI) * std::atan2(alpha * sp, 1.0 + alpha * cp);
  r.rate_mps = kLambdaL1_m / (2.0 * M_PI) * (alpha * (alpha + cp) / den * psi_rate + sp / den * alpha_rate);
  r.cos_psi = cp;
  return r;
}

std::array<Eigen::Vector3d, 4> BodyScatterers(double d) {
  static const double kScale[4] = {1.0, 0.8, 1.25, 0.9};
  static const double kAzDeg[4] = {0.0, 100.0, 190.0, 280.0};
  std::array<Eigen::Vector3d, 4> p;
  for (int j = 0; j < 4; ++j) {
    const double az = DegToRad(kAzDeg[j]);
    p[j] = Eigen::Vector3d(kScale[j] * d * std::cos(az), kScale[j] * d * std::sin(az), -0.2);
  }
  return p;
}

MultipathTerms Multipath(const EmulatorOptions& opt, const MultipathState& st, const ReceiverEpoch& ep,
                         const SkyOcclusion* occlusion, double el_rad, const LineOfSight& los, bool nlos,
                         const std::array<Eigen::Vector3d, 4>& body) {
  MultipathTerms mp = GroundAndCode(opt, st, ep, el_rad, los.el_dot);
  AddWall(opt, st, ep, occlusion, los, nlos, &mp);
  AddBody(opt, ep, los, body, &mp);
  return mp;
}

}  // namespace gvo::gnss::emulator
