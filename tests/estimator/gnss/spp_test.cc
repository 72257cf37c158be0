// SPP and Doppler velocity against the simulator's truth: exact with every
// error off, about the thermal noise with noise only, metre level with the
// default error budget; outlier rejection, degenerate epochs, single-system
// solutions, the seed and the elevation mask. ChiSquareQuantile against a
// printed table.
#include "estimator/gnss/spp.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "sensors/common/rng.h"
#include "sensors/gnss/constants.h"
#include "sim/path_trajectory.h"
#include "tests/testing/simulated.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace gvo::est {
namespace {

using gnss::kSpeedOfLight_mps;

// A static receiver with thermal noise and a free-running clock (bias up to
// 0.5 ms, i.e. 150 km), nothing else.
constexpr const char* kNoiseStatic =
    "name: spp-noise\nseed: 3\npath: {type: static, duration_s: 60}\n"
    "gnss: {errors: {all_enabled: false, noise: {enabled: true}, receiver_clock: {enabled: true}}}\n";
// Every error off: an exact receiver with a perfect clock.
constexpr const char* kAllOffStatic =
    "name: spp-all-off\npath: {type: static, duration_s: 10}\ngnss: {errors: {all_enabled: false}}\n";
// The same with the receiver clock back on: SPP estimates it.
constexpr const char* kExactStatic =
    "name: spp-exact\nseed: 4\npath: {type: static, duration_s: 20}\n"
    "gnss: {errors: {all_enabled: false, receiver_clock: {enabled: true}}}\n";
// The modelled atmosphere alone (no residuals) and the receiver clock.
constexpr const char* kAtmosphereStatic =
    "name: spp-atmosphere\nseed: 7\npath: {type: static, duration_s: 20}\n"
    "gnss: {errors: {all_enabled: false, receiver_clock: {enabled: true},\n"
    "  troposphere: {enabled: true, wet_residual_sigma_m: 0},\n"
    "  ionosphere: {enabled: true, residual_fraction: 0, residual_sat_fraction: 0}}}\n";
// The default error budget, static.
constexpr const char* kDefaultStatic = "name: spp-default\nseed: 5\npath: {type: static, duration_s: 300}\n";
// A 1 m/s drive with two corners, noise and receiver clock only.
constexpr const char* kNoiseDrive =
    "name: spp-drive\nseed: 6\npath: {waypoints: [[0, 0], [30, 0], [30, 20], [10, 20]], speed_mps: 1.0}\n"
    "gnss: {errors: {all_enabled: false, noise: {enabled: true}, receiver_clock: {enabled: true}}}\n";

using testing::NoAtmosphere;
using testing::SimData;
using testing::Simulated;

const SatGeometry* FindGeo(const SppSolution& s, const gnss::SatId& sat) {
  for (const auto& g : s.sats)
    if (g.sat == sat) return &g;
  return nullptr;
}

const gnss::SatTruth* FindTruth(const gnss::EpochTruth& t, const gnss::SatId& sat) {
  for (const auto& s : t.sats)
    if (s.sat == sat) return &s;
  return nullptr;
}

// Horizontal and vertical errors in the local frame of the truth.
Eigen::Vector3d EnuError(const Eigen::Vector3d& r_est, const Eigen::Vector3d& r_true) {
  return gnss::RotationEnuFromEcef(gnss::EcefToGeodetic(r_true)) * (r_est - r_true);
}

// ---------------------------------------------------------------------------
// ChiSquareQuantile

TEST(ChiSquareQuantile, MatchesPrintedTable) {
  // Upper-tail critical values, NIST/SEMATECH e-Handbook of Statistical
  // Methods, 1.3.6.7.4 "Critical Values of the Chi-Square Distribution"
  // (https://www.itl.nist.gov/div898/handbook/eda/section3/eda3674.htm).
  // The header promises 2 %.
  struct Row {
    double p;
    int k;
    double chi2;
  };
  const Row rows[] = {
      {0.999, 1, 10.828}, {0.999, 2, 13.816}, {0.999, 3, 16.266}, {0.999, 5, 20.515},
      {0.999, 10, 29.588}, {0.999, 20, 45.315}, {0.999, 30, 59.703},
      {0.99, 1, 6.635},   {0.99, 5, 15.086},  {0.99, 10, 23.209},
      {0.95, 1, 3.841},   {0.95, 2, 5.991},   {0.95, 10, 18.307}, {0.95, 20, 31.410},
  };
  for (const Row& r : rows)
    EXPECT_NEAR(ChiSquareQuantile(r.p, r.k), r.chi2, 0.02 * r.chi2) << "p " << r.p << " k " << r.k;
}

TEST(ChiSquareQuantile, OneAndTwoDegreesOfFreedomInClosedForm) {
  // k = 1: the square of the two-sided normal quantile (z_0.9995 = 3.290527);
  // k = 2: the exponential distribution, -2 ln(1 - p).
  EXPECT_NEAR(ChiSquareQuantile(0.999, 1), 3.290527 * 3.290527, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 1.959964 * 1.959964, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 2), -2.0 * std::log(0.001), 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.9, 2), -2.0 * std::log(0.1), 1e-6);
}

