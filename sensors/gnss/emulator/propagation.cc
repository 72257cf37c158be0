#include "sensors/gnss/emulator/propagation.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/ionosphere.h"
#include "sensors/gnss/models/phase_windup.h"

namespace gvo::gnss::emulator {

namespace {

// The half step of the central differences of the atmosphere's geometry terms, s.
constexpr double kH = 0.05;

}  // namespace

SiteTroposphere TroposphereAtSite(const EmulatorOptions& opt, const Atmosphere& atm, const Geodetic& geo,
                                  const GpsTime& t) {
  SiteTroposphere site;
  site.doy = FractionalDayOfYear(t);
  site.zenith = atm.saastamoinen ? SaastamoinenZenithDelays(StandardAtmosphere(geo.h_m, opt.tropo_relative_humidity),
                                                           geo.lat_rad, geo.h_m)
                                 : Unb3mZenithDelays(geo.lat_rad, geo.h_m, site.doy);
  // GMF coefficients of the site and day (Saastamoinen truth); MJD of the GPS epoch 1980-01-06 is 44244
  site.gmf = atm.saastamoinen ? GmfAt(geo.lat_rad, geo.lon_rad, geo.h_m, 44244.0 + t.SecondsSinceEpoch() / 86400.0)
                              : GmfCoefficients{};
  return site;
}

PathTerm Troposphere(const EmulatorOptions& opt, const Atmosphere& atm, const SiteTroposphere& site,
                     const ReceiverEpoch& ep, double el_rad, const LineOfSight& los) {
  const double el = el_rad, el_dot = los.el_dot;
  const double e_m = std::max(el - el_dot * kH, DegToRad(1.0)), e_p = std::max(el + el_dot * kH, DegToRad(1.0));
  const double e0 = std::max(el, DegToRad(1.0));
  double wet_res, wet_res_rate;
  atm.tropo_wet.ValueAndRate(ep.t_rel, &wet_res, &wet_res_rate);
  const Geodetic& geo = ep.geo;
  const bool saast = atm.saastamoinen;
  const MappingFactors m0 = saast ? GmfMapping(site.gmf, e0) : NiellMapping(e0, geo.lat_rad, geo.h_m, site.doy);
  const MappingFactors mm = saast ? GmfMapping(site.gmf, e_m) : NiellMapping(e_m, geo.lat_rad, geo.h_m, site.doy);
  const MappingFactors mpl = saast ? GmfMapping(site.gmf, e_p) : NiellMapping(e_p, geo.lat_rad, geo.h_m, site.doy);
  const ZenithDelays& zen = site.zenith;
  const double ft = opt.troposphere.Factor();
  const double zw = zen.wet_m + wet_res;
  PathTerm tropo;
  tropo.m = ft * (zen.hydrostatic_m * m0.hydrostatic + zw * m0.wet);
  tropo.rate_mps = ft * ((zen.hydrostatic_m * (mpl.hydrostatic - mm.hydrostatic) + zw * (mpl.wet - mm.wet)) / (2 * kH) +
                         wet_res_rate * m0.wet);
  return tropo;
}

PathTerm Ionosphere(const EmulatorOptions& opt, const Atmosphere& atm, const PropagationState& st,
                    const ReceiverEpoch& ep, const AzEl& azel, const LineOfSight& los) {
  PathTerm iono;
  const double fi = opt.ionosphere.Factor();
  if (!(fi > 0.0)) return iono;
  const double az = azel.az_rad, el = azel.el_rad, az_dot = los.az_dot, el_dot = los.el_dot;
  const GpsTime& t = ep.t;
  if (atm.tec_truth) {
    // the TEC field through the thin shell, its rate by the same central difference
    const double ts = t.SecondsSinceEpoch();
    const double d0 = atm.tec.SlantDelayL1M(ep.geo, {az, el}, ts);
    const double dp = atm.tec.SlantDelayL1M(ep.geo, {az + az_dot * kH, el + el_dot * kH}, ts + kH);
    const double dm = atm.tec.SlantDelayL1M(ep.geo, {az - az_dot * kH, el - el_dot * kH}, ts - kH);
    iono.m = fi * d0;
    iono.rate_mps = fi * (dp - dm) / (2 * kH);
    return iono;
  }
  const KlobucharParams& kp = atm.klobuchar;
  const double k0 = KlobucharDelay(kp, ep.geo, {az, el}, t.tow_s(), true).delay_s;
  const double kpl = KlobucharDelay(kp, ep.geo, {az + az_dot * kH, el + el_dot * kH}, (t + kH).tow_s(), true).delay_s;
  const double kmn = KlobucharDelay(kp, ep.geo, {az - az_dot * kH, el - el_dot * kH}, (t - kH).tow_s(), true).delay_s;
  double g, g_rate, sres, sres_rate;
  atm.iono_common.ValueAndRate(ep.t_rel, &g, &g_rate);
  st.iono.ValueAndRate(ep.t_rel, &sres, &sres_rate);
  const double c = kSpeedOfLight_mps;
  const double factor = 1.0 + g + sres;
  iono.m = factor > 0.0 ? fi * c * k0 * factor : 0.0;
  iono.rate_mps = factor > 0.0 ? fi * c * ((kpl - kmn) / (2 * kH) * factor + k0 * (g_rate + sres_rate)) : 0.0;
  return iono;
}

bool Received(const NlosOptions& nlos_opt, const SkyOcclusion* occlusion, const ReceiverEpoch& ep,
              const Eigen::Vector3d& u, bool* nlos, double* excess_m) {
  *nlos = false;
  if (!occlusion || !occlusion->IsBlocked(ep.t, ep.r_rx, u)) return true;
  // blocked: tracked only on a reflected path (NLOS), if the scene offers one
  if (!nlos_opt.enabled || !occlusion->NlosReflection(ep.t, ep.r_rx, u, excess_m)) return false;
  *nlos = true;
  return true;
}

PathTerm NlosPath(bool nlos, double excess_m, const SkyOcclusion* occlusion, const ReceiverEpoch& ep,
                  const LineOfSight& los) {
  PathTerm path;
  if (!nlos) return path;
  path.m = excess_m;
  double excess2 = path.m;
  if (occlusion->NlosReflection(ep.t + kRateStep_s, ep.r_rx + kRateStep_s * ep.v_rx, los.u_next, &excess2))
    path.rate_mps = (excess2 - path.m) / kRateStep_s;
  return path;
}

Windup PhaseWindup(const EmulatorOptions& opt, const ReceiverEpoch& ep, const RangeSolution& rs,
                   const LineOfSight& los, PropagationState* st) {
  Windup w;
  if (!(opt.phase_windup && ep.have_attitude)) return w;
  // the receiver's attitude against a nominal satellite antenna frame, continued in whole
  // cycles; its rate by a difference over kRateStep_s
  Eigen::Vector3d xs, ys;
  NominalSatelliteDipoles(rs.sat.r_ecef_m, rs.sat.v_ecef_mps, &xs, &ys);
  w.cyc = ContinueWindup(PhaseWindupCycles(-los.u, xs, ys, ep.C_ea.col(0), ep.C_ea.col(1)), st->windup_cyc);
  const double windup2 =
      ContinueWindup(PhaseWindupCycles(-los.u_next, xs, ys, ep.C_ea_next.col(0), ep.C_ea_next.col(1)), w.cyc);
  w.rate_cps = (windup2 - w.cyc) / kRateStep_s;
  st->windup_cyc = w.cyc;
  return w;
}

}  // namespace gvo::gnss::emulator
