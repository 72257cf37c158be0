// Stage "multipath" (sensors/gnss/emulator/multipath.h): the two-ray term against its bound and
// its closed-form rate against finite differences, the vehicle's scatterers, and the ground,
// wall and vehicle rays in the observations.
#include "sensors/gnss/emulator/multipath.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/range_model.h"
#include "tests/sensors/gnss/emulator/fixture.h"
#include "tests/testing/spinning_antenna.h"

namespace gvo::gnss {
namespace {

using MultipathTest = EmulatorTest;

// The phase error of a direct and one reflected ray stays within lambda / (2 pi) asin(alpha)
// and reaches it; its rate is d(phase)/d(psi) psi_rate + d(phase)/d(alpha) alpha_rate, checked
// against central differences of the phase itself.
TEST(MultipathTwoRay, PhaseIsBoundedAndItsRateIsItsDerivative) {
  const double k = kLambdaL1_m / (2.0 * M_PI);
  for (double alpha : {0.05, 0.3, 0.6, 0.95}) {
    double largest = 0.0;
    for (int i = 0; i < 720; ++i) {
      const double psi = 2.0 * M_PI * i / 720.0;
      const emulator::TwoRay r = emulator::TwoRayPhase(alpha, psi, 0.0);
      largest = std::max(largest, std::fabs(r.phase_m));
      EXPECT_LE(std::fabs(r.phase_m), k * std::asin(alpha) + 1e-15);
      EXPECT_EQ(r.cos_psi, std::cos(psi));
      EXPECT_EQ(r.rate_mps, 0.0);
      const double h = 1e-6;
      const double d_psi = (emulator::TwoRayPhase(alpha, psi + h, 0.0).phase_m -
                            emulator::TwoRayPhase(alpha, psi - h, 0.0).phase_m) / (2.0 * h);
      const double d_alpha = (emulator::TwoRayPhase(alpha + h, psi, 0.0).phase_m -
                              emulator::TwoRayPhase(alpha - h, psi, 0.0).phase_m) / (2.0 * h);
      EXPECT_NEAR(emulator::TwoRayPhase(alpha, psi, 1.7).rate_mps, 1.7 * d_psi, 1e-8) << alpha << " " << psi;
      EXPECT_NEAR(emulator::TwoRayPhase(alpha, psi, 0.0, -0.4).rate_mps, -0.4 * d_alpha, 1e-8) << alpha << " " << psi;
    }
    EXPECT_GT(largest, 0.999 * k * std::asin(alpha));
  }
}

TEST(MultipathBody, ScatterersSitAtTheirDistancesAndAzimuths) {
  const std::array<Eigen::Vector3d, 4> p = emulator::BodyScatterers(2.0);
  const double scale[4] = {1.0, 0.8, 1.25, 0.9}, az_deg[4] = {0.0, 100.0, 190.0, 280.0};
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(std::hypot(p[j].x(), p[j].y()), 2.0 * scale[j], 1e-12);
    EXPECT_NEAR(std::remainder(std::atan2(p[j].y(), p[j].x()) - DegToRad(az_deg[j]), 2.0 * M_PI), 0.0, 1e-12);
    EXPECT_EQ(p[j].z(), -0.2);
  }
}

// With the multipath switch off nothing is added; the ground ray and the code process scale
// with it and fall off with elevation as exp(-el / mp_elevation_scale_deg).
TEST_F(MultipathTest, GroundRayAndCodeProcessScaleAndFallOff) {
  EmulatorOptions o;
  emulator::MultipathState st;
  Rng rng(5);
  st.code = SmoothProcess(&rng, 1.0, 20.0, 300.0);
  st.phase = SmoothProcess(&rng, 1.0, 20.0, 300.0);
  st.phase0 = 0.7;
  emulator::ReceiverEpoch ep;
  ep.mp_arg_s = 42.0;
  const emulator::LineOfSight los;
  const auto body = emulator::BodyScatterers(1.0);
  const double el = DegToRad(25.0);
  const emulator::MultipathTerms on = emulator::Multipath(o, st, ep, nullptr, el, los, false, body);
  EXPECT_NEAR(on.code_m, std::exp(-25.0 / o.mp_elevation_scale_deg) * st.code.Value(42.0), 1e-12);
  EXPECT_NE(on.phase_m, 0.0);
  EXPECT_LE(std::fabs(on.phase_m),
            kLambdaL1_m / (2.0 * M_PI) * std::asin(o.mp_phase_alpha * std::exp(-25.0 / o.mp_elevation_scale_deg)));
  o.multipath.scale = 2.0;
  EXPECT_NEAR(emulator::Multipath(o, st, ep, nullptr, el, los, false, body).code_m, 2.0 * on.code_m, 1e-12);
  o.multipath.enabled = false;
  const emulator::MultipathTerms off = emulator::Multipath(o, st, ep, nullptr, el, los, false, body);
  EXPECT_EQ(off.code_m, 0.0);
  EXPECT_EQ(off.phase_m, 0.0);
  EXPECT_EQ(off.rate_mps, 0.0);
}

// A scene that blocks nothing and reports a wall 40 m east of the receiver:
// every satellite to the west sees the wall's reflection, excess path
// 2 d (u . n) with n = west. The distance is held, so the second ray fades
// only as the satellites move (slowly enough for 1 s phase differences).
class EastWall : public SkyOcclusion {
 public:
  explicit EastWall(const LocalFrame& frame) : frame_(frame) {}
  bool IsBlocked(const GpsTime&, const Eigen::Vector3d&, const Eigen::Vector3d&) const override { return false; }
  bool Reflection(const GpsTime&, const Eigen::Vector3d&, const Eigen::Vector3d& u_ecef,
                  double* excess_path_m) const override {
    const Eigen::Vector3d u = frame_.C_ge() * u_ecef;
    const double un = -u.x();  // n = west
    if (un <= 0.0) return false;
    *excess_path_m = 2.0 * 40.0 * un;
    return true;
  }