TEST(ChiSquareQuantile, GrowsWithProbabilityAndDegreesOfFreedom) {
  for (int k = 1; k <= 40; ++k) {
    EXPECT_LT(ChiSquareQuantile(0.95, k), ChiSquareQuantile(0.99, k)) << k;
    EXPECT_LT(ChiSquareQuantile(0.99, k), ChiSquareQuantile(0.999, k)) << k;
    EXPECT_LT(ChiSquareQuantile(0.999, k), ChiSquareQuantile(0.999, k + 1)) << k;
    // the median is about k (mean k, mildly skewed)
    EXPECT_NEAR(ChiSquareQuantile(0.5, k), k, 0.7) << k;
  }
}

TEST(SppOptions, DefaultsAreValidAndRangesChecked) {
  std::string why;
  EXPECT_TRUE(SppOptions{}.IsValid(&why)) << why;
  SppOptions o;
  o.outlier_probability = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("outlier_probability"), std::string::npos) << why;
  o = SppOptions{};
  o.sigma_a_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = SppOptions{};
  o.elevation_mask_deg = 70;
  EXPECT_FALSE(o.IsValid(&why));
}

// ---------------------------------------------------------------------------
// SolveSpp

TEST(SolveSpp, ExactDataGivesExactPositionAndClock) {
  for (const char* yaml : {kAllOffStatic, kExactStatic}) {
    const SimData& d = Simulated(yaml);
    const SppOptions opt = NoAtmosphere();
    ASSERT_FALSE(d.epochs.empty());
    for (size_t k = 0; k < d.epochs.size(); ++k) {
      const auto& truth = d.sim.gnss.truth[k];
      const SppSolution s = SolveSpp(d.epochs[k], d.sim.nav, opt, nullptr);
      ASSERT_TRUE(s.valid) << k;
      EXPECT_LT((s.r_ecef_m - truth.r_antenna_ecef).norm(), 1e-3) << k;
      ASSERT_EQ(s.clock_m.size(), 2u);
      for (const auto& [sys, clk] : s.clock_m)
        EXPECT_NEAR(clk, kSpeedOfLight_mps * truth.clock_bias_s, 1e-3) << k << " " << static_cast<char>(sys);
      EXPECT_LT(s.residual_rms_m, 1e-3) << k;
      EXPECT_EQ(s.used, static_cast<int>(d.epochs[k].sats.size())) << k;
      // the reception time follows from the clock, to two steps of the time
      // tag's resolution (about 6e-11 s at this time of week)
      EXPECT_NEAR(s.ReceptionTime() - truth.t_rx_true, 0.0, 2e-10) << k;
      EXPECT_EQ(s.t_rx, d.epochs[k].t_rx);
    }
  }
}

TEST(SolveSpp, GeometryMatchesTheEmulator) {
  const SimData& d = Simulated(kExactStatic);
  const SppSolution s = SolveSpp(d.epochs[0], d.sim.nav, NoAtmosphere(), nullptr);
  ASSERT_TRUE(s.valid);
  const auto& truth = d.sim.gnss.truth[0];
  ASSERT_EQ(s.sats.size(), truth.sats.size());
  for (const auto& g : s.sats) {
    const gnss::SatTruth* t = FindTruth(truth, g.sat);
    ASSERT_NE(t, nullptr) << g.sat.ToString();
    // light time and Sagnac as the emulator: the true range to 1 mm
    EXPECT_NEAR(g.range_m, t->range_m, 1e-3) << g.sat.ToString();
    EXPECT_NEAR(g.azel.el_rad, t->el_rad, 1e-6) << g.sat.ToString();
    EXPECT_NEAR(std::remainder(g.azel.az_rad - t->az_rad, 2 * M_PI), 0.0, 1e-6) << g.sat.ToString();
    EXPECT_NEAR(g.u_rx_to_sat.norm(), 1.0, 1e-12);
    EXPECT_EQ(g.iono_m, 0.0);
    EXPECT_EQ(g.tropo_m, 0.0);
    EXPECT_TRUE(g.used);
  }
  EXPECT_GT(s.pdop, 1.0);
  EXPECT_LT(s.pdop, 4.0);
}

TEST(SolveSpp, NoiseOnlyWithinAboutAMetre) {
  const SimData& d = Simulated(kNoiseStatic);
  const SppOptions opt = NoAtmosphere();
  double s2 = 0.0, c2 = 0.0;
  int n = 0;
  for (size_t k = 0; k < d.epochs.size(); ++k) {
    const auto& truth = d.sim.gnss.truth[k];
    const SppSolution s = SolveSpp(d.epochs[k], d.sim.nav, opt, nullptr);
    ASSERT_TRUE(s.valid) << k;
    const double e = (s.r_ecef_m - truth.r_antenna_ecef).norm();
    EXPECT_LT(e, 3.0) << k;
    s2 += e * e;
    for (const auto& [sys, clk] : s.clock_m) {
      const double ce = clk - kSpeedOfLight_mps * truth.clock_bias_s;
      EXPECT_LT(std::abs(ce), 5.0) << k << " " << static_cast<char>(sys);
      c2 += ce * ce / s.clock_m.size();
    }
    ++n;
  }
  const double rms = std::sqrt(s2 / n), clock_rms = std::sqrt(c2 / n);
  std::printf("noise only: 3D RMS %.3f m, clock RMS %.3f m over %d epochs\n", rms, clock_rms, n);
  EXPECT_LT(rms, 1.0);
  EXPECT_GT(rms, 0.02);  // the noise is there
  EXPECT_LT(clock_rms, 2.0);
}

