// Stage "propagation" (sensors/gnss/emulator/propagation.h): the troposphere and ionosphere
// truths against the models they are built from (and their rates against differences), which
// lines of sight are received and how (NLOS), the NLOS path in the observations and its
// switches, and the wind-up's preconditions.
#include "sensors/gnss/emulator/propagation.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/emulator/atmosphere_truth.h"
#include "sensors/gnss/emulator/channels.h"
#include "sensors/gnss/models/ionosphere.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/models/troposphere.h"
#include "tests/sensors/gnss/emulator/fixture.h"

namespace gvo::gnss {
namespace {

using PropagationTest = EmulatorTest;

// A receiver at the campus at t, for the stage's functions.
emulator::ReceiverEpoch CampusEpoch(const GpsTime& t0, const GpsTime& t) {
  const MovingAntenna ant(t0, 0.0);
  emulator::ReceiverEpoch ep;
  ep.T = ep.t = t;
  ep.t_rel = t - t0;
  ep.r_rx = ant.PositionEcef(t);
  ep.geo = EcefToGeodetic(ep.r_rx);
  ep.local = LocalFrame(ep.geo);
  return ep;
}

// The legacy truth is the estimator's model (UNB3m + Niell, troposphere.h) plus the wet
// residual: with the residual at zero, the same slant delay, x the scale; the rate is the
// model's change along the elevation's motion.
TEST_F(PropagationTest, LegacyTroposphereIsTheEstimatorsModelAndItsRate) {
  EmulatorOptions o;
  o.tropo_wet_residual_sigma_m = 0.0;
  const emulator::ReceiverStreams rx(o, nav_);
  const emulator::ReceiverEpoch ep = CampusEpoch(t0_, t0_ + 50.0);
  const emulator::SiteTroposphere site = emulator::TroposphereAtSite(o, rx.atmosphere, ep.geo, ep.t);
  const double doy = FractionalDayOfYear(ep.t);
  EXPECT_EQ(site.doy, doy);
  emulator::LineOfSight los;
  los.el_dot = 2e-4;  // rad/s
  for (double el_deg : {7.0, 15.0, 40.0, 85.0}) {
    const double el = DegToRad(el_deg);
    auto model = [&](double e) { return SlantTroposphereDelay(e, ep.geo.lat_rad, ep.geo.h_m, doy); };
    const emulator::PathTerm tropo = emulator::Troposphere(o, rx.atmosphere, site, ep, el, los);
    EXPECT_NEAR(tropo.m, model(el), 1e-9) << el_deg;
    const double rate = (model(el + 1e-4) - model(el - 1e-4)) / 2e-4 * los.el_dot;
    EXPECT_NEAR(tropo.rate_mps, rate, 1e-3 * std::fabs(rate)) << el_deg;
    o.troposphere.scale = 2.0;
    EXPECT_NEAR(emulator::Troposphere(o, rx.atmosphere, site, ep, el, los).m, 2.0 * model(el), 1e-9);
    o.troposphere.scale = 1.0;
  }
}

// The legacy ionosphere is Klobuchar (the smooth day term) x (1 + the residuals): with the
// residual fractions at zero, c x the Klobuchar delay; off, nothing.
TEST_F(PropagationTest, LegacyIonosphereIsKlobucharTimesOnePlusTheResiduals) {
  EmulatorOptions o;
  o.iono_residual_fraction = o.iono_residual_sat_fraction = 0.0;
  ASSERT_TRUE(nav_.gps_iono.valid);
  const emulator::ReceiverStreams rx(o, nav_);
  const auto channels = emulator::MakeChannels(o, nav_);
  const emulator::PropagationState& st = channels.begin()->second.propagation;
  const emulator::ReceiverEpoch ep = CampusEpoch(t0_, t0_ + 50.0);
  const emulator::LineOfSight los;
  const AzEl azel{DegToRad(120.0), DegToRad(35.0)};
  const double k0 = KlobucharDelay(nav_.gps_iono, ep.geo, azel, ep.t.tow_s(), true).delay_s;
  const emulator::PathTerm iono = emulator::Ionosphere(o, rx.atmosphere, st, ep, azel, los);
  EXPECT_NEAR(iono.m, kSpeedOfLight_mps * k0, 1e-9);
  EXPECT_GT(iono.m, 0.5);
  o.ionosphere.enabled = false;
  const emulator::PathTerm off = emulator::Ionosphere(o, rx.atmosphere, st, ep, azel, los);
  EXPECT_EQ(off.m, 0.0);
  EXPECT_EQ(off.rate_mps, 0.0);
}

// A scene that blocks every line of sight and reflects each with a fixed excess path.
class BlockEverything : public SkyOcclusion {
 public:
  bool IsBlocked(const GpsTime&, const Eigen::Vector3d&, const Eigen::Vector3d&) const override { return true; }
  bool NlosReflection(const GpsTime& t, const Eigen::Vector3d&, const Eigen::Vector3d&,
                      double* excess_path_m) const override {
    *excess_path_m = 12.5 + 0.3 * (t - t0_);  // growing by 0.3 m/s
    return true;
  }
  GpsTime t0_;
};

TEST_F(PropagationTest, ReceivedDirectlyOnAReflectionOrNotAtAll) {
  const emulator::ReceiverEpoch ep = CampusEpoch(t0_, t0_ + 20.0);
  BlockEverything scene;
  scene.t0_ = t0_;
  const Eigen::Vector3d u = Eigen::Vector3d::UnitZ();
  NlosOptions nlos;
  bool is_nlos = true;
  double excess = 0.0;
  EXPECT_TRUE(emulator::Received(nlos, nullptr, ep, u, &is_nlos, &excess));  // no scene: direct
  EXPECT_FALSE(is_nlos);
  EXPECT_FALSE(emulator::Received(nlos, &scene, ep, u, &is_nlos, &excess));  // blocked, NLOS off
  nlos.enabled = true;
  EXPECT_TRUE(emulator::Received(nlos, &scene, ep, u, &is_nlos, &excess));
  EXPECT_TRUE(is_nlos);
  EXPECT_DOUBLE_EQ(excess, 12.5 + 0.3 * 20.0);
  // the NLOS path and its rate, by the difference over kRateStep_s; none for a direct signal
  const emulator::PathTerm path = emulator::NlosPath(true, excess, &scene, ep, emulator::LineOfSight{});
  EXPECT_EQ(path.m, excess);
  EXPECT_NEAR(path.rate_mps, 0.3, 1e-9);
  const emulator::PathTerm direct = emulator::NlosPath(false, excess, &scene, ep, emulator::LineOfSight{});
  EXPECT_EQ(direct.m, 0.0);
  EXPECT_EQ(direct.rate_mps, 0.0);
}

// The wind-up needs the option and the antenna's attitude; without either it is zero and the
// continued state is left alone.
TEST_F(PropagationTest, WindupNeedsTheOptionAndTheAttitude) {
  EmulatorOptions o;
  emulator::ReceiverEpoch ep = CampusEpoch(t0_, t0_ + 20.0);
  const RangeSolution rs = SolveRange(nav_.ephemerides.front(), ep.r_rx, ep.t);
  const emulator::LineOfSight los = emulator::LineOfSightRates(rs, ep.v_rx, ep.local, 0.5);
  emulator::PropagationState st;
  st.windup_cyc = 3.0;
  ep.have_attitude = true;
  emulator::Windup w = emulator::PhaseWindup(o, ep, rs, los, &st);  // option off
  EXPECT_EQ(w.cyc, 0.0);
  o.phase_windup = true;
  ep.have_attitude = false;
  w = emulator::PhaseWindup(o, ep, rs, los, &st);  // no attitude
  EXPECT_EQ(w.cyc, 0.0);
  EXPECT_EQ(st.windup_cyc, 3.0);
  ep.have_attitude = true;
  w = emulator::PhaseWindup(o, ep, rs, los, &st);
  EXPECT_EQ(st.windup_cyc, w.cyc);
  EXPECT_LT(std::fabs(w.cyc - 3.0), 0.5) << "continued from the previous epoch's cycles";
  EXPECT_LT(std::fabs(w.rate_cps), 1e-3) << "a still antenna: only the satellite moves";
}

// The independent truth is what the emulator applies: its troposphere is
// Saastamoinen + GMF of the standard-atmosphere site, its ionosphere the TEC
// field drawn from the tec_waves stream (atmosphere_truth.h, tested against
// published values there), and neither is the estimator's model.
TEST_F(PropagationTest, IndependentAtmosphereTruthIsApplied) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.troposphere.enabled = true;
  o.ionosphere.enabled = true;
  o.tropo_wet_residual_sigma_m = 0.0;
  o.tropo_truth = TropoTruth::kSaastamoinenGmf;
  o.iono_truth = IonoTruth::kTecField;
  const EmulatorOutput out = Run(o, 20.0);
  Rng tec_rng(o.seeds.Seed("tec_waves"));
  const TecField tec(o.tec_field, &tec_rng);
  double max_model_diff = 0.0;
  int n = 0;
  for (const EpochTruth& e : out.truth) {
    const Geodetic geo = EcefToGeodetic(e.r_antenna_ecef);
    const ZenithDelays z = SaastamoinenZenithDelays(StandardAtmosphere(geo.h_m, o.tropo_relative_humidity), geo.lat_rad, geo.h_m);
    for (const SatTruth& st : e.sats) {
      const MappingFactors m =
          GlobalMappingFunction(st.el_rad, geo.lat_rad, geo.lon_rad, geo.h_m, 44244.0 + e.t_rx_true.SecondsSinceEpoch() / 86400.0);
      EXPECT_NEAR(st.tropo_m, z.hydrostatic_m * m.hydrostatic + z.wet_m * m.wet, 1e-9);
      EXPECT_NEAR(st.iono_m, tec.SlantDelayL1M(geo, {st.az_rad, st.el_rad}, e.t_rx_true.SecondsSinceEpoch()), 1e-9);
      max_model_diff = std::max(max_model_diff, std::fabs(st.tropo_m - SlantTroposphereDelay(st.el_rad, geo.lat_rad, geo.h_m,
                                                                                          FractionalDayOfYear(e.t_rx_true))));
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_GT(max_model_diff, 0.01);  // the truth is not UNB3m + Niell
}

// An east-west street: a building blocks every satellite in the eastern half
// of the sky, and a wall west of the receiver, its face normal pointing east,
// at distance 20 m + the distance driven (the antenna drives east, away from
// it), reflects each of them with excess path 2 d (u . n), n = east.
class WestWallEastBlock : public SkyOcclusion {
 public:
  // blocked from t_block to t_clear; the reflecting wall stands 15 m further from t_far on
  WestWallEastBlock(const LocalFrame& frame, const Eigen::Vector3d& r0, const GpsTime& t_block,
                    double clear_after_s = 1e9, double far_after_s = 1e9)
      : frame_(frame), r0_(r0), t_block_(t_block), clear_after_s_(clear_after_s), far_after_s_(far_after_s) {}
  bool IsBlocked(const GpsTime& t, const Eigen::Vector3d&, const Eigen::Vector3d& u_ecef) const override {
    return t - t_block_ >= 0.0 && t - t_block_ < clear_after_s_ && (frame_.C_ge() * u_ecef).x() > 0.0;
  }
  bool NlosReflection(const GpsTime& t, const Eigen::Vector3d& r_ecef, const Eigen::Vector3d& u_ecef,
                      double* excess_path_m) const override {
    const double un = (frame_.C_ge() * u_ecef).x();
    if (un <= 0.0) return false;
    *excess_path_m = 2.0 * (Distance(r_ecef) + (t - t_block_ >= far_after_s_ ? 15.0 : 0.0)) * un;
    return true;
  }
  double Distance(const Eigen::Vector3d& r_ecef) const { return 20.0 + (frame_.C_ge() * (r_ecef - r0_)).x(); }

 private:
  LocalFrame frame_;
  Eigen::Vector3d r0_;
  GpsTime t_block_;
  double clear_after_s_, far_after_s_;
};

// NLOS reception (an exact receiver): off, the blocked eastern satellites are
// not tracked; on, they are, and their code and phase both exceed the direct
// geometry by exactly the reflected path's excess 2 d (u . n), computed here
// from the test's own geometry; the Doppler carries its rate (the mean of two
// Dopplers matches the 1 s phase difference, which the excess path changes
// by some 2 u_e x 1 m/s); C/N0 is lower by the reflection loss.
TEST_F(PropagationTest, NlosSatellitesCarryTheReflectedPathInCodePhaseAndDoppler) {
  EmulatorOptions o;
  o.DisableAllErrors();
  const MovingAntenna ant(t0_, 1.0);
  const WestWallEastBlock scene(ant.frame(), ant.PositionEcef(t0_), t0_ - 1.0);
  const EmulatorOutput open = Run(o, 20.0);
  const EmulatorOutput off = Run(o, 20.0, &scene);
  o.nlos.enabled = true;
  o.nlos.reflection_loss_db = 9.0;
  const EmulatorOutput on = Run(o, 20.0, &scene);
  ASSERT_EQ(on.obs.epochs.size(), open.obs.epochs.size());
  int n_nlos = 0;
  double worst_code = 0, worst_phase = 0, worst_rate = 0, largest_rate_hz = 0;
  for (size_t k = 0; k < on.obs.epochs.size(); ++k) {
    const auto& ep = on.obs.epochs[k];
    EXPECT_EQ(ep.sats.size(), open.obs.epochs[k].sats.size()) << "every blocked satellite is seen by reflection";
    size_t n_los = 0;
    for (const auto& st : off.truth[k].sats) n_los += std::sin(st.az_rad) < 0.0 ? 1 : 0;
    EXPECT_EQ(off.truth[k].sats.size(), n_los) << "off: only the western satellites";
    const Eigen::Vector3d r = ant.PositionEcef(ep.t);
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const SatTruth& st = on.truth[k].sats[i];
      const RangeSolution rs = SolveRange(*nav_.Find(ep.sats[i].sat, ep.t), r, ep.t);
      const double u_e = (ant.frame().C_ge() * rs.u_rx_to_sat).x();
      EXPECT_EQ(st.nlos, u_e > 0.0);
      const double excess = u_e > 0.0 ? 2.0 * scene.Distance(r) * u_e : 0.0;
      const double geometry = rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s;
      worst_code = std::max(worst_code, std::fabs(L1(ep.sats[i]).pseudorange_m - geometry - excess));
      worst_phase = std::max(worst_phase, std::fabs((L1(ep.sats[i]).phase_cyc - st.ambiguity_cyc) * kLambdaL1_m -
                                                    geometry - excess));
      // C/N0 against the same satellite in the open sky
      for (const auto& so : open.obs.epochs[k].sats)
        if (so.sat == ep.sats[i].sat) {
          EXPECT_NEAR(L1(so).cn0_dbhz - L1(ep.sats[i]).cn0_dbhz, st.nlos ? 9.0 : 0.0, 1e-9);
        }
      EXPECT_EQ(L1(ep.sats[i]).phase_lli != 0, k == 0) << "an NLOS path held is tracked without a break";
      if (!st.nlos) continue;
      ++n_nlos;
      if (k == 0) continue;
      for (const auto& sa : on.obs.epochs[k - 1].sats)
        if (sa.sat == ep.sats[i].sat) {
          const double dphi = L1(ep.sats[i]).phase_cyc - L1(sa).phase_cyc;
          worst_rate = std::max(worst_rate, std::fabs(0.5 * (L1(sa).doppler_hz + L1(ep.sats[i]).doppler_hz) + dphi));
          largest_rate_hz = std::max(largest_rate_hz, 2.0 * u_e / kLambdaL1_m);
        }
    }
  }
  std::printf("NLOS: %d satellite-epochs; code %.2e m, phase %.2e m off the reflected path; Doppler vs 1 s phase "
              "difference %.4f cycles/s (the excess path's rate reaches %.1f Hz)\n",
              n_nlos, worst_code, worst_phase, worst_rate, largest_rate_hz);
  EXPECT_GT(n_nlos, 50);
  EXPECT_LT(worst_code, 1e-6);
  EXPECT_LT(worst_phase, 1e-5);
  EXPECT_GT(largest_rate_hz, 3.0);
  EXPECT_LT(worst_rate, 0.01);
  // the building appears at 10 s: the eastern satellites switch from the direct to the
  // reflected path there, and only there do they restart (LLI bit 0)
  const WestWallEastBlock later(ant.frame(), ant.PositionEcef(t0_), t0_ + 9.5);
  const EmulatorOutput sw = Run(o, 20.0, &later);
  int restarts = 0;
  for (size_t k = 1; k < sw.obs.epochs.size(); ++k)
    for (size_t i = 0; i < sw.obs.epochs[k].sats.size(); ++i) {
      const bool lli = L1(sw.obs.epochs[k].sats[i]).phase_lli & kLliSlip;
      EXPECT_EQ(lli, k == 10 && sw.truth[k].sats[i].nlos) << k;
      restarts += lli ? 1 : 0;
    }
  EXPECT_GT(restarts, 2);
  // switch_keeps_lock: no restart; the ambiguity moves by minus the whole cycles of the excess
  // path, so the phase steps by the excess less those cycles, within half a wavelength
  o.nlos.switch_keeps_lock = true;
  const EmulatorOutput held = Run(o, 20.0, &later);
  int steps = 0;
  for (size_t k = 1; k < held.obs.epochs.size(); ++k)
    for (size_t i = 0; i < held.obs.epochs[k].sats.size(); ++i) {
      const SatObs& sb = held.obs.epochs[k].sats[i];
      EXPECT_EQ(L1(sb).phase_lli & kLliSlip, 0) << k;
      if (k != 10 || !held.truth[k].sats[i].nlos) continue;
      for (size_t j = 0; j < held.obs.epochs[k - 1].sats.size(); ++j) {
        const SatObs& sa = held.obs.epochs[k - 1].sats[j];
        if (sa.sat != sb.sat) continue;
        const double excess = held.truth[k].sats[i].nlos_excess_m;
        const auto* eph = nav_.Find(sb.sat, held.obs.epochs[k].t);
        auto geometry = [&](size_t e) {
          const RangeSolution rs = SolveRange(*eph, ant.PositionEcef(held.obs.epochs[e].t), held.obs.epochs[e].t);
          return rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s;
        };
        const double step_m = (L1(sb).phase_cyc - L1(sa).phase_cyc) * kLambdaL1_m - (geometry(k) - geometry(k - 1));
        EXPECT_EQ(held.truth[k].sats[i].ambiguity_cyc - held.truth[k - 1].sats[j].ambiguity_cyc,
                  -std::llround(excess / kLambdaL1_m));
        EXPECT_NEAR(step_m, excess - kLambdaL1_m * std::round(excess / kLambdaL1_m), 1e-5);
        EXPECT_LE(std::fabs(step_m), 0.5 * kLambdaL1_m + 1e-5);
        EXPECT_GT(excess, kLambdaL1_m);  // a step of whole cycles and more, seen only in part
        ++steps;
      }
    }
  EXPECT_GT(steps, 2);
}

// switch_keeps_lock, the other two switches: reflected -> direct (the building goes at 10 s;
// the phase steps by minus the old excess less its whole cycles) and wall -> wall (the reflecting
// wall jumps 15 m further at 10 s; the phase steps by the excess change less whole cycles, so
// that beyond the excess path's own rate it moves by at most half a wavelength). No LLI at either.
TEST_F(PropagationTest, SwitchKeepsLockFromReflectedToDirectAndFromWallToWall) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.nlos.enabled = true;
  o.nlos.switch_keeps_lock = true;
  const MovingAntenna ant(t0_, 1.0);
  const WestWallEastBlock clears(ant.frame(), ant.PositionEcef(t0_), t0_ - 1.0, 10.5);
  const WestWallEastBlock jumps(ant.frame(), ant.PositionEcef(t0_), t0_ - 1.0, 1e9, 10.5);
  for (const WestWallEastBlock* scene : {&clears, &jumps}) {
    const bool to_direct = scene == &clears;
    SCOPED_TRACE(to_direct ? "reflected to direct" : "wall to wall");
    const EmulatorOutput out = Run(o, 20.0, scene);
    int steps = 0;
    for (size_t k = 1; k + 1 < out.obs.epochs.size(); ++k)
      for (size_t i = 0; i < out.obs.epochs[k].sats.size(); ++i) {
        const SatObs& sb = out.obs.epochs[k].sats[i];
        EXPECT_EQ(L1(sb).phase_lli & kLliSlip, 0) << k;
        if (k != 10) continue;
        for (size_t j = 0; j < out.obs.epochs[k - 1].sats.size(); ++j) {
          const SatObs& sa = out.obs.epochs[k - 1].sats[j];
          const SatTruth& ta = out.truth[k - 1].sats[j];
          const SatTruth& tb = out.truth[k].sats[i];
          if (sa.sat != sb.sat || !ta.nlos) continue;
          EXPECT_EQ(tb.nlos, !to_direct);
          const auto* eph = nav_.Find(sb.sat, out.obs.epochs[k].t);
          auto geometry = [&](size_t e) {
            const RangeSolution rs = SolveRange(*eph, ant.PositionEcef(out.obs.epochs[e].t), out.obs.epochs[e].t);
            return rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s;
          };
          const double step_m = (L1(sb).phase_cyc - L1(sa).phase_cyc) * kLambdaL1_m - (geometry(k) - geometry(k - 1));
          const int64_t d_amb = tb.ambiguity_cyc - ta.ambiguity_cyc;
          // the phase carries the path change and the whole cycles the loop missed
          EXPECT_NEAR(step_m, tb.nlos_excess_m - ta.nlos_excess_m + kLambdaL1_m * double(d_amb), 1e-5);
          double rate_part = 0.0;  // the new path's own change over the second (wall to wall)
          if (!to_direct) {
            for (const auto& tc : out.truth[k + 1].sats)
              if (tc.sat == tb.sat) rate_part = tc.nlos_excess_m - tb.nlos_excess_m;
          }
          EXPECT_LE(std::fabs(step_m - rate_part), 0.5 * kLambdaL1_m + 0.01) << step_m << " " << rate_part;
          EXPECT_GT(std::fabs(tb.nlos_excess_m - ta.nlos_excess_m), kLambdaL1_m);  // a jump of cycles
          ++steps;
        }
      }
    EXPECT_GT(steps, 2);
  }
}

}  // namespace
}  // namespace gvo::gnss
