#include "estimator/tdcp/measurements.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::est::tdcp {
namespace {

using Eigen::Vector3d;

// A GPS-like circular orbit, its clock drifting (af1) so that the clock change counts.
gnss::KeplerEphemeris Orbit(gnss::System sys, int prn, double omega0, double m0, const gnss::GpsTime& toe) {
  gnss::KeplerEphemeris e;
  e.sat = {sys, prn};
  e.toc = e.toe = toe;
  e.sqrt_a = 5153.7;
  e.i0_rad = 0.96;
  e.omega0_rad = omega0;
  e.m0_rad = m0;
  e.af0_s = 1e-4 * prn;
  e.af1_sps = 1e-11 * prn;
  return e;
}

// A static receiver: the phase of each satellite from the range computed by hand, the
// satellite clock and a receiver clock that drifts by 1 us/s, plus an integer ambiguity.
struct StaticScene {
  gnss::GpsTime t_a{2100, 345600.0}, t_b = t_a + 1.0;
  Vector3d r = gnss::GeodeticToEcef({0.6, 2.4, 80.0});
  double rx_clock_a = 1e-3, rx_clock_b = 1e-3 + 1e-6;
  std::vector<gnss::KeplerEphemeris> ephs;
  EpochData a, b;

  explicit StaticScene(int n) {
    ephs.reserve(n);
    for (int k = 0; k < n; ++k)
      ephs.push_back(Orbit(k < n - 1 ? gnss::System::kGps : gnss::System::kBeidou, 3 + k, 2.0 + 0.4 * k, -0.3 + 0.5 * k,
                           t_a));
    a = Epoch(t_a, rx_clock_a);
    b = Epoch(t_b, rx_clock_b);
  }
  EpochData Epoch(const gnss::GpsTime& t, double rx_clock_s) const {
    EpochData d;
    d.t_rx = t;
    for (const auto& e : ephs) {
      const gnss::SatState s = gnss::EvaluateEphemeris(e, t);
      PhaseSat p;
      p.sat = e.sat;
      p.lambda_m = gnss::kLambdaL1_m;
      p.phase_cyc = ((s.r_ecef_m - r).norm() + gnss::kSpeedOfLight_mps * (rx_clock_s - s.clock_s)) / p.lambda_m + 1000.0;
      p.cn0_dbhz = 45.0;
      p.eph = &e;
      p.t_tx = t;
      p.at_tx = s;
      d.sats.push_back(p);
    }
    return d;
  }
};

PhaseModel NoAtmosphere() {
  PhaseModel m;
  m.light_time = false;  // the satellites at the time tags, as the scene's phases
  m.troposphere = m.ionosphere = false;
  m.elevation_mask_rad = -2.0;  // every satellite
  return m;
}

TEST(TdcpMeasurements, StaticReceiverLeavesTheReceiverClockChange) {
  const StaticScene sc(5);
  const gnss::KlobucharParams no_iono;
  const ObservableBuilder builder(sc.t_a, sc.t_b, sc.r, sc.r, NoAtmosphere(), no_iono);
  for (size_t k = 0; k < sc.b.sats.size(); ++k) {
    Observable o;
    ASSERT_TRUE(builder.Form(sc.a.sats[k], sc.b.sats[k], &o));
    // the geometry by hand: the range change of the two satellite positions
    const gnss::SatState sa = gnss::EvaluateEphemeris(sc.ephs[k], sc.t_a), sb = gnss::EvaluateEphemeris(sc.ephs[k], sc.t_b);
    const double range_change = (sb.r_ecef_m - sc.r).norm() - (sa.r_ecef_m - sc.r).norm();
    EXPECT_GT(std::fabs(range_change), 10.0);  // a real motion, not a trivial zero
    const double clock_change_m = gnss::kSpeedOfLight_mps * (sc.rx_clock_b - sc.rx_clock_a);
    EXPECT_NEAR(o.sd_m, range_change + clock_change_m, 1e-6);
    EXPECT_NEAR(GeometryFreeResidual(o, sc.r, sc.r), clock_change_m, 1e-6);
    EXPECT_NEAR((o.s_b - sb.r_ecef_m).norm(), 0.0, 1e-9);
  }
}

TEST(TdcpMeasurements, BetweenSatellitesCancelsTheReceiverClock) {
  const StaticScene sc(4);
  const gnss::KlobucharParams no_iono;
  const ObservableBuilder builder(sc.t_a, sc.t_b, sc.r, sc.r, NoAtmosphere(), no_iono);
  Observable k, ref;
  ASSERT_TRUE(builder.Form(sc.a.sats[0], sc.b.sats[0], &k));
  ASSERT_TRUE(builder.Form(sc.a.sats[1], sc.b.sats[1], &ref));
  const double geometry = (k.sd_m - GeometryFreeResidual(k, sc.r, sc.r)) - (ref.sd_m - GeometryFreeResidual(ref, sc.r, sc.r));
  EXPECT_NEAR(BetweenSatellites(k, ref) - geometry, 0.0, 1e-6);
}

TEST(TdcpMeasurements, StaleEphemerisAndTheMaskRefuse) {
  StaticScene sc(2);
  const gnss::KlobucharParams no_iono;
  PhaseModel high = NoAtmosphere();
  high.elevation_mask_rad = 1.6;  // above the zenith: nothing passes
  Observable o;
  EXPECT_FALSE(ObservableBuilder(sc.t_a, sc.t_b, sc.r, sc.r, high, no_iono).Form(sc.a.sats[0], sc.b.sats[0], &o));
  sc.ephs[0].toe = sc.t_b - (4 * 3600.0 + 1.0);
  EXPECT_FALSE(ObservableBuilder(sc.t_a, sc.t_b, sc.r, sc.r, NoAtmosphere(), no_iono).Form(sc.a.sats[0], sc.b.sats[0], &o));
}

TEST(TdcpMeasurements, TheReferenceIsTheHighestAtBTheFirstOfEquals) {
  std::vector<Observable> obs(6);
  const double el_b[] = {0.3, 0.9, 0.9, 0.5, 1.2, 0.2};
  const gnss::System sys[] = {gnss::System::kGps,     gnss::System::kGps,    gnss::System::kGps,
                              gnss::System::kGps,     gnss::System::kBeidou, gnss::System::kBeidou};
  for (size_t i = 0; i < obs.size(); ++i) {
    obs[i].sat = {sys[i], static_cast<int>(10 - i)};
    obs[i].el_b_rad = el_b[i];
    obs[i].el_a_rad = 1.5 - el_b[i];  // a's elevations would choose otherwise
  }
  const auto groups = GroupBySystem(obs);
  ASSERT_EQ(groups.size(), 2u);
  const SystemGroup& gps = groups.at(gnss::System::kGps);
  ASSERT_EQ(gps.list.size(), 4u);
  EXPECT_EQ(gps.list[gps.reference], &obs[1]);
  const SystemGroup& bds = groups.at(gnss::System::kBeidou);
  EXPECT_EQ(bds.list[bds.reference], &obs[4]);
}

TEST(TdcpMeasurements, PhaseSigmaFollowsCn0AndElevation) {
  PhaseSat pa, pb;
  pa.cn0_dbhz = 45.0;
  pb.cn0_dbhz = 20.0;  // the weaker counts: 20 dB below the reference, ten times the sigma
  Observable o;
  o.a = &pa;
  o.b = &pb;
  o.el_a_rad = o.el_b_rad = M_PI / 2;
  PhaseWeighting w;
  w.tdcp_sigma_m = 0.03;
  w.cn0_ref_dbhz = 40.0;
  EXPECT_NEAR(PhaseSigma(w, o), 0.3 / std::sqrt(2.0), 1e-15);
  pb.cn0_dbhz = 50.0;  // above the reference: the floor
  EXPECT_NEAR(PhaseSigma(w, o), 0.03 / std::sqrt(2.0), 1e-15);
  w.elevation_weighting = true;
  o.el_a_rad = M_PI / 6;  // sin = 1/2: sqrt((1 + 4) / 2)
  EXPECT_NEAR(PhaseSigma(w, o), 0.03 / std::sqrt(2.0) * std::sqrt(2.5), 1e-15);
}

}  // namespace
}  // namespace gvo::est::tdcp