TEST(SolveSpp, DefaultErrorBudgetIsMetreLevel) {
  // Reference: docs/reference_values.md section 8 (open-sky single-frequency
  // SPP, horizontal RMS about 1-3 m). The run is static and 5 min long, so
  // part of the error is a bias; 0.5 m is the floor the errors must reach.
  const SimData& d = Simulated(kDefaultStatic);
  const SppOptions opt;
  double h2 = 0.0, v2 = 0.0;
  int n = 0;
  for (size_t k = 0; k < d.epochs.size(); ++k) {
    const SppSolution s = SolveSpp(d.epochs[k], d.sim.nav, opt, nullptr);
    ASSERT_TRUE(s.valid) << k;
    const Eigen::Vector3d e = EnuError(s.r_ecef_m, d.sim.gnss.truth[k].r_antenna_ecef);
    h2 += e.head<2>().squaredNorm();
    v2 += e.z() * e.z();
    ++n;
  }
  const double h = std::sqrt(h2 / n), v = std::sqrt(v2 / n);
  std::printf("default errors: horizontal RMS %.3f m, vertical RMS %.3f m over %d epochs\n", h, v, n);
  EXPECT_GT(h, 0.5);
  EXPECT_LT(h, 3.0);
  EXPECT_LT(v, 6.0);
}

TEST(SolveSpp, AtmosphereModelsMatchTheEmulator) {
  // Only the modelled atmosphere (no residuals): UNB3m + Niell and Klobuchar
  // as the emulator applies them. The emulator's "true" Klobuchar uses the
  // smooth day term (sensors/gnss/models/ionosphere.h), a few cm from the ICD form.
  const SimData& d = Simulated(kAtmosphereStatic);
  double with2 = 0.0, without2 = 0.0;
  int n = 0;
  for (size_t k = 0; k < d.epochs.size(); ++k) {
    const auto& truth = d.sim.gnss.truth[k];
    const SppSolution a = SolveSpp(d.epochs[k], d.sim.nav, SppOptions{}, nullptr);
    const SppSolution b = SolveSpp(d.epochs[k], d.sim.nav, NoAtmosphere(), nullptr);
    ASSERT_TRUE(a.valid && b.valid) << k;
    with2 += (a.r_ecef_m - truth.r_antenna_ecef).squaredNorm();
    without2 += (b.r_ecef_m - truth.r_antenna_ecef).squaredNorm();
    ++n;
    for (const auto& g : a.sats) {
      const gnss::SatTruth* t = FindTruth(truth, g.sat);
      ASSERT_NE(t, nullptr);
      EXPECT_TRUE(g.used) << g.sat.ToString();
      EXPECT_NEAR(g.tropo_m, t->tropo_m, 1e-3) << g.sat.ToString();
      EXPECT_NEAR(g.iono_m, t->iono_m, 0.03 * t->iono_m + 0.02) << g.sat.ToString();
      EXPECT_GT(g.tropo_m, 2.0) << g.sat.ToString();  // 2.3 m zenith hydrostatic at least
      EXPECT_GT(g.iono_m, 0.5) << g.sat.ToString();
    }
  }
  const double with = std::sqrt(with2 / n), without = std::sqrt(without2 / n);
  std::printf("modelled atmosphere only: 3D RMS %.3f m with the models, %.3f m without\n", with, without);
  EXPECT_LT(with, 0.1);
  EXPECT_GT(without, 2.0);
}

