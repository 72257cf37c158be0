#include "sensors/gnss/emulator/satellite_truth.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "sensors/gnss/constants.h"

namespace gvo::gnss::emulator {

namespace {

// Radial, along-track and cross-track unit vectors of a satellite state.
void RacAxes(const SatState& s, Eigen::Vector3d* r, Eigen::Vector3d* a, Eigen::Vector3d* c) {
  *r = s.r_ecef_m.normalized();
  *c = s.r_ecef_m.cross(s.v_ecef_mps).normalized();
  *a = c->cross(*r);
}

}  // namespace

TruthSettings::TruthSettings(const EmulatorOptions& opt)
    : orbit_factor(opt.orbit.Factor()),
      clock_factor(opt.satellite_clock.Factor()),
      blend(opt.orbit_truth == OrbitTruth::kBlend && opt.orbit.Factor() > 0.0),
      mask_rad(DegToRad(opt.elevation_mask_deg)),
      sin_rough_mask(std::sin(mask_rad - 0.02)) {}

double MaxEphemerisAge_s(System sys) { return sys == System::kGalileo ? 10800.0 : 7201.0; }

const KeplerEphemeris* SelectEph(System sys, const std::vector<const KeplerEphemeris*>& ephs, const GpsTime& t) {
  const double max_dt = MaxEphemerisAge_s(sys);
  const KeplerEphemeris* best = nullptr;
  double best_dt = 0.0;
  for (const KeplerEphemeris* e : ephs) {
    const double dt = std::fabs(t - e->toe);
    if (dt <= max_dt && (!best || dt < best_dt)) {
      best = e;
      best_dt = dt;
    }
  }
  return best;
}

bool SolveTrueRange(System sys, const SatelliteTruthState& st, const TruthSettings& s, const ReceiverEpoch& ep,
                    SatelliteSolution* sol) {
  const KeplerEphemeris* eph = SelectEph(sys, st.ephs, ep.t);
  if (!eph) return false;
  sol->eph = eph;
  // quick elevation test before the light-time solution
  const SatState rough = EvaluateEphemeris(*eph, ep.t - 0.075);
  const Eigen::Vector3d d_enu = ep.local.C_ge() * (rough.r_ecef_m - ep.r_rx);
  if (d_enu.z() < s.sin_rough_mask * d_enu.norm()) return false;
  // broadcast residuals vary over hours: evaluate them once, at the approximate transmit time
  Eigen::Vector3d dr_orbit = Eigen::Vector3d::Zero(), dv_orbit = Eigen::Vector3d::Zero();
  double dclock_m = 0.0, dclock_rate_mps = 0.0;
  const double t_tx_rel = ep.t_rel - 0.075;
  const double fo = s.orbit_factor, fc = s.clock_factor;
  if (fo > 0.0) {
    Eigen::Vector3d er, ea, ec;
    RacAxes(rough, &er, &ea, &ec);
    dr_orbit = fo * (st.orbit_r.Value(t_tx_rel) * er + st.orbit_a.Value(t_tx_rel) * ea +
                     st.orbit_c.Value(t_tx_rel) * ec);
    dv_orbit = fo * (st.orbit_r.Rate(t_tx_rel) * er + st.orbit_a.Rate(t_tx_rel) * ea +
                     st.orbit_c.Rate(t_tx_rel) * ec);
  }
  if (fc > 0.0) {
    dclock_m = fc * st.clock.Value(t_tx_rel);
    dclock_rate_mps = fc * st.clock.Rate(t_tx_rel);
  }
  const double c = kSpeedOfLight_mps;
  const double max_age_s = MaxEphemerisAge_s(sys);
  auto truth_fn = [&, eph](const GpsTime& tx) {
    SatState x = s.blend ? BlendedBroadcastState(st.blend_sets, tx, max_age_s) : EvaluateEphemeris(*eph, tx);
    x.r_ecef_m += dr_orbit;
    x.v_ecef_mps += dv_orbit;
    x.clock_s += dclock_m / c;
    x.clock_drift_sps += dclock_rate_mps / c;
    return x;
  };
  sol->rs = SolveRange(truth_fn, ep.r_rx, ep.t);
  sol->dr_orbit = dr_orbit;
  sol->clock_err_m = dclock_m;
  sol->range_err_orbit = 0.0;
  sol->azel = AzimuthElevationEnu(ep.local.C_ge() * sol->rs.u_rx_to_sat);
  return sol->azel.el_rad >= s.mask_rad;
}

void AddBroadcastErrors(System sys, const SatelliteTruthState& st, const TruthSettings& s, const GpsTime& t,
                        SatelliteSolution* sol) {
  const RangeSolution& rs = sol->rs;
  // the orbit error seen along the line of sight (first order in its size)
  sol->range_err_orbit = rs.u_rx_to_sat.dot(sol->dr_orbit);
  if (!s.blend) return;
  // and the blend's difference from the set the receiver uses (the nearest)
  const SatState bc = EvaluateEphemeris(*sol->eph, rs.t_tx);
  const SatState tr = BlendedBroadcastState(st.blend_sets, rs.t_tx, MaxEphemerisAge_s(sys));
  sol->range_err_orbit += rs.u_rx_to_sat.dot(RotateEarth(tr.r_ecef_m - bc.r_ecef_m, t - rs.t_tx));
  sol->clock_err_m += kSpeedOfLight_mps * (tr.clock_s - bc.clock_s);
}

LineOfSight LineOfSightRates(const RangeSolution& rs, const Eigen::Vector3d& v_rx, const LocalFrame& local,
                             double el_rad) {
  LineOfSight los;
  const Eigen::Vector3d v_rel = rs.sat.v_ecef_mps - v_rx;
  const Eigen::Vector3d u_dot = (v_rel - rs.u_rx_to_sat * rs.u_rx_to_sat.dot(v_rel)) / rs.range_m;
  const Eigen::Vector3d u_enu = local.C_ge() * rs.u_rx_to_sat;
  const Eigen::Vector3d ud_enu = local.C_ge() * u_dot;
  los.el_dot = ud_enu.z() / std::max(1e-6, std::cos(el_rad));
  // the line of sight kRateStep_s on, for the rates by finite differences of the geometry
  const Eigen::Vector3d& u = rs.u_rx_to_sat;
  los.u = u;
  los.u_next = (u + kRateStep_s * (v_rel - v_rel.dot(u) * u) / rs.range_m).normalized();
  const double hz2 = u_enu.x() * u_enu.x() + u_enu.y() * u_enu.y();
  los.az_dot = (u_enu.y() * ud_enu.x() - u_enu.x() * ud_enu.y()) / std::max(1e-12, hz2);
  return los;
}

}  // namespace gvo::gnss::emulator
