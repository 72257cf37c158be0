#include "estimator/tdcp/measurements.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/ionosphere.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/models/troposphere.h"

namespace gvo::est::tdcp {

using Eigen::Vector3d;
using gnss::kSpeedOfLight_mps;

const PhaseSat* EpochData::Find(const gnss::SatId& id) const {
  for (const auto& s : sats)
    if (s.sat == id) return &s;
  return nullptr;
}

PhaseSat MakePhaseSat(const SatMeasurement& s, const gnss::KeplerEphemeris* eph, const gnss::GpsTime& t_tx,
                      const gnss::SatState& at_tx) {
  PhaseSat p;
  p.sat = s.sat;
  p.phase_cyc = s.phase_cyc;
  p.doppler_hz = s.doppler_hz;
  p.lambda_m = s.wavelength_m;
  p.lli = s.lli;
  p.half_cycle = s.half_cycle;
  p.cn0_dbhz = s.cn0_dbhz;
  p.eph = eph;
  p.t_tx = t_tx;
  p.at_tx = at_tx;
  return p;
}

EpochData Prepare(const EpochMeasurements& m, const gnss::NavData& nav, const SppSolution& spp) {
  EpochData d;
  d.t_rx = m.t_rx;
  size_t next = 0;  // spp.sats follows m.sats' order
  for (const auto& s : m.sats) {
    const SatGeometry* g = nullptr;
    if (!spp.sats.empty() && next < spp.sats.size() && spp.sats[next].sat == s.sat) g = &spp.sats[next++];
    if (!std::isfinite(s.phase_cyc) || s.phase_cyc == 0.0) continue;
    const gnss::KeplerEphemeris* eph = !spp.sats.empty() ? (g ? g->eph : nullptr) : nav.Find(s.sat, m.t_rx);
    if (!eph) continue;
    const gnss::GpsTime t_tx = g ? g->t_tx : gnss::TransmitTimeFromPseudorange(*eph, m.t_rx, s.pseudorange_m);
    d.sats.push_back(MakePhaseSat(s, eph, t_tx, g ? g->at_tx : gnss::EvaluateEphemeris(*eph, t_tx)));
  }
  return d;
}

Vector3d SatAtReception(const gnss::KeplerEphemeris& eph, const PhaseSat& p, const gnss::GpsTime& t_rx,
                        const Vector3d& r_rx, bool light_time, double* clock_s) {
  if (!light_time) {
    const gnss::SatState s = gnss::EvaluateEphemeris(eph, t_rx);
    *clock_s = s.clock_s;
    return s.r_ecef_m;
  }
  const gnss::SatState s = p.eph == &eph ? p.at_tx : gnss::EvaluateEphemeris(eph, p.t_tx);
  *clock_s = s.clock_s;
  return gnss::AtReception(s, r_rx).r_ecef_m;
}

ObservableBuilder::ObservableBuilder(const gnss::GpsTime& t_a, const gnss::GpsTime& t_b, const Vector3d& r_a,
                                     const Vector3d& r_b, const PhaseModel& model, const gnss::KlobucharParams& iono)
    : t_a_(t_a),
      t_b_(t_b),
      r_a_(r_a),
      r_b_(r_b),
      model_(model),
      iono_(iono),
      geo_b_(gnss::EcefToGeodetic(r_b)),
      doy_(gnss::FractionalDayOfYear(t_b)) {}

bool ObservableBuilder::Form(const PhaseSat& pa, const PhaseSat& pb, Observable* out) const {
  // one ephemeris for both epochs: a set change must not enter the difference
  const gnss::KeplerEphemeris* eph = pa.eph;
  if (std::fabs(t_b_ - eph->toe) > 4 * 3600.0) return false;
  Observable& c = *out;
  c.sat = pb.sat;
  c.a = &pa;
  c.b = &pb;
  double clk_a, clk_b;
  c.s_a = SatAtReception(*eph, pa, t_a_, r_a_, model_.light_time, &clk_a);
  c.s_b = SatAtReception(*eph, pb, t_b_, r_b_, model_.light_time, &clk_b);
  const gnss::AzEl azel_a = gnss::AzimuthElevation(r_a_, c.s_a);
  const gnss::AzEl azel_b = gnss::AzimuthElevation(r_b_, c.s_b);
  c.el_a_rad = azel_a.el_rad;
  c.el_b_rad = azel_b.el_rad;
  if (azel_a.el_rad < model_.elevation_mask_rad || azel_b.el_rad < model_.elevation_mask_rad) return false;
  c.sd_m = pb.lambda_m * (pb.phase_cyc - pa.phase_cyc);
  if (model_.satellite_clock_drift) c.sd_m += kSpeedOfLight_mps * (clk_b - clk_a);
  // both epochs' atmosphere at b's receiver position, each with its own line of sight
  if (model_.troposphere)
    c.sd_m -= gnss::SlantTroposphereDelay(azel_b.el_rad, geo_b_.lat_rad, geo_b_.h_m, doy_) -
              gnss::SlantTroposphereDelay(azel_a.el_rad, geo_b_.lat_rad, geo_b_.h_m, doy_);
  if (model_.ionosphere && iono_.valid)
    // the ICD form jumps where its day term ends: a step no phase difference has
    c.sd_m += gnss::IonoScaleFromL1(pb.lambda_m) * kSpeedOfLight_mps *
              (gnss::KlobucharDelay(iono_, geo_b_, azel_b, t_b_.tow_s(), true).delay_s -
               gnss::KlobucharDelay(iono_, geo_b_, azel_a, t_a_.tow_s(), true).delay_s);
  c.sigma_m = 0.0;
  return true;
}

double GeometryFreeResidual(const Observable& o, const Vector3d& r_a, const Vector3d& r_b) {
  const Vector3d d_a = o.s_a - r_a, d_b = o.s_b - r_b;
  return o.sd_m - gnss::RangeChange(d_a, d_b, o.s_b - o.s_a, r_b - r_a);
}

size_t ReferenceOf(const std::vector<const Observable*>& list) {
  const auto it = std::max_element(list.begin(), list.end(),
                                   [](const Observable* x, const Observable* y) { return x->el_b_rad < y->el_b_rad; });
  return static_cast<size_t>(it - list.begin());
}

std::map<gnss::System, SystemGroup> GroupBySystem(const std::vector<Observable>& obs) {
  std::map<gnss::System, SystemGroup> by_sys;
  for (const auto& o : obs) by_sys[o.sat.sys].list.push_back(&o);
  for (auto& [sys, g] : by_sys) g.reference = ReferenceOf(g.list);
  return by_sys;
}

double BetweenSatellites(const Observable& k, const Observable& r) { return k.sd_m - r.sd_m; }

double BetweenSatellitesSigma(const Observable& k, const Observable& r) { return std::hypot(k.sigma_m, r.sigma_m); }

double PhaseSigma(const PhaseWeighting& w, const Observable& o) {
  const double cn0_dbhz = std::fmin(o.a->cn0_dbhz, o.b->cn0_dbhz);
  double f = 1.0;
  if (w.cn0_ref_dbhz > 0.0 && std::isfinite(cn0_dbhz)) f = std::max(1.0, std::pow(10.0, (w.cn0_ref_dbhz - cn0_dbhz) / 20.0));
  double sigma_m = w.tdcp_sigma_m / std::sqrt(2.0) * f;
  if (w.elevation_weighting) {
    const double sin_el = std::sin(std::fmin(o.el_a_rad, o.el_b_rad));
    sigma_m *= std::sqrt(0.5 * (1.0 + 1.0 / (sin_el * sin_el)));
  }
  return sigma_m;
}

}  // namespace gvo::est::tdcp