TEST(SolveSpp, WeightsFollowTheElevationModel) {
  // A bias db on one satellite of exact data moves the weighted least-squares
  // solution by (H' W H)^-1 H' W e_i db, with W = diag(1 / (a^2 + b^2 / sin^2 el)).
  const SimData& d = Simulated(kExactStatic);
  SppOptions opt = NoAtmosphere();
  opt.sigma_a_m = 0.3;
  opt.sigma_b_m = 0.8;
  const SppSolution s0 = SolveSpp(d.epochs[0], d.sim.nav, opt, nullptr);
  ASSERT_TRUE(s0.valid);
  // the lowest satellite
  size_t low = 0;
  for (size_t i = 0; i < s0.sats.size(); ++i)
    if (s0.sats[i].azel.el_rad < s0.sats[low].azel.el_rad) low = i;
  const int n = static_cast<int>(s0.sats.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, 5);
  Eigen::VectorXd w(n), e = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const SatGeometry& g = s0.sats[i];
    H.row(i).head<3>() = -g.u_rx_to_sat.transpose();
    H(i, g.sat.sys == gnss::System::kGps ? 3 : 4) = 1.0;
    const double se = std::sin(g.azel.el_rad);
    w[i] = 1.0 / (opt.sigma_a_m * opt.sigma_a_m + opt.sigma_b_m * opt.sigma_b_m / (se * se));
  }
  const double db = 1.0;
  e[low] = db;
  const Eigen::VectorXd dx_w = (H.transpose() * w.asDiagonal() * H).ldlt().solve(H.transpose() * w.asDiagonal() * e);
  const Eigen::VectorXd dx_u = (H.transpose() * H).ldlt().solve(H.transpose() * e);
  ASSERT_GT((dx_w - dx_u).head<3>().norm(), 0.05);  // the weights make a difference here
  EpochMeasurements m = d.epochs[0];
  for (auto& sm : m.sats)
    if (sm.sat == s0.sats[low].sat) sm.pseudorange_m += db;
  const SppSolution s1 = SolveSpp(m, d.sim.nav, opt, nullptr);
  ASSERT_TRUE(s1.valid);
  EXPECT_EQ(s1.used, n);
  EXPECT_LT((s1.r_ecef_m - s0.r_ecef_m - dx_w.head<3>()).norm(), 1e-3);
  EXPECT_NEAR(s1.clock_m.at(gnss::System::kGps) - s0.clock_m.at(gnss::System::kGps), dx_w[3], 1e-3);
  EXPECT_NEAR(s1.clock_m.at(gnss::System::kGalileo) - s0.clock_m.at(gnss::System::kGalileo), dx_w[4], 1e-3);
  // the residual of the biased satellite: what the solution did not absorb
  const SatGeometry* g = FindGeo(s1, s0.sats[low].sat);
  EXPECT_NEAR(g->residual_m, db - H.row(static_cast<int>(low)).dot(dx_w), 1e-3);
}

TEST(SolveSpp, PseudorangeOutlierIsRejected) {
  const SimData& d = Simulated(kNoiseStatic);
  const SppOptions opt = NoAtmosphere();
  int tested = 0;
  for (size_t k = 0; k < d.epochs.size(); k += 5) {
    EpochMeasurements m = d.epochs[k];
    // a different GPS satellite each time
    std::vector<size_t> gps;
    for (size_t i = 0; i < m.sats.size(); ++i)
      if (m.sats[i].sat.sys == gnss::System::kGps) gps.push_back(i);
    ASSERT_GE(gps.size(), 5u);
    const size_t bad = gps[(k / 5) % gps.size()];
    m.sats[bad].pseudorange_m += 100.0;
    const SppSolution s = SolveSpp(m, d.sim.nav, opt, nullptr);
    ASSERT_TRUE(s.valid) << k;
    const SatGeometry* g = FindGeo(s, m.sats[bad].sat);
    ASSERT_NE(g, nullptr);
    EXPECT_FALSE(g->used) << k << " " << g->sat.ToString();
    EXPECT_EQ(s.used, static_cast<int>(m.sats.size()) - 1) << k;
    EXPECT_LT((s.r_ecef_m - d.sim.gnss.truth[k].r_antenna_ecef).norm(), 3.0) << k;
    // the answer is the one without that satellite
    EpochMeasurements without = m;
    without.sats.erase(without.sats.begin() + static_cast<long>(bad));
    const SppSolution w = SolveSpp(without, d.sim.nav, opt, nullptr);
    ASSERT_TRUE(w.valid);
    EXPECT_LT((w.r_ecef_m - s.r_ecef_m).norm(), 1e-3) << k;
    EXPECT_EQ(w.used, s.used);
    ++tested;
  }
  EXPECT_GE(tested, 10);
}

TEST(SolveSpp, FewerThanFourSatellitesIsInvalid) {
  const SimData& d = Simulated(kExactStatic);
  const SppOptions opt = NoAtmosphere();
  EpochMeasurements gps;
  gps.t_rx = d.epochs[0].t_rx;
  for (const auto& s : d.epochs[0].sats)
    if (s.sat.sys == gnss::System::kGps) gps.sats.push_back(s);
  ASSERT_GE(gps.sats.size(), 6u);
  EpochMeasurements m = gps;
  for (size_t n : {0, 1, 2, 3}) {
    m.sats.assign(gps.sats.begin(), gps.sats.begin() + static_cast<long>(n));
    const SppSolution s = SolveSpp(m, d.sim.nav, opt, nullptr);
    EXPECT_FALSE(s.valid) << n;
  }
  // four satellites of two systems: five unknowns
  m.sats.assign(gps.sats.begin(), gps.sats.begin() + 3);
  for (const auto& s : d.epochs[0].sats)
    if (s.sat.sys == gnss::System::kGalileo) {
      m.sats.push_back(s);
      break;
    }
  ASSERT_EQ(m.sats.size(), 4u);
  EXPECT_FALSE(SolveSpp(m, d.sim.nav, opt, nullptr).valid);
  // four GPS satellites are enough when the geometry is good: exact data, exact fix
  bool any = false;
  const size_t ns = gps.sats.size();
  for (size_t a = 0; a < ns; ++a)
    for (size_t b = a + 1; b < ns; ++b)
      for (size_t c = b + 1; c < ns; ++c)
        for (size_t e = c + 1; e < ns; ++e) {
          m.sats = {gps.sats[a], gps.sats[b], gps.sats[c], gps.sats[e]};
          const SppSolution s = SolveSpp(m, d.sim.nav, opt, nullptr);
          if (!s.valid) continue;
          any = true;
          EXPECT_LE(s.pdop, opt.max_pdop);
          EXPECT_EQ(s.used, 4);
          EXPECT_LT((s.r_ecef_m - d.sim.gnss.truth[0].r_antenna_ecef).norm(), 1e-3 * s.pdop);
        }
  EXPECT_TRUE(any);
}

