#include "sensors/gnss/ephemeris.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/constants.h"

namespace gvo::gnss {

double GravitationalConstant(System sys) {
  if (sys == System::kBeidou) return kGmBeidou;
  return sys == System::kGalileo ? kGmGalileo : kGmGps;
}

namespace {
// BeiDou GEO satellites (PRN 1-5 and 59-63) use their own orbit-to-ECEF step.
bool IsBeidouGeo(const SatId& s) {
  return s.sys == System::kBeidou && (s.prn <= 5 || (s.prn >= 59 && s.prn <= 63));
}
}  // namespace

double SolveKepler(double m, double e) {
  double E = m + (e > 0.8 ? 0.0 : e * std::sin(m));
  if (e > 0.8) E = kGpsPi;
  for (int i = 0; i < 30; ++i) {
    const double dE = (E - e * std::sin(E) - m) / (1.0 - e * std::cos(E));
    E -= dE;
    if (std::fabs(dE) < 1e-15) break;
  }
  return E;
}

namespace {

// The eccentric anomaly at t, and what it is made from (IS-GPS-200 Table 20-IV)
struct Anomaly {
  double a, tk, n, e, E;
};
Anomaly EccentricAnomaly(const KeplerEphemeris& eph, const GpsTime& t) {
  const double mu = GravitationalConstant(eph.sat.sys);
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double n0 = std::sqrt(mu / (a * a * a));
  const double tk = t - eph.toe;
  const double n = n0 + eph.delta_n_radps;
  const double m = eph.m0_rad + n * tk;
  return {a, tk, n, eph.e, SolveKepler(m, eph.e)};
}

// clock: polynomial + relativistic term - group delay
double ClockOffset(const KeplerEphemeris& eph, const GpsTime& t, double sinE) {
  const double tc = t - eph.toc;
  const double rel = kRelativityF * eph.e * eph.sqrt_a * sinE;
  return eph.af0_s + eph.af1_sps * tc + eph.af2_sps2 * tc * tc + rel - eph.tgd_s;
}

}  // namespace

double SatelliteClockOffset(const KeplerEphemeris& eph, const GpsTime& t) {
  return ClockOffset(eph, t, std::sin(EccentricAnomaly(eph, t).E));
}

SatState EvaluateEphemeris(const KeplerEphemeris& eph, const GpsTime& t) {
  const Anomaly an = EccentricAnomaly(eph, t);
  const double a = an.a, tk = an.tk, n = an.n, e = an.e, E = an.E;
  const double sinE = std::sin(E), cosE = std::cos(E);
  const double one_m_ecosE = 1.0 - e * cosE;
  const double sq1me2 = std::sqrt(1.0 - e * e);
  // true anomaly and argument of latitude
  const double nu = std::atan2(sq1me2 * sinE, cosE - e);
  const double phi = nu + eph.omega_rad;
  const double s2p = std::sin(2.0 * phi), c2p = std::cos(2.0 * phi);
  // second harmonic corrections
  const double du = eph.cus_rad * s2p + eph.cuc_rad * c2p;
  const double dr = eph.crs_m * s2p + eph.crc_m * c2p;
  const double di = eph.cis_rad * s2p + eph.cic_rad * c2p;
  const double u = phi + du;
  const double r = a * one_m_ecosE + dr;
  const double inc = eph.i0_rad + di + eph.idot_radps * tk;
  const bool bds = eph.sat.sys == System::kBeidou;
  const double we = bds ? kOmegaEarthBeidou_radps : kOmegaEarth_radps;
  // the week term uses toe in the system's own seconds of week (BDT = GPST - 14 s)
  const double toe_sow = bds ? (eph.toe - 14.0).tow_s() : eph.toe.tow_s();
  const bool geo = IsBeidouGeo(eph.sat);
  const double omega_k_dot = eph.omega_dot_radps - (geo ? 0.0 : we);
  const double Om = eph.omega0_rad + omega_k_dot * tk - we * toe_sow;
  // rates
  const double E_dot = n / one_m_ecosE;
  const double nu_dot = E_dot * sq1me2 / one_m_ecosE;
  const double u_dot = nu_dot * (1.0 + 2.0 * (eph.cus_rad * c2p - eph.cuc_rad * s2p));
  const double r_dot = a * e * sinE * E_dot + 2.0 * nu_dot * (eph.crs_m * c2p - eph.crc_m * s2p);
  const double i_dot = eph.idot_radps + 2.0 * nu_dot * (eph.cis_rad * c2p - eph.cic_rad * s2p);
  // orbital plane and earth-fixed coordinates
  const double cu = std::cos(u), su = std::sin(u);
  const double xp = r * cu, yp = r * su;
  const double xp_dot = r_dot * cu - r * u_dot * su;
  const double yp_dot = r_dot * su + r * u_dot * cu;
  const double cO = std::cos(Om), sO = std::sin(Om), ci = std::cos(inc), si = std::sin(inc);
  SatState s;
  s.r_ecef_m = {xp * cO - yp * ci * sO, xp * sO + yp * ci * cO, yp * si};
  s.v_ecef_mps.x() = xp_dot * cO - yp_dot * ci * sO + yp * si * sO * i_dot - s.r_ecef_m.y() * omega_k_dot;
  s.v_ecef_mps.y() = xp_dot * sO + yp_dot * ci * cO - yp * si * cO * i_dot + s.r_ecef_m.x() * omega_k_dot;
  s.v_ecef_mps.z() = yp_dot * si + yp * ci * i_dot;
  if (geo) {
    // BDS-SIS-ICD 5.2.4.12: rotate by -5 degrees about x, then by we tk about z
    const double c5 = std::cos(-5.0 * kGpsPi / 180.0), s5 = std::sin(-5.0 * kGpsPi / 180.0);
    auto to_ecef = [&](double dt, const Eigen::Vector3d& r) {
      const Eigen::Vector3d rx(r.x(), c5 * r.y() + s5 * r.z(), -s5 * r.y() + c5 * r.z());
      const double a = we * (tk + dt), ca = std::cos(a), sa = std::sin(a);
      return Eigen::Vector3d(ca * rx.x() + sa * rx.y(), -sa * rx.x() + ca * rx.y(), rx.z());
    };
    const Eigen::Vector3d r_gk = s.r_ecef_m, v_gk = s.v_ecef_mps;
    s.r_ecef_m = to_ecef(0.0, r_gk);
    // velocity: the rotated inertial-like velocity plus the frame rotation
    const double h = 1e-3;
    s.v_ecef_mps = (to_ecef(h, r_gk + h * v_gk) - to_ecef(-h, r_gk - h * v_gk)) / (2.0 * h);
  }
  s.clock_s = ClockOffset(eph, t, sinE);
  const double tc = t - eph.toc;
  s.clock_drift_sps = eph.af1_sps + 2.0 * eph.af2_sps2 * tc + kRelativityF * e * eph.sqrt_a * cosE * E_dot;
  return s;
}

std::vector<const KeplerEphemeris*> SetsByToe(std::vector<const KeplerEphemeris*> sets, double min_spacing_s) {
  std::stable_sort(sets.begin(), sets.end(),
                   [](const KeplerEphemeris* a, const KeplerEphemeris* b) { return (a->toe - b->toe) < 0.0; });
  std::vector<const KeplerEphemeris*> out;
  for (const KeplerEphemeris* e : sets)
    if (out.empty() || e->toe - out.back()->toe >= std::max(1e-3, min_spacing_s)) out.push_back(e);
  return out;
}

SatState BlendedBroadcastState(const std::vector<const KeplerEphemeris*>& sets, const GpsTime& t, double max_age_s) {
  if (sets.empty()) return SatState{};
  // the last set whose toe is at or before t
  const auto it = std::upper_bound(sets.begin(), sets.end(), t,
                                   [](const GpsTime& tt, const KeplerEphemeris* e) { return (tt - e->toe) < 0.0; });
  if (it == sets.begin()) return EvaluateEphemeris(*sets.front(), t);
  if (it == sets.end()) return EvaluateEphemeris(*sets.back(), t);
  const KeplerEphemeris& a = **(it - 1);
  const KeplerEphemeris& b = **it;
  const double span = b.toe - a.toe;
  if (span > 2.0 * max_age_s) return EvaluateEphemeris(std::fabs(t - a.toe) <= std::fabs(b.toe - t) ? a : b, t);
  const double s = (t - a.toe) / span;
  const double w = 1.0 - s * s * (3.0 - 2.0 * s);
  const double w_dot = -6.0 * s * (1.0 - s) / span;
  const SatState sa = EvaluateEphemeris(a, t), sb = EvaluateEphemeris(b, t);
  SatState out;
  out.r_ecef_m = w * sa.r_ecef_m + (1.0 - w) * sb.r_ecef_m;
  out.v_ecef_mps = w * sa.v_ecef_mps + (1.0 - w) * sb.v_ecef_mps + w_dot * (sa.r_ecef_m - sb.r_ecef_m);
  out.clock_s = w * sa.clock_s + (1.0 - w) * sb.clock_s;
  out.clock_drift_sps = w * sa.clock_drift_sps + (1.0 - w) * sb.clock_drift_sps + w_dot * (sa.clock_s - sb.clock_s);
  return out;
}

void NavData::BuildIndex() {
  by_sat_.resize(ephemerides.size());
  for (size_t i = 0; i < by_sat_.size(); ++i) by_sat_[i] = static_cast<uint32_t>(i);
  std::stable_sort(by_sat_.begin(), by_sat_.end(),
                   [this](uint32_t a, uint32_t b) { return ephemerides[a].sat < ephemerides[b].sat; });
  indexed_data_ = ephemerides.data();
  indexed_size_ = ephemerides.size();
}

const KeplerEphemeris* NavData::Find(const SatId& sat, const GpsTime& t) const {
  const double max_dt = sat.sys == System::kGalileo ? 10800.0 : sat.sys == System::kBeidou ? 3600.0 + 1.0 : 7200.0 + 1.0;
  const KeplerEphemeris* best = nullptr;
  double best_dt = 0.0;
  // the nearest toe; on a tie the first in the list (the index keeps the list's order)
  auto consider = [&](const KeplerEphemeris& eph) {
    if (eph.sat != sat || eph.health != 0) return;
    const double dt = std::fabs(t - eph.toe);
    if (dt > max_dt) return;
    if (!best || dt < best_dt) {
      best = &eph;
      best_dt = dt;
    }
  };
  if (indexed_size_ == ephemerides.size() && indexed_data_ == ephemerides.data() && indexed_size_ > 0) {
    auto lo = std::lower_bound(by_sat_.begin(), by_sat_.end(), sat,
                               [this](uint32_t i, const SatId& s) { return ephemerides[i].sat < s; });
    for (; lo != by_sat_.end() && ephemerides[*lo].sat == sat; ++lo) consider(ephemerides[*lo]);
    return best;
  }
  for (const auto& eph : ephemerides) consider(eph);
  return best;
}

std::optional<KeplerEphemeris> NavData::Select(const SatId& sat, const GpsTime& t) const {
  const KeplerEphemeris* e = Find(sat, t);
  if (!e) return std::nullopt;
  return *e;
}

}  // namespace gvo::gnss