 private:
  LocalFrame frame_;
};

// The wall's second ray: with wall_alpha 0 (the default) the observations are
// those of an empty scene; with alpha the phase error of each western
// satellite stays within the two-ray bound lambda / (2 pi) asin(alpha), the
// Doppler still equals minus the phase rate, and eastern satellites are
TEST_F(MultipathTest, WallReflectionAddsABoundedSecondRay) {
  EmulatorOptions o = OnlyAddedRays();  // the wall's ray alone
  const MovingAntenna ant(t0_, 1.0);
  const EastWall wall(ant.frame());
  const EmulatorOutput none = Run(o, 30.0);
  const EmulatorOutput off = Run(o, 30.0, &wall);
  ASSERT_EQ(none.obs.epochs.size(), off.obs.epochs.size());
  for (size_t k = 0; k < none.obs.epochs.size(); ++k)
    for (size_t i = 0; i < none.obs.epochs[k].sats.size(); ++i)
      EXPECT_EQ(L1(none.obs.epochs[k].sats[i]).phase_cyc, L1(off.obs.epochs[k].sats[i]).phase_cyc);
  o.mp_wall_alpha = 0.3;
  const EmulatorOutput on = Run(o, 30.0, &wall);
  const double bound = kLambdaL1_m / (2.0 * M_PI) * std::asin(0.3);
  int west = 0, east = 0;
  double worst = 0.0, largest = 0.0;
  for (size_t k = 0; k < on.truth.size(); ++k)
    for (const auto& st : on.truth[k].sats) {
      const bool is_west = std::sin(st.az_rad) < 0.0;
      if (is_west) {
        ++west;
        worst = std::max(worst, std::fabs(st.mp_phase_m) - bound);
        largest = std::max(largest, std::fabs(st.mp_phase_m));
      } else {
        ++east;
        EXPECT_EQ(st.mp_phase_m, 0.0);
        EXPECT_EQ(st.mp_code_m, 0.0);
      }
    }
  EXPECT_GT(west, 30);
  EXPECT_GT(east, 30);
  EXPECT_LE(worst, 1e-12);
  EXPECT_GT(largest, 0.3 * bound);  // the ray is really there
  // Doppler = - phase rate: the wall term's rate is carried into the Doppler.
  // The mean of two Dopplers matches the 1 s phase difference as well with
  // the wall as without it (the trapezoid rule's own error is the same).
  auto worst_rate_mismatch = [](const EmulatorOutput& out) {
    double worst = 0.0;
    for (size_t k = 1; k < out.obs.epochs.size(); ++k)
      for (const auto& sb : out.obs.epochs[k].sats)
        for (const auto& sa : out.obs.epochs[k - 1].sats)
          if (sa.sat == sb.sat && L1(sb).phase_lli == 0)
            worst = std::max(worst, std::fabs(0.5 * (L1(sa).doppler_hz + L1(sb).doppler_hz) +
                                              (L1(sb).phase_cyc - L1(sa).phase_cyc)));
    return worst;
  };
  const double m_none = worst_rate_mismatch(none), m_on = worst_rate_mismatch(on);
  std::printf("wall ray: largest phase error %.2f mm (bound %.2f mm); Doppler vs phase rate mismatch %.4f cycles/s "
              "(no wall %.4f)\n", 1e3 * largest, 1e3 * bound, m_on, m_none);
  EXPECT_LT(m_on, m_none + 0.002);
}

// Scatterers on the vehicle (mp_body_alpha): the phase error of each satellite depends only on
// its line of sight in the vehicle frame. Holding the heading, it changes only as the satellite
// moves (under 1 mm over 1 s); turning at 10 deg/s it changes by centimetres in 1 s, differently
// for each satellite (it does not cancel between satellites). Each of the four rays moves the
// phase by at most asin(alpha) lambda / 2 pi. Turning at 90 deg/s, sampled at 100 Hz, after a
// whole turn (4 s) the error is back where it was. At 10 deg/s and 100 Hz the Doppler is minus the
// phase's rate (a second derivation: the model's 10 ms difference against the phase difference
// between epochs; at 90 deg/s both truncation errors grow as the cube of the rate).
TEST_F(MultipathTest, VehicleScattererMultipathFollowsTheHeading) {
  EmulatorOptions o = OnlyAddedRays();
  o.mp_body_alpha = 0.5;
  o.mp_body_distance_m = 1.0;
  const double bound_m = 4.0 * std::asin(0.5) * kLambdaL1_m / (2.0 * M_PI);
  struct Figures {
    double worst_change_m = 0, worst_dd_change_m = 0, worst_turn_m = 0, worst_doppler_cyc = 0, largest_m = 0;
  };
  // period_epochs: the epochs of one whole turn (0: none)
  auto figures = [&](double omega, double interval_s, double duration_s, size_t period_epochs) {
    EmulatorOptions oi = o;
    oi.interval_s = interval_s;
    const testing::SpinningAntenna ant(t0_, omega);
    const EmulatorOutput out = Emulate(oi, nav_, ant, nullptr, t0_, t0_ + duration_s);
    std::vector<std::map<SatId, std::pair<double, const SignalObs*>>> err(out.obs.epochs.size());
    for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
      const auto& ep = out.obs.epochs[k];
      for (size_t i = 0; i < ep.sats.size(); ++i) {
        const RangeSolution rs = SolveRange(*nav_.Find(ep.sats[i].sat, ep.t), ant.PositionEcef(ep.t), ep.t);
        const double e = (L1(ep.sats[i]).phase_cyc - out.truth[k].sats[i].ambiguity_cyc) * kLambdaL1_m -
                         (rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s);
        err[k][ep.sats[i].sat] = {e, &L1(ep.sats[i])};
      }
    }
    Figures f;
    for (size_t k = 1; k < err.size(); ++k) {
      std::vector<double> changes;
      for (const auto& [sat, eb] : err[k]) {
        f.largest_m = std::max(f.largest_m, std::fabs(eb.first));
        auto ia = err[k - 1].find(sat);
        if (ia == err[k - 1].end()) continue;
        const double change = eb.first - ia->second.first;
        changes.push_back(change);
        f.worst_change_m = std::max(f.worst_change_m, std::fabs(change));
        const double dphi = eb.second->phase_cyc - ia->second.second->phase_cyc;
        f.worst_doppler_cyc = std::max(
            f.worst_doppler_cyc,
            std::fabs(0.5 * (eb.second->doppler_hz + ia->second.second->doppler_hz) * interval_s + dphi));
        if (period_epochs && k >= period_epochs) {
          auto it = err[k - period_epochs].find(sat);
          if (it != err[k - period_epochs].end())
            f.worst_turn_m = std::max(f.worst_turn_m, std::fabs(eb.first - it->second.first));
        }
      }
      for (size_t i = 1; i < changes.size(); ++i)
        f.worst_dd_change_m = std::max(f.worst_dd_change_m, std::fabs(changes[i] - changes[0]));
    }
    return f;
  };
  const Figures hold = figures(0.0, 1.0, 80.0, 0);
  const Figures turn = figures(DegToRad(10.0), 1.0, 80.0, 0);
  const Figures fast = figures(DegToRad(90.0), 0.01, 8.0, 400);
  const Figures fine = figures(DegToRad(10.0), 0.01, 8.0, 0);
  std::printf("vehicle scatterers: holding the heading, 1 s change %.2e m; turning 10 deg/s, %.3f m (between "
              "satellites %.3f m); largest %.3f m (bound %.3f m); at 90 deg/s and 100 Hz, %.2e m after a whole "
              "turn; at 10 deg/s and 100 Hz, the Doppler against the phase difference %.2e cycles\n",
              hold.worst_change_m, turn.worst_change_m, turn.worst_dd_change_m, turn.largest_m, bound_m,
              fast.worst_turn_m, fine.worst_doppler_cyc);
  EXPECT_GT(hold.largest_m, 0.005);
  EXPECT_LT(hold.worst_change_m, 1e-3);
  EXPECT_GT(turn.worst_change_m, 0.02);
  EXPECT_GT(turn.worst_dd_change_m, 0.02);
  EXPECT_LE(turn.largest_m, bound_m + 1e-9);
  EXPECT_LT(fast.worst_turn_m, 1e-3);
  EXPECT_LT(fine.worst_doppler_cyc, 2e-4);  // the trapezoid over 10 ms: 3e-5 cycles
}