TEST(SolveSpp, SatellitesWithoutEphemerisAreIgnored) {
  const SimData& d = Simulated(kExactStatic);
  EpochMeasurements m = d.epochs[0];
  SatMeasurement ghost = m.sats[0];
  ghost.sat.prn = 99;  // no such satellite in nav
  ghost.pseudorange_m += 1000.0;
  m.sats.push_back(ghost);
  const SppSolution s = SolveSpp(m, d.sim.nav, NoAtmosphere(), nullptr);
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(FindGeo(s, ghost.sat), nullptr);
  EXPECT_EQ(s.sats.size(), d.epochs[0].sats.size());
  EXPECT_LT((s.r_ecef_m - d.sim.gnss.truth[0].r_antenna_ecef).norm(), 1e-3);
}

TEST(SolveSpp, SingleSystemSolutions) {
  const SimData& d = Simulated(kNoiseStatic);
  const SppOptions opt = NoAtmosphere();
  for (const bool gps : {true, false}) {
    SystemsOptions sys;
    sys.gps = gps;
    sys.galileo = !gps;
    const gnss::System only = gps ? gnss::System::kGps : gnss::System::kGalileo;
    const auto epochs = SelectL1(d.sim.gnss.obs, sys);
    ASSERT_EQ(epochs.size(), d.epochs.size());
    double s2 = 0.0;
    for (size_t k = 0; k < epochs.size(); ++k) {
      for (const auto& s : epochs[k].sats) ASSERT_EQ(s.sat.sys, only);
      const SppSolution s = SolveSpp(epochs[k], d.sim.nav, opt, nullptr);
      ASSERT_TRUE(s.valid) << k;
      ASSERT_EQ(s.clock_m.size(), 1u);
      ASSERT_EQ(s.clock_m.count(only), 1u);
      EXPECT_NEAR(s.clock_m.at(only), kSpeedOfLight_mps * d.sim.gnss.truth[k].clock_bias_s, 8.0) << k;
      s2 += (s.r_ecef_m - d.sim.gnss.truth[k].r_antenna_ecef).squaredNorm();
    }
    const double rms = std::sqrt(s2 / epochs.size());
    std::printf("%s only: 3D RMS %.3f m\n", gps ? "GPS" : "Galileo", rms);
    EXPECT_LT(rms, 2.0) << (gps ? "GPS" : "Galileo");
  }
}

TEST(SolveSpp, SeedDoesNotChangeTheAnswer) {
  const SimData& d = Simulated(kNoiseStatic);
  const SppOptions opt = NoAtmosphere();
  for (size_t k = 0; k < d.epochs.size(); k += 7) {
    const Eigen::Vector3d& truth = d.sim.gnss.truth[k].r_antenna_ecef;
    const SppSolution cold = SolveSpp(d.epochs[k], d.sim.nav, opt, nullptr);
    ASSERT_TRUE(cold.valid);
    // the truth, a few km off, the previous epoch's answer, and a point on the
    // surface a quarter of the way round the Earth (the mask waits until the
    // iteration is near the solution)
    for (const Eigen::Vector3d& guess :
         {Eigen::Vector3d(truth), Eigen::Vector3d(truth + Eigen::Vector3d(3e3, -2e3, 1e3)),
          Eigen::Vector3d(d.sim.gnss.truth[k > 0 ? k - 1 : 0].r_antenna_ecef + Eigen::Vector3d(0.5, 0.5, -1.0)),
          Eigen::Vector3d(gnss::GeodeticToEcef(gnss::Geodetic{0.0, 0.0, 0.0}))}) {
      const SppSolution warm = SolveSpp(d.epochs[k], d.sim.nav, opt, &guess);
      ASSERT_TRUE(warm.valid) << k;
      EXPECT_LT((warm.r_ecef_m - cold.r_ecef_m).norm(), 1e-3) << k;
      for (const auto& [sys, clk] : cold.clock_m) EXPECT_NEAR(warm.clock_m.at(sys), clk, 1e-3) << k;
      EXPECT_EQ(warm.used, cold.used);
    }
  }
}

