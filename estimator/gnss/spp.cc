#include "estimator/gnss/spp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/ionosphere.h"
#include "sensors/gnss/models/troposphere.h"

namespace gvo::est {

using gnss::kSpeedOfLight_mps;

void SppOptions::Check(Checker c) const {
  c.Range("elevation_mask_deg", elevation_mask_deg, "[-5, 60]");
  c.Range("sigma_a_m", sigma_a_m, "(0, 100]");
  c.Range("sigma_b_m", sigma_b_m, "[0, 100]");
  c.Range("doppler_sigma_mps", doppler_sigma_mps, "(0, 100]");
  c.Range("outlier_probability", outlier_probability, "(0.5, 1)");
  c.Range("max_iterations", max_iterations, "[2, 100]");
  c.Range("max_pdop", max_pdop, "(1, 1000]");
  c.Range("cn0_ref_dbhz", cn0_ref_dbhz, "[0, 60]");
}

bool SppOptions::IsValid(std::string* why) const { return IsValidBy(*this, "spp", why); }

namespace {
// Standard normal quantile by bisection on the exact CDF.
double NormalQuantile(double p) {
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

namespace {
double ChiSquareQuantileUncached(double p, int k) {
  // closed forms for k = 1 (a squared normal) and k = 2 (an exponential);
  // Wilson-Hilferty is 3 % high at k = 1, p = 0.999
  if (k == 1) {
    const double z = NormalQuantile(0.5 * (1.0 + p));
    return z * z;
  }
  if (k == 2) return -2.0 * std::log1p(-p);
  const double z = NormalQuantile(p);
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}
}  // namespace

double ChiSquareQuantile(double p, int k) {
  // the bisection costs 100 erfc calls, and SPP asks for the same few (p, k) at every epoch
  constexpr int kCached = 64;
  struct Entry {
    double p = -1.0, q = 0.0;
  };
  thread_local std::array<Entry, kCached> cache;
  if (k < 0 || k >= kCached) return ChiSquareQuantileUncached(p, k);
  Entry& e = cache[k];
  if (e.p != p) e = {p, ChiSquareQuantileUncached(p, k)};
  return e.q;
}

gnss::GpsTime SppSolution::ReceptionTime() const {
  if (clock_m.empty()) return t_rx;
  return t_rx - clock_m.begin()->second / kSpeedOfLight_mps;
}

namespace {

// N += w h h^T and (b given) b += w r h for a design row h = (g, e_c): the geometry g and a 1
// for the receiver clock c (the only nonzero entries), written out.
template <typename Matrix, typename Vector>
void AddNormalRow(const Eigen::Vector3d& g, int c, double w, double r, Matrix* N, Vector* b) {
  const int ic = 3 + c;
  N->template topLeftCorner<3, 3>().noalias() += (w * g) * g.transpose();
  const Eigen::Vector3d wg = w * g;
  for (int i = 0; i < 3; ++i) {
    (*N)(i, ic) += wg[i];
    (*N)(ic, i) += wg[i];
  }
  (*N)(ic, ic) += w;
  if (b) {
    b->template head<3>() += r * wg;
    (*b)[ic] += w * r;
  }
}

constexpr double kAtmosphereReuse_m = 1.0;
// a position and one clock per system (SatId has 7 systems)
constexpr int kMaxUnknowns = 10;
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxUnknowns>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;

// One satellite of the solution: its state at the transmit time t_rx - P/c - dts (no
// receiver clock needed) and what the iterations reuse.
struct Row {
  const SatMeasurement* meas;
  SatGeometry geo;  // geo.at_tx: the satellite not yet rotated
  int clock_index;
  bool active = true;
  // where the elevation and the atmosphere were last computed: a position that moved less
  // than kAtmosphereReuse_m since changes them by micrometres (an elevation change of
  // 1 m / 20,000 km), so the iterations and outlier attempts that end near it reuse them
  Eigen::Vector3d r_atmo = Eigen::Vector3d::Constant(gnss::kNaN);
  double iono_m = 0.0, tropo_m = 0.0;
  gnss::AzEl azel;
};

// The satellites with an ephemeris, each with the index of its system's receiver clock.
std::vector<Row> SppRows(const EpochMeasurements& m, const gnss::NavData& nav, std::map<gnss::System, int>* clocks) {
  std::map<gnss::System, int>& clock_index = *clocks;
  std::vector<Row> rows;
  for (const auto& s : m.sats) {
    const gnss::KeplerEphemeris* eph = nav.Find(s.sat, m.t_rx);
    if (!eph) continue;
    Row r;
    r.meas = &s;
    r.geo.sat = s.sat;
    r.geo.eph = eph;
    const gnss::GpsTime t_tx = gnss::TransmitTimeFromPseudorange(*eph, m.t_rx, s.pseudorange_m);
    r.geo.t_tx = t_tx;
    r.geo.at_tx = gnss::EvaluateEphemeris(*eph, t_tx);
    if (!clock_index.count(s.sat.sys)) {
      const int idx = static_cast<int>(clock_index.size());
      clock_index[s.sat.sys] = idx;
    }
    r.clock_index = clock_index[s.sat.sys];
    rows.push_back(r);
  }
  return rows;
}

// What one iteration needs of the epoch and the position.
struct SppIterate {
  const EpochMeasurements& m;
  const gnss::NavData& nav;
  const SppOptions& opt;
  bool near_surface;
  gnss::Geodetic geo;
  gnss::LocalFrame local;
  double mask, doy;
  bool have_iono;
};

// The row's geometry at the position r and, near the surface, its elevation and atmosphere
// (reused within kAtmosphereReuse_m); its design row h, weight and residual. False for a
// satellite under the mask.
bool LinearizeRow(const SppIterate& c, const Eigen::VectorXd& x, Row* row_out,
                  Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> h,
                  double* weight, double* residual) {
  Row& row = *row_out;
  const Eigen::Vector3d r = x.head<3>();
  const EpochMeasurements& m = c.m;
  const gnss::NavData& nav = c.nav;
  const SppOptions& opt = c.opt;
  const gnss::Geodetic& geo = c.geo;
  const gnss::LocalFrame& local = c.local;
  const double mask = c.mask, doy = c.doy;
  const bool have_iono = c.have_iono, near_surface = c.near_surface;
  SatGeometry& g = row.geo;
  g.sat_state = gnss::AtReception(g.at_tx, r);
  const Eigen::Vector3d d = g.sat_state.r_ecef_m - r;
  g.range_m = d.norm();
  g.u_rx_to_sat = d / g.range_m;
  double el = M_PI / 2;
  g.iono_m = g.tropo_m = 0.0;
  if (near_surface) {
    if (!((r - row.r_atmo).norm() < kAtmosphereReuse_m)) {
      row.r_atmo = r;
      row.azel = gnss::AzimuthElevationEnu(local.C_ge() * g.u_rx_to_sat);
      row.iono_m = row.tropo_m = 0.0;
      if (row.azel.el_rad >= mask) {
        if (have_iono)
          row.iono_m = kSpeedOfLight_mps *
                       gnss::KlobucharDelay(nav.gps_iono, geo, row.azel, m.t_rx.tow_s()).delay_s *
                       gnss::IonoScaleFromL1(row.meas->wavelength_m);
        if (opt.troposphere) row.tropo_m = gnss::SlantTroposphereDelay(row.azel.el_rad, geo.lat_rad, geo.h_m, doy);
      }
    }
    g.azel = row.azel;
    el = g.azel.el_rad;
    if (el < mask) return false;
    g.iono_m = row.iono_m;
    g.tropo_m = row.tropo_m;
  }
  const double model = g.range_m + x[3 + row.clock_index] - kSpeedOfLight_mps * g.sat_state.clock_s +
                       g.iono_m + g.tropo_m;
  h.setZero();
  h.head<3>() = -g.u_rx_to_sat.transpose();
  h[3 + row.clock_index] = 1.0;
  const double se = std::max(std::sin(el), 0.05);
  const double var = opt.sigma_a_m * opt.sigma_a_m + opt.sigma_b_m * opt.sigma_b_m / (se * se);
  *weight = 1.0 / var;
  *residual = row.meas->pseudorange_m - model;
  return true;
}

// The weighted sum of squares of the residuals, and the index of the largest term.
double WeightedChiSquare(const Eigen::VectorXd& res, const Eigen::VectorXd& w, int* worst) {
  double chi2 = 0.0, worst_norm = 0.0;
  *worst = -1;
  for (int k = 0; k < static_cast<int>(res.size()); ++k) {
    const double nr = res[k] * res[k] * w[k];
    chi2 += nr;
    if (nr > worst_norm) {
      worst_norm = nr;
      *worst = k;
    }
  }
  return chi2;
}

// The accepted solution x with its design rows H of the used rows: the PDOP (from the
// unweighted normal matrix, an unobserved clock pinned), the clocks, the residuals, and each
// satellite's geometry and use.
void Accept(const Eigen::VectorXd& x, const Eigen::MatrixXd& H, const Eigen::VectorXd& res,
            const std::vector<int>& used_rows, const std::vector<bool>& observed,
            const std::map<gnss::System, int>& clock_index, const SppOptions& opt, std::vector<Row>* rows_io,
            SppSolution* out) {
  std::vector<Row>& rows = *rows_io;
  SppSolution& sol = *out;
  const int nx = static_cast<int>(x.size()), nclk = nx - 3, n = static_cast<int>(res.size());
  SmallMatrix N0 = SmallMatrix::Zero(nx, nx);
  for (int k = 0; k < n; ++k)
    AddNormalRow(H.row(k).head<3>().transpose(), rows[used_rows[k]].clock_index, 1.0, 0.0, &N0,
                 static_cast<SmallVector*>(nullptr));
  for (int c = 0; c < nclk; ++c)
    if (!observed[c]) N0(3 + c, 3 + c) = 1.0;
  const SmallMatrix Q = N0.inverse();
  sol.pdop = std::sqrt(std::max(0.0, Q(0, 0) + Q(1, 1) + Q(2, 2)));
  sol.valid = std::isfinite(sol.pdop) && sol.pdop <= opt.max_pdop;
  sol.r_ecef_m = x.head<3>();
  for (const auto& [sys, idx] : clock_index)
    if (observed[idx]) sol.clock_m[sys] = x[3 + idx];
  sol.used = n;
  double s2 = 0.0;
  for (int k = 0; k < n; ++k) s2 += res[k] * res[k];
  sol.residual_rms_m = std::sqrt(s2 / std::max(1, n));
  for (auto& row : rows) row.geo.used = false;
  for (int k = 0; k < n; ++k) {
    rows[used_rows[k]].geo.used = true;
    rows[used_rows[k]].geo.residual_m = res[k];
  }
  for (auto& row : rows) sol.sats.push_back(row.geo);
}

}  // namespace

SppSolution SolveSpp(const EpochMeasurements& m, const gnss::NavData& nav, const SppOptions& opt,
                     const Eigen::Vector3d* r_guess) {
  SppSolution sol;
  sol.t_rx = m.t_rx;
  constexpr double kConvergedStep_m = 1.0;
  std::map<gnss::System, int> clock_index;
  std::vector<Row> rows = SppRows(m, nav, &clock_index);
  const int nclk = static_cast<int>(clock_index.size());
  const int nx = 3 + nclk;
  if (nx > kMaxUnknowns) throw std::logic_error("SolveSpp: more receiver clocks than systems");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx);
  if (r_guess) x.head<3>() = *r_guess;
  const double mask = gnss::DegToRad(opt.elevation_mask_deg);
  const double doy = gnss::FractionalDayOfYear(m.t_rx);
  const bool have_iono = opt.ionosphere && nav.gps_iono.valid;
  // each iteration's design rows, weights and residuals (reused across iterations)
  Eigen::MatrixXd hall(static_cast<Eigen::Index>(rows.size()), nx);
  std::vector<double> ws, rs;
  ws.reserve(rows.size());
  rs.reserve(rows.size());

  // the last step's size: the mask and the atmosphere wait until the iteration is within a
  // few km (a guess may be anywhere); an outlier attempt starts from the converged position
  // of the one before, near the surface already
  double last_step = 1e9;
  Eigen::MatrixXd H;  // the last iteration's design rows, weights and residuals
  Eigen::VectorXd w, res;
  for (int attempt = 0; attempt < 8; ++attempt) {
    bool converged = false;
    std::vector<int> used_rows;
    std::vector<bool> observed;
    int n_unknowns = nx;
    for (int it = 0; it < opt.max_iterations; ++it) {
      const Eigen::Vector3d r = x.head<3>();
      // the mask and the atmosphere only once the position is within a few km
      const bool near_surface = r.norm() > 6.0e6 && r.norm() < 7.0e6 && last_step < 5e3;
      const gnss::Geodetic geo = near_surface ? gnss::EcefToGeodetic(r) : gnss::Geodetic{};
      const SppIterate c{m, nav, opt, near_surface, geo, near_surface ? gnss::LocalFrame(geo) : gnss::LocalFrame(),
                         mask, doy, have_iono};
      used_rows.clear();
      ws.clear();
      rs.clear();
      for (size_t i = 0; i < rows.size(); ++i) {
        Row& row = rows[i];
        if (!row.active) continue;
        double wk, rk;
        if (!LinearizeRow(c, x, &row, hall.row(static_cast<Eigen::Index>(ws.size())), &wk, &rk)) continue;
        ws.push_back(wk);
        rs.push_back(rk);
        used_rows.push_back(static_cast<int>(i));
      }
      // a clock is observed when at least one of its satellites is used
      observed.assign(nclk, false);
      for (const int i : used_rows) observed[rows[i].clock_index] = true;
      const int n = static_cast<int>(ws.size());
      n_unknowns = 3 + static_cast<int>(std::count(observed.begin(), observed.end(), true));
      if (n < n_unknowns) return sol;
      H = hall.topRows(n);
      w.resize(n);
      res.resize(n);
      for (int k = 0; k < n; ++k) {
        w[k] = ws[k];
        res[k] = rs[k];
      }
      // the normal equations, row by row into matrices of the unknowns' size at most (no
      // allocation); clocks of systems with no used satellite: pinned
      SmallMatrix N = SmallMatrix::Zero(nx, nx);
      SmallVector b = SmallVector::Zero(nx);
      for (int k = 0; k < n; ++k) AddNormalRow(H.row(k).head<3>().transpose(), rows[used_rows[k]].clock_index, w[k], res[k], &N, &b);
      for (int c = 0; c < nclk; ++c)
        if (!observed[c]) N(3 + c, 3 + c) = 1.0;
      const SmallVector dx = N.ldlt().solve(b);
      if (!dx.allFinite()) return sol;
      x += dx;
      last_step = dx.head<3>().norm();
      // converged: the range's curvature leaves a step d in error by about d^2 / (2 * 20,000 km)
      // (2.5e-8 m for 1 m) and the elevation and atmosphere are reused within 1 m anyway, so a
      // step below kConvergedStep_m needs no further iteration to check it
      if (near_surface && last_step < kConvergedStep_m) {
        // the residuals at the solution: the model is linear to within that error
        res.noalias() -= H * dx;
        converged = true;
        break;
      }
    }
    if (!converged) return sol;
    const int n = static_cast<int>(res.size());
    const int dof = n - n_unknowns;
    int worst = -1;
    const double chi2 = WeightedChiSquare(res, w, &worst);
    if (dof > 0 && chi2 > ChiSquareQuantile(opt.outlier_probability, dof)) {
      if (n - 1 >= n_unknowns + 1) {
        rows[used_rows[worst]].active = false;
        continue;
      }
      return sol;  // still inconsistent and nothing left to remove: no solution (as RTKLIB's valsol)
    }
    Accept(x, H, res, used_rows, observed, clock_index, opt, &rows, &sol);
    return sol;
  }
  return sol;
}

namespace {

// Weighted least squares of the Doppler range rates of the satellites in geos for the antenna
// velocity and one clock drift, with chi-square outlier exclusion (as the position).
void FitDopplerVelocity(const EpochMeasurements& m, const std::vector<const SatGeometry*>& geos,
                        const SppOptions& opt, SppSolution* sol) {
  sol->valid_velocity = false;
  std::map<gnss::SatId, const SatMeasurement*> meas;
  for (const auto& s : m.sats) meas[s.sat] = &s;
  struct Row {
    Eigen::Vector4d h;
    double y, w;
  };
  std::vector<Row> rows;
  for (const SatGeometry* g : geos) {
    const auto it = meas.find(g->sat);
    if (it == meas.end() || !std::isfinite(it->second->doppler_hz)) continue;
    const SatMeasurement* s = it->second;
    // -lambda D = rho_dot + c dtr_dot - c dts_dot, with the light-time
    // derivative in rho_dot = (A - u.v_r) / k, A = u.v_s, k = 1 + (A - B) / c
    // and B the Earth-rotation term (as gnss::RangeSolution::RangeRate). The
    // factor k (up to 3e-6 at 800 m/s, i.e. 2 mm/s) is applied to the
    // observation; on the receiver clock drift it is below 1e-5 m/s.
    const Eigen::Vector3d& r_s = g->sat_state.r_ecef_m;
    const double a = g->u_rx_to_sat.dot(g->sat_state.v_ecef_mps);
    const double b = gnss::kOmegaEarth_radps * (g->u_rx_to_sat.x() * r_s.y() - g->u_rx_to_sat.y() * r_s.x());
    const double k = 1.0 + (a - b) / kSpeedOfLight_mps;
    const double y = k * (-s->wavelength_m * s->doppler_hz + kSpeedOfLight_mps * g->sat_state.clock_drift_sps) - a;
    Row r;
    r.h << -g->u_rx_to_sat, 1.0;
    r.y = y;
    const double se = std::max(std::sin(g->azel.el_rad), 0.05);
    // C/N0 weighting below cn0_ref_dbhz (the SIGMA-epsilon form, as the TDCP phases)
    double f = 1.0;
    if (opt.cn0_ref_dbhz > 0.0 && std::isfinite(s->cn0_dbhz))
      f = std::max(1.0, std::pow(10.0, (opt.cn0_ref_dbhz - s->cn0_dbhz) / 20.0));
    r.w = se * se / (opt.doppler_sigma_mps * opt.doppler_sigma_mps * f * f);
    rows.push_back(r);
  }
  while (rows.size() >= 4) {
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    for (const auto& r : rows) {
      N += r.w * r.h * r.h.transpose();
      b += r.w * r.y * r.h;
    }
    const Eigen::Vector4d x = N.ldlt().solve(b);
    if (!x.allFinite()) return;
    double chi2 = 0.0, worst = 0.0;
    size_t wi = 0;
    for (size_t k = 0; k < rows.size(); ++k) {
      const double e = rows[k].y - rows[k].h.dot(x);
      const double nr = e * e * rows[k].w;
      chi2 += nr;
      if (nr > worst) {
        worst = nr;
        wi = k;
      }
    }
    const int dof = static_cast<int>(rows.size()) - 4;
    if (dof > 0 && chi2 > ChiSquareQuantile(opt.outlier_probability, dof)) {
      if (rows.size() > 5) {
        rows.erase(rows.begin() + static_cast<long>(wi));
        continue;
      }
      return;  // inconsistent Dopplers and nothing left to remove: no velocity
    }
    // the geometry's dilution, as the position's PDOP test: a poor one amplifies every
    // Doppler error into the velocity
    Eigen::Matrix4d N0 = Eigen::Matrix4d::Zero();
    for (const auto& r : rows) N0 += r.h * r.h.transpose();
    const Eigen::Matrix4d Q = N0.inverse();
    const double dop = std::sqrt(std::max(0.0, Q(0, 0) + Q(1, 1) + Q(2, 2)));
    if (!(dop <= opt.max_pdop)) return;
    sol->v_ecef_mps = x.head<3>();
    // N = sum sin^2(el) / (sigma^2 f^2) h h^T = N_unit / sigma^2: the cofactor is N_unit^-1 = N^-1 / sigma^2
    sol->velocity_cofactor_ecef = N.inverse().topLeftCorner<3, 3>() / (opt.doppler_sigma_mps * opt.doppler_sigma_mps);
    sol->clock_drift_mps = x[3];
    sol->velocity_used = static_cast<int>(rows.size());
    sol->valid_velocity = true;
    return;
  }
}

}  // namespace

void SolveVelocity(const EpochMeasurements& m, const SppOptions& opt, SppSolution* sol) {
  sol->valid_velocity = false;
  if (!sol->valid) return;
  // every satellite above the mask: one whose pseudorange failed the position's test
  // (code multipath) can still have a good Doppler, and the velocity's own test judges it
  const double mask = gnss::DegToRad(opt.elevation_mask_deg);
  std::vector<const SatGeometry*> geos;
  for (const auto& g : sol->sats)
    if (g.azel.el_rad >= mask) geos.push_back(&g);
  FitDopplerVelocity(m, geos, opt, sol);
}

void SolveVelocityAt(const EpochMeasurements& m, const gnss::NavData& nav, const SppOptions& opt,
                     const Eigen::Vector3d& r_ecef_m, SppSolution* sol) {
  sol->valid_velocity = false;
  const double mask = gnss::DegToRad(opt.elevation_mask_deg);
  std::vector<SatGeometry> all;
  all.reserve(m.sats.size());
  for (const auto& s : m.sats) {
    const gnss::KeplerEphemeris* eph = nav.Find(s.sat, m.t_rx);
    if (!eph || !std::isfinite(s.doppler_hz) || !std::isfinite(s.pseudorange_m)) continue;
    SatGeometry g;
    g.sat = s.sat;
    g.eph = eph;
    g.t_tx = gnss::TransmitTimeFromPseudorange(*eph, m.t_rx, s.pseudorange_m);
    g.at_tx = gnss::EvaluateEphemeris(*eph, g.t_tx);
    g.sat_state = gnss::AtReception(g.at_tx, r_ecef_m);
    const Eigen::Vector3d d = g.sat_state.r_ecef_m - r_ecef_m;
    g.range_m = d.norm();
    g.u_rx_to_sat = d / g.range_m;
    g.azel = gnss::AzimuthElevation(r_ecef_m, g.sat_state.r_ecef_m);
    if (g.azel.el_rad < mask) continue;
    all.push_back(g);
  }
  std::vector<const SatGeometry*> geos;
  for (const auto& g : all) geos.push_back(&g);
  FitDopplerVelocity(m, geos, opt, sol);
}

}  // namespace gvo::est