// The vehicle scatterers' code term, alpha delta cos psi / (1 + alpha cos psi) per ray, against
// a second derivation: over a whole turn the delay delta = |p| - u . C p of a ray sweeps many
// wavelengths, so psi = 2 pi delta / lambda is near uniform modulo 2 pi, and the code error's
// mean is mean(delta) x (1 - 1 / sqrt(1 - alpha^2)) (the mean of 1 / (1 + alpha cos psi) over
// psi is 1 / sqrt(1 - alpha^2)), with mean(delta) = |p| - u_up p_up summed over the rays: the
// scatterers' distances (x 1, 0.8, 1.25, 0.9 of d, 0.2 m below the antenna) less
// 0.2 m sin(el) each. Low satellites only (their delta sweeps the most). The composite-delay
// form alpha (alpha + cos psi) / (1 + 2 alpha cos psi + alpha^2) would average to 0, and no code
// term at all to 0: both fail here.
TEST_F(MultipathTest, VehicleScattererCodeTermHasItsMeanOverATurn) {
  EmulatorOptions o = OnlyAddedRays();
  o.mp_body_alpha = 0.5;
  o.mp_body_distance_m = 2.0;
  o.interval_s = 0.01;
  const testing::SpinningAntenna ant(t0_, DegToRad(90.0));
  const EmulatorOutput out = Emulate(o, nav_, ant, nullptr, t0_, t0_ + 4.0 - 0.01);  // one turn, 400 epochs
  std::map<SatId, std::pair<double, int>> sum;
  std::map<SatId, double> el_of;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const RangeSolution rs = SolveRange(*nav_.Find(ep.sats[i].sat, ep.t), ant.PositionEcef(ep.t), ep.t);
      const double code_err = L1(ep.sats[i]).pseudorange_m - (rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s);
      sum[ep.sats[i].sat].first += code_err;
      ++sum[ep.sats[i].sat].second;
      el_of[ep.sats[i].sat] = out.truth[k].sats[i].el_rad;
    }
  }
  const double factor = 1.0 - 1.0 / std::sqrt(1.0 - 0.25);
  int checked = 0;
  double ratio_sum = 0.0;
  for (const auto& [sat, s] : sum) {
    const double el = el_of[sat];
    if (s.second != 400 || el > DegToRad(40.0)) continue;
    double mean_delta = 0.0;
    for (double scale : {1.0, 0.8, 1.25, 0.9})
      mean_delta += std::hypot(scale * 2.0, 0.2) + 0.2 * std::sin(el);
    const double expected = mean_delta * factor, got = s.first / s.second;
    std::printf("code term over a turn: el %.1f deg, mean %.4f m, expected %.4f m\n", RadToDeg(el), got, expected);
    // psi is only near uniform: it lingers where delta turns (the turn's two extremes), so one
    // satellite can be off by tens of percent; over the satellites the ratio averages to 1
    EXPECT_NEAR(got / expected, 1.0, 0.5);
    ratio_sum += got / expected;
    ++checked;
  }
  ASSERT_GE(checked, 4);
  EXPECT_NEAR(ratio_sum / checked, 1.0, 0.1);
}