TEST(SolveSpp, ElevationMaskIsRespected) {
  const SimData& d = Simulated(kNoiseStatic);
  for (const double mask_deg : {10.0, 20.0, 30.0}) {
    SppOptions opt = NoAtmosphere();
    opt.elevation_mask_deg = mask_deg;
    const double mask = gnss::DegToRad(mask_deg);
    int below = 0, above = 0;
    for (size_t k = 0; k < d.epochs.size(); k += 10) {
      const SppSolution s = SolveSpp(d.epochs[k], d.sim.nav, opt, nullptr);
      if (!s.valid) continue;
      int used = 0;
      for (const auto& g : s.sats) {
        const gnss::SatTruth* t = FindTruth(d.sim.gnss.truth[k], g.sat);
        ASSERT_NE(t, nullptr);
        if (t->el_rad < mask) {
          EXPECT_FALSE(g.used) << mask_deg << " " << g.sat.ToString();
          ++below;
        } else {
          // well above the mask and no outlier: used
          if (t->el_rad > mask + 0.01) {
            EXPECT_TRUE(g.used) << mask_deg << " " << g.sat.ToString();
          }
          ++above;
        }
        used += g.used;
      }
      EXPECT_EQ(used, s.used);
    }
    if (mask_deg > 10.0) {
      EXPECT_GT(below, 0) << mask_deg;
    }
    EXPECT_GT(above, 0) << mask_deg;
  }
}

TEST(SolveSpp, SystemWithEverySatelliteBelowTheMask) {
  // The Galileo satellites are all below the mask: the GPS solution must not
  // suffer from the Galileo clock that nothing observes.
  const SimData& d = Simulated(kNoiseStatic);
  const auto& truth = d.sim.gnss.truth[0];
  EpochMeasurements m;
  m.t_rx = d.epochs[0].t_rx;
  double lowest_gal = 1e9;
  const SatMeasurement* low = nullptr;
  for (const auto& s : d.epochs[0].sats) {
    if (s.sat.sys == gnss::System::kGps) {
      m.sats.push_back(s);
    } else if (FindTruth(truth, s.sat)->el_rad < lowest_gal) {
      lowest_gal = FindTruth(truth, s.sat)->el_rad;
      low = &s;
    }
  }
  ASSERT_NE(low, nullptr);
  m.sats.push_back(*low);
  SppOptions opt = NoAtmosphere();
  opt.elevation_mask_deg = gnss::RadToDeg(lowest_gal) + 0.5;
  int gps_above = 0;
  for (const auto& s : m.sats)
    if (s.sat.sys == gnss::System::kGps && FindTruth(truth, s.sat)->el_rad > gnss::DegToRad(opt.elevation_mask_deg))
      ++gps_above;
  ASSERT_GE(gps_above, 5) << "mask " << opt.elevation_mask_deg;
  const SppSolution s = SolveSpp(m, d.sim.nav, opt, nullptr);
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.used, gps_above);
  EXPECT_FALSE(FindGeo(s, low->sat)->used);
  EXPECT_LT((s.r_ecef_m - truth.r_antenna_ecef).norm(), 3.0);
  EXPECT_GT(s.pdop, 1.0);
  // only observed clocks are reported, so the reception time is GPS's
  EXPECT_EQ(s.clock_m.count(gnss::System::kGalileo), 0u);
  ASSERT_EQ(s.clock_m.count(gnss::System::kGps), 1u);
  EXPECT_NEAR(s.ReceptionTime() - truth.t_rx_true, 0.0, 2e-8);
}

// ---------------------------------------------------------------------------
// SolveVelocity

TEST(SolveVelocity, NoiseOnlyDriveWithinCentimetresPerSecond) {
  const SimData& d = Simulated(kNoiseDrive);
  const sim::PathTrajectory path(d.sim.scenario.path);
  const sim::AntennaOnPath antenna(&path, d.sim.frame, d.sim.scenario.start, d.sim.scenario.vehicle.r_rv_inv);
  const SppOptions opt = NoAtmosphere();
  double v2 = 0.0, d2 = 0.0, speed_sum = 0.0;
  int n = 0;
  for (size_t k = 0; k < d.epochs.size(); ++k) {
    const auto& truth = d.sim.gnss.truth[k];
    SppSolution s = SolveSpp(d.epochs[k], d.sim.nav, opt, nullptr);
    ASSERT_TRUE(s.valid) << k;
    SolveVelocity(d.epochs[k], opt, &s);
    ASSERT_TRUE(s.valid_velocity) << k;
    const Eigen::Vector3d v_true = antenna.VelocityEcef(truth.t_rx_true);
    const double ev = (s.v_ecef_mps - v_true).norm();
    const double ed = s.clock_drift_mps - kSpeedOfLight_mps * truth.clock_drift;
    EXPECT_LT(ev, 0.2) << k;
    EXPECT_LT(std::abs(ed), 0.2) << k;
    v2 += ev * ev;
    d2 += ed * ed;
    speed_sum += v_true.norm();
    ++n;
  }
  const double v_rms = std::sqrt(v2 / n), d_rms = std::sqrt(d2 / n);
  std::printf("Doppler: velocity RMS %.4f m/s, drift RMS %.4f m/s, mean speed %.2f m/s, %d epochs\n", v_rms, d_rms,
              speed_sum / n, n);
  EXPECT_GT(speed_sum / n, 0.7);  // the vehicle really drives
  EXPECT_LT(v_rms, 0.05);
  EXPECT_LT(d_rms, 0.05);
}