// mp_speed_ref_mps: the multipath processes run in distance travelled. Driving at 2 m/s with a
// reference of 1 m/s, the code multipath at t (divided by its elevation factor) is the time-run
// process at 2 t; standing still, it does not change at all.
TEST_F(MultipathTest, MultipathRunsInDistanceTravelled) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.multipath.enabled = true;
  o.mp_phase_alpha = 0.0;
  o.mp_period_min_s = 5.0;
  o.mp_period_max_s = 50.0;
  const EmulatorOutput by_time = Emulate(o, nav_, MovingAntenna(t0_, 2.0), nullptr, t0_, t0_ + 120.0);
  o.mp_speed_ref_mps = 1.0;
  const EmulatorOutput by_distance = Emulate(o, nav_, MovingAntenna(t0_, 2.0), nullptr, t0_, t0_ + 60.0);
  const EmulatorOutput standing = Emulate(o, nav_, MovingAntenna(t0_, 0.0), nullptr, t0_, t0_ + 60.0);
  auto shape = [&](const SatTruth& st) { return st.mp_code_m / std::exp(-RadToDeg(st.el_rad) / o.mp_elevation_scale_deg); };
  double worst = 0.0, largest = 0.0, worst_still = 0.0;
  int compared = 0;
  for (size_t k = 0; k < by_distance.truth.size(); ++k)
    for (const SatTruth& d : by_distance.truth[k].sats)
      for (const SatTruth& t : by_time.truth.at(2 * k).sats)
        if (t.sat == d.sat) {
          worst = std::max(worst, std::fabs(shape(d) - shape(t)));
          largest = std::max(largest, std::fabs(shape(t)));
          ++compared;
        }
  for (size_t k = 1; k < standing.truth.size(); ++k)
    for (size_t i = 0; i < standing.truth[k].sats.size() && i < standing.truth[0].sats.size(); ++i)
      if (standing.truth[k].sats[i].sat == standing.truth[0].sats[i].sat)
        worst_still = std::max(worst_still, std::fabs(shape(standing.truth[k].sats[i]) - shape(standing.truth[0].sats[i])));
  EXPECT_GT(compared, 300);
  EXPECT_GT(largest, 0.1);
  EXPECT_LT(worst, 1e-9 + 1e-6 * largest);
  EXPECT_LT(worst_still, 1e-12);
  // the phase's wander in distance: its rate (in the Doppler) is the process's rate times the
  // speed over the reference; at 1 kHz the mean Doppler of two epochs is minus their phase change
  // (at 8 m/s the two-ray phase's rate changes by a third within 10 ms near its peaks)
  o.mp_phase_alpha = 0.5;
  o.interval_s = 0.001;
  const MovingAntenna fast_ant(t0_, 8.0);
  const EmulatorOutput hz = Emulate(o, nav_, fast_ant, nullptr, t0_, t0_ + 3.0);
  o.mp_phase_alpha = 0.0;
  const EmulatorOutput hz_clean = Emulate(o, nav_, fast_ant, nullptr, t0_, t0_ + 3.0);
  double worst_rate = 0.0, largest_rate = 0.0;
  for (size_t k = 1; k < hz.obs.epochs.size(); ++k)
    for (size_t i = 0; i < hz.obs.epochs[k].sats.size(); ++i) {
      // the multipath part alone: against the same run without the phase multipath
      auto mp = [&](size_t e, double* dopp) {
        *dopp = L1(hz.obs.epochs[e].sats[i]).doppler_hz - L1(hz_clean.obs.epochs[e].sats[i]).doppler_hz;
        return L1(hz.obs.epochs[e].sats[i]).phase_cyc - L1(hz_clean.obs.epochs[e].sats[i]).phase_cyc;
      };
      double da, db;
      const double pa = mp(k - 1, &da), pb = mp(k, &db);
      ASSERT_EQ(hz.obs.epochs[k].sats[i].sat, hz.obs.epochs[k - 1].sats.at(i).sat);
      worst_rate = std::max(worst_rate, std::fabs(0.5 * (da + db) * o.interval_s + (pb - pa)));
      largest_rate = std::max(largest_rate, std::fabs(db));
    }
  EXPECT_GT(largest_rate, 0.1) << "the wander runs 8 times faster at 8 m/s";
  EXPECT_LT(worst_rate, 0.02 * largest_rate * o.interval_s);
}

}  // namespace
}  // namespace gvo::gnss