TEST(SolveVelocity, ExactDataGivesExactVelocity) {
  // static, exact: the velocity is zero and the drift is the clock's
  const SimData& d = Simulated(kExactStatic);
  const SppOptions opt = NoAtmosphere();
  for (size_t k = 0; k < d.epochs.size(); ++k) {
    SppSolution s = SolveSpp(d.epochs[k], d.sim.nav, opt, nullptr);
    ASSERT_TRUE(s.valid);
    SolveVelocity(d.epochs[k], opt, &s);
    ASSERT_TRUE(s.valid_velocity);
    EXPECT_LT(s.v_ecef_mps.norm(), 1e-3) << k;
    EXPECT_NEAR(s.clock_drift_mps, kSpeedOfLight_mps * d.sim.gnss.truth[k].clock_drift, 1e-3) << k;
  }
}

TEST(SolveVelocity, DopplerOutlierIsRejected) {
  const SimData& d = Simulated(kNoiseDrive);
  const sim::PathTrajectory path(d.sim.scenario.path);
  const sim::AntennaOnPath antenna(&path, d.sim.frame, d.sim.scenario.start, d.sim.scenario.vehicle.r_rv_inv);
  const SppOptions opt = NoAtmosphere();
  for (size_t k = 10; k < d.epochs.size(); k += 10) {
    EpochMeasurements m = d.epochs[k];
    m.sats[k % m.sats.size()].doppler_hz += 20.0;  // 3.8 m/s of range rate
    SppSolution s = SolveSpp(m, d.sim.nav, opt, nullptr);
    ASSERT_TRUE(s.valid);
    SolveVelocity(m, opt, &s);
    ASSERT_TRUE(s.valid_velocity);
    EXPECT_LT((s.v_ecef_mps - antenna.VelocityEcef(d.sim.gnss.truth[k].t_rx_true)).norm(), 0.2) << k;
  }
}

TEST(SolveVelocity, NeedsAValidPositionAndFourDopplers) {
  const SimData& d = Simulated(kExactStatic);
  const SppOptions opt = NoAtmosphere();
  SppSolution invalid;
  SolveVelocity(d.epochs[0], opt, &invalid);
  EXPECT_FALSE(invalid.valid_velocity);

  EpochMeasurements m = d.epochs[0];
  ASSERT_GE(m.sats.size(), 8u);
  for (size_t i = 3; i < m.sats.size(); ++i) m.sats[i].doppler_hz = gnss::kNaN;  // three Dopplers left
  SppSolution s = SolveSpp(m, d.sim.nav, opt, nullptr);
  ASSERT_TRUE(s.valid);
  s.valid_velocity = true;
  SolveVelocity(m, opt, &s);
  EXPECT_FALSE(s.valid_velocity);
  m.sats[3].doppler_hz = d.epochs[0].sats[3].doppler_hz;  // four
  SolveVelocity(m, opt, &s);
  EXPECT_TRUE(s.valid_velocity);
  EXPECT_LT(s.v_ecef_mps.norm(), 1e-2);
}

TEST(SolveVelocityAt, WithoutAFixFromAPositionThirtyMetresOff) {
  // the emulator's true antenna velocity against the Doppler velocity solved at a position
  // 30 m from the truth, with no pseudorange solution: within the noise of the fixed case
  // (the position error turns the lines of sight by 1.5 microradians, which projects the
  // satellites' 3.9 km/s onto the range rates as about 6 mm/s)
  const SimData& d = Simulated(kNoiseDrive);
  const sim::PathTrajectory path(d.sim.scenario.path);
  const sim::AntennaOnPath antenna(&path, d.sim.frame, d.sim.scenario.start, d.sim.scenario.vehicle.r_rv_inv);
  const SppOptions opt = NoAtmosphere();
  double v2 = 0.0;
  int n = 0;
  for (size_t k = 0; k < d.epochs.size(); ++k) {
    const auto& truth = d.sim.gnss.truth[k];
    SppSolution s;
    SolveVelocityAt(d.epochs[k], d.sim.nav, opt, truth.r_antenna_ecef + Eigen::Vector3d(20.0, -15.0, 15.0), &s);
    ASSERT_TRUE(s.valid_velocity) << k;
    EXPECT_FALSE(s.valid);
    const double ev = (s.v_ecef_mps - antenna.VelocityEcef(truth.t_rx_true)).norm();
    EXPECT_LT(ev, 0.2) << k;
    EXPECT_NEAR(s.clock_drift_mps, kSpeedOfLight_mps * truth.clock_drift, 0.2) << k;
    EXPECT_GE(s.velocity_used, 4);
    v2 += ev * ev;
    ++n;
  }
  const double v_rms = std::sqrt(v2 / n);
  std::printf("Doppler velocity 30 m off the truth, no fix: RMS %.4f m/s over %d epochs\n", v_rms, n);
  EXPECT_LT(v_rms, 0.05);
}

TEST(SolveVelocity, LowCn0DopplersWeighLess) {
  // a 1.5 m/s Doppler error on one satellite: reported at 20 dB-Hz it moves the velocity
  // less than at 45 dB-Hz (the SIGMA-epsilon weight: 10x the sigma at 20 below the reference)
  const SimData& d = Simulated(kExactStatic);
  SppOptions opt = NoAtmosphere();
  opt.outlier_probability = 0.999999;
  EpochMeasurements m = d.epochs[0];
  for (auto& sat : m.sats) sat.cn0_dbhz = 45.0;
  m.sats[1].doppler_hz += 1.5 / m.sats[1].wavelength_m;
  SppSolution s = SolveSpp(m, d.sim.nav, opt, nullptr);
  ASSERT_TRUE(s.valid);
  opt.outlier_probability = 1.0 - 1e-12;  // keep the bad Doppler in: compare the weights, not the test
  SolveVelocity(m, opt, &s);
  ASSERT_TRUE(s.valid_velocity);
  const double err_strong = s.v_ecef_mps.norm();
  m.sats[1].cn0_dbhz = 20.0;
  SolveVelocity(m, opt, &s);
  ASSERT_TRUE(s.valid_velocity);
  const double err_weak = s.v_ecef_mps.norm();
  std::printf("velocity error from a 1.5 m/s Doppler error: %.3f m/s at 45 dB-Hz, %.3f m/s at 20 dB-Hz\n", err_strong,
              err_weak);
  EXPECT_GT(err_strong, 0.05);
  EXPECT_LT(err_weak, 0.2 * err_strong);
}

TEST(SolveVelocity, CofactorIsTheCovarianceOfTheSolutionUnderItsNoiseModel) {
  // A second derivation of velocity_cofactor_ecef, by Monte Carlo: on an exact static epoch,
  // Dopplers with independent Gaussian errors of sigma_0 f / sin(el) m/s (f the C/N0 factor of
  // the weights) give solutions whose sample covariance is sigma_0^2 times the cofactor
  // (2000 draws: a variance's sampling error is sqrt(2 / 2000) = 3 %).
  const SimData& d = Simulated(kExactStatic);
  SppOptions opt = NoAtmosphere();
  opt.outlier_probability = 1.0 - 1e-12;  // no draw is rejected
  EpochMeasurements m0 = d.epochs[0];
  for (size_t i = 0; i < m0.sats.size(); ++i) m0.sats[i].cn0_dbhz = i % 2 ? 45.0 : 30.0;  // f = 1 and 3.16
  SppSolution s0 = SolveSpp(m0, d.sim.nav, opt, nullptr);
  ASSERT_TRUE(s0.valid);
  SolveVelocity(m0, opt, &s0);
  ASSERT_TRUE(s0.valid_velocity);
  const Eigen::Matrix3d cofactor = s0.velocity_cofactor_ecef;
  const double sigma0_mps = 0.05;
  Rng rng(42);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    EpochMeasurements m = m0;
    for (auto& sat : m.sats) {
      const SatGeometry* g = FindGeo(s0, sat.sat);
      if (!g) continue;
      const double f = std::max(1.0, std::pow(10.0, (opt.cn0_ref_dbhz - sat.cn0_dbhz) / 20.0));
      const double sigma_mps = sigma0_mps * f / std::max(std::sin(g->azel.el_rad), 0.05);
      sat.doppler_hz += rng.Normal(0.0, sigma_mps) / sat.wavelength_m;
    }
    SppSolution s = s0;
    SolveVelocity(m, opt, &s);
    ASSERT_TRUE(s.valid_velocity);
    mean += s.v_ecef_mps;
    S += s.v_ecef_mps * s.v_ecef_mps.transpose();
  }
  mean /= n;
  const Eigen::Matrix3d cov = (S - n * mean * mean.transpose()) / (n - 1);
  const Eigen::Matrix3d expected = sigma0_mps * sigma0_mps * cofactor;
  std::printf("velocity covariance diagonal: sample %.3e %.3e %.3e, sigma_0^2 cofactor %.3e %.3e %.3e (m^2/s^2)\n",
              cov(0, 0), cov(1, 1), cov(2, 2), expected(0, 0), expected(1, 1), expected(2, 2));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cov(i, i) / expected(i, i), 1.0, 0.12) << i;
    for (int j = 0; j < i; ++j)  // the correlations too
      EXPECT_NEAR(cov(i, j) / std::sqrt(cov(i, i) * cov(j, j)),
                  expected(i, j) / std::sqrt(expected(i, i) * expected(j, j)), 0.08)
          << i << j;
  }
  // four satellites: a poorer geometry, a larger cofactor
  EpochMeasurements m4 = m0;
  for (size_t i = 4; i < m4.sats.size(); ++i) m4.sats[i].doppler_hz = gnss::kNaN;
  SppSolution s4 = s0;
  SolveVelocity(m4, opt, &s4);
  ASSERT_TRUE(s4.valid_velocity);
  EXPECT_GT(s4.velocity_cofactor_ecef.trace(), 2.0 * cofactor.trace());
}

}  // namespace
}  // namespace gvo::est
