// The GNSS emulator: exactness with errors off, signs, lock flags, mask,
// occlusion, dropouts, noise levels and deterministic, independent streams.
#include "sensors/gnss/emulator.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/range_model.h"
#include "sensors/gnss/receiver_profile.h"
#include "sensors/gnss/rinex.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/default_constellation.h"
#include "tests/testing/scratch.h"
#include "tests/testing/spinning_antenna.h"
#include "sensors/gnss/troposphere.h"

#include <filesystem>

namespace gvo::gnss {
namespace {

// An antenna driving east at 1 m/s from the UTIAS campus.
class MovingAntenna : public AntennaTrajectory {
 public:
  MovingAntenna(const GpsTime& t0, double speed_mps) : frame_({DegToRad(43.782), DegToRad(-79.466), 150.0}), t0_(t0), v_(speed_mps) {}
  Eigen::Vector3d PositionEcef(const GpsTime& t) const override {
    return frame_.EcefFromEnu(Eigen::Vector3d(v_ * (t - t0_), 0.0, 0.0));
  }
  Eigen::Vector3d VelocityEcef(const GpsTime&) const override {
    return frame_.C_ge().transpose() * Eigen::Vector3d(v_, 0.0, 0.0);
  }
  const LocalFrame& frame() const { return frame_; }

 private:
  LocalFrame frame_;
  GpsTime t0_;
  double v_;
};

class EmulatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    t0_ = GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
    nav_ = testing::DefaultBroadcast(t0_, t0_ + 3600.0);
  }
  EmulatorOutput Run(const EmulatorOptions& o, double duration_s = 120.0, const SkyOcclusion* occ = nullptr) {
    const MovingAntenna ant(t0_, 1.0);
    return Emulate(o, nav_, ant, occ, t0_, t0_ + duration_s);
  }
  GpsTime t0_;
  NavData nav_;
};

const SignalObs& L1(const SatObs& s) { return s.signals.at(0); }

TEST_F(EmulatorTest, WithEveryErrorOffObservablesAreTheGeometry) {
  EmulatorOptions o;
  o.DisableAllErrors();
  const EmulatorOutput out = Run(o);
  ASSERT_EQ(out.obs.epochs.size(), 121u);
  const MovingAntenna ant(t0_, 1.0);
  double worst_code = 0, worst_phase = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    const auto& tr = out.truth[k];
    EXPECT_EQ(tr.clock_bias_s, 0.0);
    EXPECT_TRUE(tr.t_rx_true == ep.t);
    ASSERT_EQ(ep.sats.size(), tr.sats.size());
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const auto* eph = nav_.Find(ep.sats[i].sat, ep.t);
      const RangeSolution rs = SolveRange(*eph, ant.PositionEcef(ep.t), ep.t);
      const double expected = rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s;
      worst_code = std::max(worst_code, std::fabs(L1(ep.sats[i]).pseudorange_m - expected));
      const double phase_m = (L1(ep.sats[i]).phase_cyc - tr.sats[i].ambiguity_cyc) * kLambdaL1_m;
      worst_phase = std::max(worst_phase, std::fabs(phase_m - expected));
      EXPECT_EQ(L1(ep.sats[i]).phase_lli != 0, k == 0) << "lock is continuous with no errors";
    }
  }
  EXPECT_LT(worst_code, 1e-6);
  // the phase in cycles is around 1.2e8: its double resolution is 1.5e-8 cycles
  EXPECT_LT(worst_phase, 1e-5);
}

TEST_F(EmulatorTest, DopplerIsMinusThePhaseRateAndCodeMinusPhaseIsTwiceTheIonosphere) {
  EmulatorOptions o;
  o.noise.enabled = false;
  o.cycle_slips.enabled = false;
  // the receiver clock's white frequency noise (h0) makes the phase increment over 1 s differ
  // from the instantaneous frequency by ~0.1 m/s, as on a real TCXO: leave it out here
  o.receiver_clock.enabled = false;
  const EmulatorOutput out = Run(o);
  // multipath fades at up to ~1 rad/s of reflection phase: the mean of two Dopplers does not
  // integrate it to 0.02 cycles, so the Doppler check runs on a second emulation without it
  EmulatorOptions o_dopp = o;
  o_dopp.multipath.enabled = false;
  const EmulatorOutput dopp = Run(o_dopp);
  double worst_dopp = 0, worst_cmc = 0;
  int n = 0;
  for (size_t k = 1; k < out.obs.epochs.size(); ++k) {
    const auto& a = dopp.obs.epochs[k - 1];
    const auto& b = dopp.obs.epochs[k];
    std::map<SatId, const SatObs*> prev;
    for (const auto& s : a.sats) prev[s.sat] = &s;
    for (size_t i = 0; i < b.sats.size(); ++i) {
      const auto& s = b.sats[i];
      auto it = prev.find(s.sat);
      if (it == prev.end() || L1(s).phase_lli) continue;
      // RINEX: D = -d(phase)/dt (positive when approaching); the mean of the two epochs'
      // Doppler approximates the phase change over the interval
      const double rate = L1(s).phase_cyc - L1(*it->second).phase_cyc;
      const double mean_d = 0.5 * (L1(s).doppler_hz + L1(*it->second).doppler_hz);
      worst_dopp = std::max(worst_dopp, std::fabs(rate + mean_d));
      ++n;
    }
    // code minus carrier = 2 I + code multipath - phase multipath (noise off)
    const auto& e = out.obs.epochs[k];
    for (size_t i = 0; i < e.sats.size(); ++i) {
      const auto& tr = out.truth[k].sats[i];
      const double cmc = L1(e.sats[i]).pseudorange_m - (L1(e.sats[i]).phase_cyc - tr.ambiguity_cyc) * kLambdaL1_m;
      worst_cmc = std::max(worst_cmc, std::fabs(cmc - (2 * tr.iono_m + tr.mp_code_m - tr.mp_phase_m)));
    }
  }
  EXPECT_GT(n, 500);
  EXPECT_LT(worst_dopp, 0.02);  // cycles: the Doppler rate over 1 s is below 0.02 Hz/s
  EXPECT_LT(worst_cmc, 1e-4);
}

TEST_F(EmulatorTest, ErrorsHaveTheirDocumentedSizes) {
  EmulatorOptions o;
  const EmulatorOutput out = Run(o, 600.0);
  double max_mp_phase = 0, max_iono = 0, min_iono = 1e9, max_tropo = 0;
  double s2_code = 0, s2_phase = 0;
  long n = 0;
  for (const auto& tr : out.truth)
    for (const auto& s : tr.sats) {
      max_mp_phase = std::max(max_mp_phase, std::fabs(s.mp_phase_m));
      max_iono = std::max(max_iono, s.iono_m);
      min_iono = std::min(min_iono, s.iono_m);
      max_tropo = std::max(max_tropo, s.tropo_m);
      s2_code += s.noise_code_m * s.noise_code_m;
      s2_phase += s.noise_phase_m * s.noise_phase_m;
      ++n;
    }
  EXPECT_LT(max_mp_phase, kLambdaL1_m / 4);  // a reflected ray weaker than the direct one
  EXPECT_GT(max_mp_phase, 1e-3);
  EXPECT_GT(min_iono, 0.5);   // Klobuchar's 5 ns night floor times the residual
  EXPECT_LT(max_iono, 40.0);
  EXPECT_GT(max_tropo, 2.3);  // zenith ~2.4 m, 14 m at 10 degrees
  EXPECT_LT(max_tropo, 20.0);
  // thermal noise at 35..48 dB-Hz: code decimetres, phase about a millimetre
  EXPECT_GT(std::sqrt(s2_code / n), 0.2);
  EXPECT_LT(std::sqrt(s2_code / n), 1.5);
  EXPECT_GT(std::sqrt(s2_phase / n), 3e-4);
  EXPECT_LT(std::sqrt(s2_phase / n), 2e-3);
}

TEST_F(EmulatorTest, LossOfLockIsFlaggedOnEveryNewLockAndEverySlip) {
  EmulatorOptions o;
  o.slips_per_hour = 360.0;  // one slip per satellite every 10 s on average
  const EmulatorOutput out = Run(o, 300.0);
  std::map<SatId, int64_t> last_amb;
  std::map<SatId, size_t> last_epoch;
  int slips = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const SatId id = ep.sats[i].sat;
      const int64_t amb = out.truth[k].sats[i].ambiguity_cyc;
      const bool lli = L1(ep.sats[i]).phase_lli & kLliSlip;
      const bool continuous = last_epoch.count(id) && last_epoch[id] + 1 == k;
      if (!continuous) {
        EXPECT_TRUE(lli) << "new lock of " << id.ToString() << " without LLI";
      }
      if (continuous && amb != last_amb[id]) {
        EXPECT_TRUE(lli) << "slip of " << id.ToString() << " without LLI";
        ++slips;
      }
      if (continuous && lli) {
        EXPECT_NE(amb, last_amb[id]);
      }
      last_amb[id] = amb;
      last_epoch[id] = k;
    }
  }
  EXPECT_GT(slips, 100);
}

TEST_F(EmulatorTest, MaskOcclusionAndDropouts) {
  EmulatorOptions o;
  o.elevation_mask_deg = 15.0;
  o.dropouts = {{30.0, 15.0, 0}, {70.0, 15.0, 2}};
  const SectorOcclusion wall({{0.0, 180.0, 60.0}});  // everything east below 60 degrees
  const EmulatorOutput out = Run(o, 120.0, &wall);
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const double t = out.obs.epochs[k].t - t0_;
    const size_t n = out.obs.epochs[k].sats.size();
    if (t >= 30 && t < 45) {
      EXPECT_EQ(n, 0u) << t;
    }
    if (t >= 70 && t < 85) {
      EXPECT_EQ(n, 2u) << t;
    }
    if (t < 30) EXPECT_GE(n, 4u);
    for (const auto& s : out.truth[k].sats) {
      EXPECT_GE(RadToDeg(s.el_rad), 15.0);
      EXPECT_FALSE(RadToDeg(s.az_rad) <= 180.0 && RadToDeg(s.el_rad) < 60.0) << s.sat.ToString();
    }
    // after a full dropout every satellite comes back with a new lock
    if (t == 45)
      for (const auto& s : out.obs.epochs[k].sats) EXPECT_TRUE(L1(s).phase_lli & kLliSlip);
  }
}

TEST_F(EmulatorTest, SameSeedSameBytesAndStreamsAreIndependent) {
  EmulatorOptions o;
  const EmulatorOutput a = Run(o, 60.0), b = Run(o, 60.0);
  EmulatorOptions o2 = o;
  o2.seeds.overrides["noise"] = 99;
  const EmulatorOutput c = Run(o2, 60.0);
  ASSERT_EQ(a.obs.epochs.size(), c.obs.epochs.size());
  bool code_differs = false;
  for (size_t k = 0; k < a.obs.epochs.size(); ++k) {
    ASSERT_EQ(a.obs.epochs[k].sats.size(), b.obs.epochs[k].sats.size());
    for (size_t i = 0; i < a.obs.epochs[k].sats.size(); ++i) {
      const auto& x = L1(a.obs.epochs[k].sats[i]);
      const auto& y = L1(b.obs.epochs[k].sats[i]);
      EXPECT_EQ(x.pseudorange_m, y.pseudorange_m);
      EXPECT_EQ(x.phase_cyc, y.phase_cyc);
      EXPECT_EQ(x.doppler_hz, y.doppler_hz);
      EXPECT_EQ(x.cn0_dbhz, y.cn0_dbhz);
    }
    ASSERT_EQ(a.truth[k].sats.size(), c.truth[k].sats.size());
    EXPECT_EQ(a.truth[k].clock_bias_s, c.truth[k].clock_bias_s);
    for (size_t i = 0; i < a.truth[k].sats.size(); ++i) {
      const auto& x = a.truth[k].sats[i];
      const auto& z = c.truth[k].sats[i];
      // every other stream is untouched by the noise seed
      EXPECT_EQ(x.mp_code_m, z.mp_code_m);
      EXPECT_EQ(x.mp_phase_m, z.mp_phase_m);
      EXPECT_EQ(x.iono_m, z.iono_m);
      EXPECT_EQ(x.tropo_m, z.tropo_m);
      EXPECT_EQ(x.sat_clock_error_m, z.sat_clock_error_m);
      EXPECT_EQ(x.orbit_error_los_m, z.orbit_error_los_m);
      EXPECT_EQ(x.ambiguity_cyc, z.ambiguity_cyc);
      code_differs |= x.noise_code_m != z.noise_code_m;
    }
  }
  EXPECT_TRUE(code_differs);
}

TEST_F(EmulatorTest, ReceiverClockEntersCodeAndPhaseAlike) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.receiver_clock.enabled = true;
  const EmulatorOutput out = Run(o, 30.0);
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const double cb = kSpeedOfLight_mps * out.truth[k].clock_bias_s;
    EXPECT_NE(cb, 0.0);
    for (size_t i = 0; i < out.obs.epochs[k].sats.size(); ++i) {
      const auto& s = L1(out.obs.epochs[k].sats[i]);
      const auto& tr = out.truth[k].sats[i];
      const double phase_m = (s.phase_cyc - tr.ambiguity_cyc) * kLambdaL1_m;
      EXPECT_NEAR(s.pseudorange_m - phase_m, 0.0, 1e-4);
      // the range itself is at the true reception time, tag minus bias
      EXPECT_NEAR(out.truth[k].t_rx_true - out.obs.epochs[k].t, -out.truth[k].clock_bias_s, 6e-11);
    }
  }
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
// untouched.
// An exact receiver with the multipath switch on but no ground ray and no code multipath
// process: only the rays a test adds (a wall's, the vehicle's scatterers).
EmulatorOptions OnlyAddedRays() {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.multipath.enabled = true;
  o.mp_code_sigma_m = 0.0;
  o.mp_phase_alpha = 0.0;
  return o;
}

TEST_F(EmulatorTest, WallReflectionAddsABoundedSecondRay) {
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
TEST_F(EmulatorTest, NlosSatellitesCarryTheReflectedPathInCodePhaseAndDoppler) {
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
        if (so.sat == ep.sats[i].sat) EXPECT_NEAR(L1(so).cn0_dbhz - L1(ep.sats[i]).cn0_dbhz, st.nlos ? 9.0 : 0.0, 1e-9);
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
TEST_F(EmulatorTest, SwitchKeepsLockFromReflectedToDirectAndFromWallToWall) {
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

// ---- multipath that follows the vehicle ----


// Scatterers on the vehicle (mp_body_alpha): the phase error of each satellite depends only on
// its line of sight in the vehicle frame. Holding the heading, it changes only as the satellite
// moves (under 1 mm over 1 s); turning at 10 deg/s it changes by centimetres in 1 s, differently
// for each satellite (it does not cancel between satellites). Each of the four rays moves the
// phase by at most asin(alpha) lambda / 2 pi. Turning at 90 deg/s, sampled at 100 Hz, after a
// whole turn (4 s) the error is back where it was. At 10 deg/s and 100 Hz the Doppler is minus the
// phase's rate (a second derivation: the model's 10 ms difference against the phase difference
// between epochs; at 90 deg/s both truncation errors grow as the cube of the rate).
TEST_F(EmulatorTest, VehicleScattererMultipathFollowsTheHeading) {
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
TEST_F(EmulatorTest, VehicleScattererCodeTermHasItsMeanOverATurn) {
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
TEST_F(EmulatorTest, MultipathRunsInDistanceTravelled) {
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

// ---- the tracking model of the receiver profiles ----

// An exact receiver with only the tracking model on, at a constant C/N0.
EmulatorOptions ExactTracking(double cn0_dbhz) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.cn0_zenith_dbhz = o.cn0_horizon_dbhz = cn0_dbhz;
  o.elevation_mask_deg = 5.0;
  o.tracking.enabled = true;
  o.tracking.lock_loss_max_hz = 0.0;
  return o;
}

// Phase arcs: runs of valid phases of one satellite, started by LLI bit 0,
// ended by a missing phase while the code is still there (arcs cut by the
// satellite leaving or by the end of the run are not counted).
std::vector<int> ClosedArcs(const EmulatorOutput& out) {
  std::map<SatId, int> open;
  std::vector<int> arcs;
  for (const auto& ep : out.obs.epochs) {
    std::map<SatId, int> next;
    for (const auto& so : ep.sats) {
      const SignalObs& s = L1(so);
      auto it = open.find(so.sat);
      const bool valid = std::isfinite(s.phase_cyc);
      if (!valid) {
        if (it != open.end() && it->second > 0) arcs.push_back(it->second);
        next[so.sat] = 0;
        continue;
      }
      if (s.phase_lli & kLliSlip) {
        if (it != open.end() && it->second > 0) arcs.push_back(it->second);
        next[so.sat] = 1;
      } else {
        next[so.sat] = it != open.end() && it->second > 0 ? it->second + 1 : -1000000;  // no start seen
      }
    }
    open = next;
  }
  std::vector<int> closed;
  for (int a : arcs)
    if (a > 0) closed.push_back(a);
  return closed;
}

double Mean(const std::vector<int>& v) {
  double s = 0;
  for (int x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

TEST_F(EmulatorTest, LogisticLossOfLockGivesAGeometricArcLength) {
  // At a constant C/N0 the loss hazard h = max / (1 + exp((C/N0 - c50) / w))
  // is constant, so an epoch in lock (after the first) loses lock with
  // p = 1 - exp(-h dt): the arc length is geometric with mean 1 / p.
  EmulatorOptions o = ExactTracking(30.0);
  o.tracking.lock_loss_max_hz = 0.6;
  o.tracking.lock_loss_cn0_dbhz = 31.0;
  o.tracking.lock_loss_width_db = 2.0;
  o.tracking.reacquire_min_s = o.tracking.reacquire_mean_s = 1.0;  // back at the next epoch
  const double h = 0.6 / (1.0 + std::exp((30.0 - 31.0) / 2.0));
  const double p = 1.0 - std::exp(-h);
  const EmulatorOutput out = Run(o, 3600.0);
  const std::vector<int> arcs = ClosedArcs(out);
  ASSERT_GT(arcs.size(), 3000u);
  // the standard error of the mean is sqrt(1 - p) / p / sqrt(n), under 1.5 %
  EXPECT_NEAR(Mean(arcs), 1.0 / p, 0.05 / p) << arcs.size() << " arcs";
  // code and Doppler stay while the phase is lost; the phase is missing on
  // exactly one epoch per loss (re-acquisition after 1 s)
  size_t missing = 0, total = 0;
  for (const auto& ep : out.obs.epochs)
    for (const auto& so : ep.sats) {
      ++total;
      EXPECT_TRUE(std::isfinite(L1(so).pseudorange_m));
      EXPECT_TRUE(std::isfinite(L1(so).doppler_hz));
      if (!std::isfinite(L1(so).phase_cyc)) ++missing;
    }
  // share missing = 1 / (mean arc + 1)
  EXPECT_NEAR(static_cast<double>(missing) / total, p / (1.0 + p), 0.01);
}

TEST_F(EmulatorTest, RelocksWithinTheIntervalAndSilentRestartsAfterAGap) {
  // At a constant hazard a share relock_share of the losses lock again within
  // the interval (the phase is there at the next epoch with LLI bit 0 and a
  // new ambiguity); the others leave the phase missing, and of the restarts
  // after a missing phase only restart_lli_share carry LLI bit 0. Either way
  // the ambiguity is new (the truth's), so a silent restart is seen only by its gap.
  for (const double relock : {0.0, 0.5}) {
    for (const double flagged : {0.0, 0.3, 1.0}) {
      EmulatorOptions o = ExactTracking(30.0);
      o.tracking.lock_loss_max_hz = 0.6;
      o.tracking.lock_loss_cn0_dbhz = 31.0;
      o.tracking.reacquire_min_s = o.tracking.reacquire_mean_s = 1.0;
      o.tracking.relock_share = relock;
      o.tracking.restart_lli_share = flagged;
      const EmulatorOutput out = Run(o, 3600.0);
      struct Prev {
        bool valid = false;
        int64_t ambiguity = 0;
      };
      std::map<SatId, Prev> prev;
      size_t relocks = 0, gaps_opened = 0, returns = 0, returns_flagged = 0, returns_same_ambiguity = 0;
      size_t relocks_same_ambiguity = 0;
      for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
        const auto& ep = out.obs.epochs[k];
        std::map<SatId, Prev> next;
        for (size_t i = 0; i < ep.sats.size(); ++i) {
          const SignalObs& s = L1(ep.sats[i]);
          const SatTruth& st = out.truth[k].sats.at(i);
          ASSERT_EQ(st.sat, ep.sats[i].sat);
          const bool valid = std::isfinite(s.phase_cyc);
          const bool bit0 = s.phase_lli & kLliSlip;
          auto it = prev.find(ep.sats[i].sat);
          if (it != prev.end()) {
            if (it->second.valid && valid && bit0) {
              ++relocks;
              if (st.ambiguity_cyc == it->second.ambiguity) ++relocks_same_ambiguity;
            }
            if (it->second.valid && !valid) ++gaps_opened;
            if (!it->second.valid && valid) {
              ++returns;
              if (bit0) ++returns_flagged;
              if (st.ambiguity_cyc == it->second.ambiguity) ++returns_same_ambiguity;
            }
          }
          // a missing phase keeps the last ambiguity seen, to compare the return with
          next[ep.sats[i].sat] = {valid, valid || it == prev.end() ? st.ambiguity_cyc : it->second.ambiguity};
        }
        prev.swap(next);
      }
      const size_t losses = relocks + gaps_opened;
      ASSERT_GT(losses, 2000u) << relock << " " << flagged;
      // binomial standard errors: under 1.2 % (losses) and 1.1 % (returns)
      EXPECT_NEAR(double(relocks) / double(losses), relock, 0.045) << relocks << " of " << losses;
      ASSERT_GT(returns, 1000u);
      EXPECT_NEAR(double(returns_flagged) / double(returns), flagged, 0.045) << returns_flagged << " of " << returns;
      // the re-acquisition draws a jump in +-1000 cycles: hardly ever the old ambiguity
      EXPECT_LE(relocks_same_ambiguity, relocks / 100 + 1);
      EXPECT_LE(returns_same_ambiguity, returns / 100 + 1);
    }
  }
}

// With fading_speed_ref_mps the fading runs in fading_time_rate t + distance / speed_ref: a
// run at 2 m/s with speed_ref 2 (time rate 0) sees exactly the fading that a run in time sees
// at 1 m/s, and a standing antenna with time rate 0 sees none change.
TEST_F(EmulatorTest, FadingRunsInDistanceTravelled) {
  EmulatorOptions o = ExactTracking(35.0);
  o.tracking.fading_sigma_db = 5.0;
  o.tracking.fading_period_min_s = 5.0;
  o.tracking.fading_period_max_s = 20.0;
  auto cn0_series = [&](const EmulatorOptions& opt, double speed_mps, double duration_s = 120.0) {
    const MovingAntenna ant(t0_, speed_mps);
    const EmulatorOutput out = Emulate(opt, nav_, ant, nullptr, t0_, t0_ + duration_s);
    std::map<SatId, std::vector<double>> m;
    for (const auto& ep : out.obs.epochs)
      for (const auto& so : ep.sats) m[so.sat].push_back(L1(so).cn0_dbhz);
    return m;
  };
  const auto in_time = cn0_series(o, 1.0);
  EmulatorOptions d = o;
  d.tracking.fading_speed_ref_mps = 2.0;
  d.tracking.fading_time_rate = 0.0;
  const auto in_distance = cn0_series(d, 2.0);
  const auto standing = cn0_series(d, 0.0);
  ASSERT_EQ(in_time.size(), in_distance.size());
  double change_in_time = 0.0;
  for (const auto& [sat, v] : in_time) {
    const auto& w = in_distance.at(sat);
    ASSERT_EQ(v.size(), w.size());
    for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], w[i], 1e-9);
    change_in_time = std::max(change_in_time, std::fabs(v.back() - v.front()));
    const auto& z = standing.at(sat);
    for (size_t i = 1; i < z.size(); ++i) EXPECT_EQ(z[i], z[0]);
  }
  EXPECT_GT(change_in_time, 1.0);  // the fading does change over 120 s in time
  // standing with time rate 0.5: the fading of half the time
  EmulatorOptions half = d;
  half.tracking.fading_time_rate = 0.5;
  const auto slow = cn0_series(half, 0.0, 240.0);
  for (const auto& [sat, z] : slow) {
    auto it = in_time.find(sat);
    if (it == in_time.end() || z.size() < 2 * it->second.size() - 1) continue;
    for (size_t i = 0; i < it->second.size(); ++i) EXPECT_NEAR(z[2 * i], it->second[i], 1e-9) << i;
  }
  // twice the speed over the same reference: the fading of twice the time
  const auto long_in_time = cn0_series(o, 1.0, 240.0);
  const auto fast = cn0_series(d, 4.0);
  for (const auto& [sat, w] : fast) {
    auto it = long_in_time.find(sat);
    if (it == long_in_time.end() || it->second.size() < 2 * w.size() - 1) continue;  // set or rose meanwhile
    for (size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(w[i], it->second[2 * i], 1e-9) << i;
  }
}

// The carrier loop sees C/N0 - motion_loss_db x min(1, speed / motion_loss_speed_mps): at
// 30 dB-Hz and a 25 dB-Hz phase threshold, a deficit of 7 dB takes every phase at 1 m/s, one of
// 4 dB none, and standing still none either; motion_lock_loss_hz loses the lock at any C/N0
// while moving, so the arcs are geometric with p = 1 - exp(-h dt).
TEST_F(EmulatorTest, MotionDeficitAndHazardOfTheCarrierLoop) {
  auto phase_share = [&](const EmulatorOptions& opt, double speed_mps, std::vector<int>* arcs) {
    const MovingAntenna ant(t0_, speed_mps);
    const EmulatorOutput out = Emulate(opt, nav_, ant, nullptr, t0_, t0_ + 3600.0);
    size_t n = 0, with = 0;
    for (const auto& ep : out.obs.epochs)
      for (const auto& so : ep.sats) {
        ++n;
        if (std::isfinite(L1(so).phase_cyc)) ++with;
      }
    if (arcs) *arcs = ClosedArcs(out);
    return double(with) / double(n);
  };
  EmulatorOptions o = ExactTracking(30.0);
  o.tracking.phase_min_cn0_dbhz = 25.0;
  o.tracking.motion_loss_db = 7.0;
  o.tracking.motion_loss_speed_mps = 1.0;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 0.0);
  EXPECT_EQ(phase_share(o, 0.0, nullptr), 1.0);
  o.tracking.motion_loss_db = 4.0;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 1.0);
  // half the deficit at half the speed: 9.8 dB x 0.5 = 4.9 dB keeps the phase, 10.2 x 0.5 does not
  o.tracking.motion_loss_db = 9.8;
  o.tracking.motion_loss_speed_mps = 2.0;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 1.0);
  o.tracking.motion_loss_db = 10.2;
  EXPECT_EQ(phase_share(o, 1.0, nullptr), 0.0);
  // the loss hazard sees the deficit too: at 30 dB-Hz with the hazard's midpoint at 26, moving
  // with a 7 dB deficit (23 dB-Hz for the loop, phase threshold off) loses the lock far more often
  EmulatorOptions z = ExactTracking(30.0);
  z.tracking.lock_loss_max_hz = 0.5;
  z.tracking.lock_loss_cn0_dbhz = 26.0;
  z.tracking.reacquire_min_s = z.tracking.reacquire_mean_s = 1.0;
  std::vector<int> standing_arcs, moving_arcs;
  phase_share(z, 0.0, &standing_arcs);
  z.tracking.motion_loss_db = 7.0;
  phase_share(z, 1.0, &moving_arcs);
  ASSERT_FALSE(moving_arcs.empty());
  // hazard 0.5 / (1 + e^2) = 0.060/s standing, 0.5 / (1 + e^-1.5) = 0.41/s moving
  EXPECT_NEAR(Mean(moving_arcs), 1.0 / (1.0 - std::exp(-0.5 / (1.0 + std::exp(-1.5)))), 0.3);
  EXPECT_GT(standing_arcs.empty() ? 1e9 : Mean(standing_arcs), 4.0 * Mean(moving_arcs));
  // the hazard at any C/N0
  EmulatorOptions h = ExactTracking(45.0);
  h.tracking.reacquire_min_s = h.tracking.reacquire_mean_s = 1.0;
  h.tracking.motion_lock_loss_hz = 0.3;
  h.tracking.motion_loss_speed_mps = 1.0;
  std::vector<int> arcs;
  phase_share(h, 1.0, &arcs);
  const double p = 1.0 - std::exp(-0.3);
  ASSERT_GT(arcs.size(), 3000u);
  EXPECT_NEAR(Mean(arcs), 1.0 / p, 0.05 / p);
  EXPECT_EQ(phase_share(h, 0.0, &arcs), 1.0);
  EXPECT_TRUE(arcs.empty());
}

// The half cycle is not resolved before half_cycle_min_s after the restart; with rate 1 it is
// resolved exactly then. With every span shifted and half_cycle_shift_lli, that epoch carries
// LLI bit 0 and the phase loses its half cycle there (the truth's offset goes 0.5 -> 0).
TEST_F(EmulatorTest, HalfCycleWaitsItsMinimumAndAFlaggedRemoval) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.half_cycle = true;
  o.tracking.half_cycle_rate = 1.0;
  o.tracking.half_cycle_min_s = 7.0;
  o.tracking.half_cycle_shift_probability = 1.0;
  o.tracking.half_cycle_shift_lli = true;
  const EmulatorOutput out = Run(o, 120.0);
  std::map<SatId, int> age;
  size_t removals = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const SignalObs& s = L1(ep.sats[i]);
      const SatTruth& st = out.truth[k].sats.at(i);
      auto it = age.find(ep.sats[i].sat);
      const int a = it == age.end() ? 0 : it->second + 1;  // epochs (s) since the lock
      age[ep.sats[i].sat] = a;
      if (it == age.end() || a == 0) {
        EXPECT_TRUE(s.phase_lli & kLliSlip);  // the lock itself
      }
      EXPECT_EQ(bool(s.phase_lli & kLliHalfCycle), a < 7) << "age " << a;
      EXPECT_EQ(st.half_cycle_offset_cyc, a < 7 ? 0.5 : 0.0);
      if (a == 7) {
        EXPECT_TRUE(s.phase_lli & kLliSlip);
        ++removals;
      } else if (a > 0) {
        EXPECT_FALSE(s.phase_lli & kLliSlip) << "age " << a;
      }
    }
  }
  EXPECT_GE(removals, 4u);
  // without the flag, the removal is silent
  o.tracking.half_cycle_shift_lli = false;
  const EmulatorOutput quiet = Run(o, 120.0);
  size_t flagged = 0;
  std::map<SatId, int> seen;
  for (const auto& ep : quiet.obs.epochs)
    for (const auto& so : ep.sats) {
      flagged += (L1(so).phase_lli & kLliSlip) ? 1 : 0;
      ++seen[so.sat];
    }
  EXPECT_EQ(flagged, seen.size());  // only each satellite's lock
}

TEST_F(EmulatorTest, ReacquisitionDelayIsTheMinimumPlusAnExponential) {
  EmulatorOptions o = ExactTracking(20.0);
  o.tracking.lock_loss_max_hz = 100.0;  // lost at once after every re-acquisition
  o.tracking.lock_loss_cn0_dbhz = 40.0;
  o.tracking.reacquire_min_s = 2.0;
  o.tracking.reacquire_mean_s = 5.0;
  const EmulatorOutput out = Run(o, 3600.0);
  // gaps of missing phase: delay d = 2 + Exp(3) s from the loss epoch; the
  // phase returns at the first epoch at or after it, so a gap lasts ceil(d)
  // epochs: E = 2 + E[ceil(Exp(3))] = 2 + 1 / (1 - exp(-1/3))
  std::map<SatId, int> run;
  std::vector<int> gaps;
  for (const auto& ep : out.obs.epochs)
    for (const auto& so : ep.sats) {
      int& r = run[so.sat];
      if (!std::isfinite(L1(so).phase_cyc)) {
        if (r >= 0) ++r;
      } else {
        if (r > 0) gaps.push_back(r);
        r = 0;
      }
    }
  ASSERT_GT(gaps.size(), 2000u);
  EXPECT_NEAR(Mean(gaps), 2.0 + 1.0 / (1.0 - std::exp(-1.0 / 3.0)), 0.15);
}

TEST_F(EmulatorTest, HalfCycleFlagAndShiftOfExactlyHalfALambda) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.half_cycle = true;
  o.tracking.half_cycle_rate = 0.25;
  o.tracking.half_cycle_shift_probability = 1.0;  // every flagged span is off by half a cycle
  const MovingAntenna ant(t0_, 1.0);
  const EmulatorOutput out = Run(o, 600.0);
  std::map<SatId, int> flagged;
  std::map<SatId, bool> cleared;
  int shifts = 0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& ep = out.obs.epochs[k];
    for (size_t i = 0; i < ep.sats.size(); ++i) {
      const SignalObs& s = L1(ep.sats[i]);
      const SatTruth& tr = out.truth[k].sats[i];
      const auto* eph = nav_.Find(ep.sats[i].sat, ep.t);
      const RangeSolution rs = SolveRange(*eph, ant.PositionEcef(ep.t), ep.t);
      const double expected = rs.range_m - kSpeedOfLight_mps * rs.sat.clock_s;
      const double offset_m = (s.phase_cyc - tr.ambiguity_cyc) * kLambdaL1_m - expected;
      const bool flag = (s.phase_lli & kLliHalfCycle) != 0;
      if (flag) {
        EXPECT_FALSE(cleared[ep.sats[i].sat]) << "the flag is only set from the (re-)acquisition on";
        ++flagged[ep.sats[i].sat];
        EXPECT_NEAR(offset_m, 0.5 * kLambdaL1_m, 1e-5);
        EXPECT_EQ(tr.half_cycle_offset_cyc, 0.5);
      } else {
        if (!cleared[ep.sats[i].sat]) ++shifts;
        cleared[ep.sats[i].sat] = true;
        EXPECT_NEAR(offset_m, 0.0, 1e-5);
      }
    }
  }
  EXPECT_GT(shifts, 4);
  // flagged epochs per satellite: geometric with mean 1 / rate
  double sum = 0;
  for (const auto& [sat, n] : flagged) sum += n;
  EXPECT_NEAR(sum / flagged.size(), 4.0, 2.5);
}

// The pull-in error of a fresh lock (TrackingOptions::pull_in_*), from two runs that differ only
// in it (its stream is drawn either way): the Doppler offset is minus the error f / lambda, with
// f = sigma exp(-age / settle) x and x a unit first-order Gauss-Markov process, so f divided by
// its envelope has unit variance at every age and the lag-1 correlation exp(-1 / tau) (Gelb,
// Applied Optimal Estimation, 1974, sec. 4.1: the process's conditional mean). The phase offset
// starts from 0 at each restart and grows by the trapezoid of f between epochs, which the
// Doppler offsets give independently. ADR resets at 0.1 per epoch give the many restarts.
TEST_F(EmulatorTest, PullInErrorOfAFreshLockHasItsEnvelopeAndCorrelation) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.adr_reset_rate = 0.1;
  const EmulatorOutput off = Run(o, 3600.0);
  o.tracking.pull_in_sigma_mps = 0.05;
  o.tracking.pull_in_tau_s = 1.25;
  o.tracking.pull_in_settle_s = 4.0;
  const EmulatorOutput on = Run(o, 3600.0);
  ASSERT_EQ(on.obs.epochs.size(), off.obs.epochs.size());
  std::map<int, std::vector<double>> x_by_age;            // f / (sigma envelope) per age
  std::vector<std::pair<double, double>> pairs;           // consecutive x of one arc
  std::map<SatId, std::tuple<int, double, double>> last;  // age, f and the phase offset
  double worst_phase = 0.0, worst_truth = 0.0;
  for (size_t k = 0; k < on.obs.epochs.size(); ++k) {
    const auto& a = on.obs.epochs[k];
    const auto& b = off.obs.epochs[k];
    ASSERT_EQ(a.sats.size(), b.sats.size());
    std::map<SatId, std::tuple<int, double, double>> now;
    for (size_t i = 0; i < a.sats.size(); ++i) {
      const SignalObs& sa = L1(a.sats[i]);
      const SignalObs& sb = L1(b.sats[i]);
      ASSERT_EQ(sa.phase_lli, sb.phase_lli);
      const double f = -(sa.doppler_hz - sb.doppler_hz) * kLambdaL1_m;
      const double dphi_m = (sa.phase_cyc - sb.phase_cyc) * kLambdaL1_m;
      worst_truth = std::max(worst_truth, std::fabs(dphi_m - on.truth[k].sats[i].pull_in_phase_m));
      auto it = last.find(a.sats[i].sat);
      int age = 0;
      if (sa.phase_lli & kLliSlip) {
        worst_phase = std::max(worst_phase, std::fabs(dphi_m));  // 0 at the restart
      } else if (it != last.end()) {
        age = std::get<0>(it->second) + 1;
        const double trapezoid = 0.5 * (std::get<1>(it->second) + f);
        worst_phase = std::max(worst_phase, std::fabs(dphi_m - std::get<2>(it->second) - trapezoid));
      } else {
        continue;
      }
      const double x = f / (0.05 * std::exp(-age / 4.0));
      x_by_age[age].push_back(x);
      // (up to 8 s, while the error stands well above the Doppler's numerical noise)
      if (age >= 1 && age <= 8) pairs.push_back({std::get<1>(it->second) / (0.05 * std::exp(-(age - 1) / 4.0)), x});
      now[a.sats[i].sat] = {age, f, dphi_m};
    }
    last = now;
  }
  EXPECT_LT(worst_truth, 1e-6) << "the truth's pull_in_phase_m is the phase offset";
  EXPECT_LT(worst_phase, 1e-6) << "the phase offset is the trapezoid of the Doppler's";
  for (int age : {0, 1, 2, 4}) {
    const auto& v = x_by_age[age];
    ASSERT_GT(v.size(), 2000u) << age;
    double ss = 0;
    for (double x : v) ss += x * x;
    // the standard error of an RMS over n normal samples is RMS / sqrt(2 n), under 2 %
    EXPECT_NEAR(std::sqrt(ss / v.size()), 1.0, 0.06) << "age " << age;
  }
  double sxy = 0, sxx = 0, syy = 0;
  for (const auto& [x, y] : pairs) sxy += x * y, sxx += x * x, syy += y * y;
  ASSERT_GT(pairs.size(), 5000u);
  EXPECT_NEAR(sxy / std::sqrt(sxx * syy), std::exp(-1.0 / 1.25), 0.04);
}

// TrackingOptions::phase_min_cn0_dbhz: with C/N0 from 25 dB-Hz at the horizon to 45 at the zenith
// and no noise, satellites rise through and set through a threshold of 35 dB-Hz over two hours.
// With a re-acquisition delay of exactly 1 s, which has passed long before a satellite comes back
// above, a phase is there exactly when its C/N0 is at or above the threshold: lost at once below it
// (a setting satellite), locked at the first epoch at or above it (a rising one).
TEST_F(EmulatorTest, NoPhaseLockBelowTheReceiversThreshold) {
  EmulatorOptions o = ExactTracking(40.0);
  o.cn0_zenith_dbhz = 45.0;
  o.cn0_horizon_dbhz = 25.0;
  o.tracking.phase_min_cn0_dbhz = 35.0;
  o.tracking.reacquire_min_s = o.tracking.reacquire_mean_s = 1.0;
  const EmulatorOutput out = Run(o, 7200.0);
  size_t mismatched = 0, losses = 0, gains = 0;
  std::map<SatId, bool> had;
  for (const auto& ep : out.obs.epochs) {
    std::map<SatId, bool> now;
    for (const auto& so : ep.sats) {
      const SignalObs& s = L1(so);
      const bool phase = std::isfinite(s.phase_cyc);
      EXPECT_TRUE(std::isfinite(s.pseudorange_m));
      if (phase != (s.cn0_dbhz >= 35.0)) ++mismatched;
      auto it = had.find(so.sat);
      if (it != had.end()) {
        losses += it->second && !phase;
        gains += !it->second && phase;
      }
      now[so.sat] = phase;
    }
    had = now;
  }
  EXPECT_EQ(mismatched, 0u);
  EXPECT_GT(losses, 2u) << "satellites setting through the threshold";
  EXPECT_GT(gains, 2u) << "satellites rising through it";
}

TEST_F(EmulatorTest, AdrResetsAndDutyCyclingGiveTheConfiguredArcsAndGaps) {
  {
    // resets only: after the first epoch each epoch resets with rate r, mean arc 1 / r
    EmulatorOptions o = ExactTracking(40.0);
    o.tracking.adr_reset_rate = 0.4;
    const std::vector<int> arcs = ClosedArcs(Run(o, 3600.0));
    ASSERT_GT(arcs.size(), 8000u);
    EXPECT_NEAR(Mean(arcs), 2.5, 0.08);
  }
  {
    // duty cycling only: phase missing on the share s of the epochs, every
    // satellite together, and the next phase restarts (LLI bit 0)
    EmulatorOptions o = ExactTracking(40.0);
    o.tracking.duty_cycle_off_share = 0.3;
    const EmulatorOutput out = Run(o, 3600.0);
    size_t off = 0;
    std::map<SatId, bool> was_off;
    for (const auto& ep : out.obs.epochs) {
      size_t missing = 0;
      for (const auto& so : ep.sats) {
        const bool miss = !std::isfinite(L1(so).phase_cyc);
        missing += miss;
        if (!miss && was_off[so.sat]) EXPECT_TRUE(L1(so).phase_lli & kLliSlip);
        was_off[so.sat] = miss;
      }
      EXPECT_TRUE(missing == 0 || missing == ep.sats.size());
      off += missing > 0;
    }
    EXPECT_NEAR(static_cast<double>(off) / out.obs.epochs.size(), 0.3, 0.03);
  }
}

TEST_F(EmulatorTest, ClockJumpsEnterCodeAndPhaseAlike) {
  EmulatorOptions o = ExactTracking(40.0);
  o.tracking.clock_jumps_per_hour = 360.0;  // one every 10 s
  o.tracking.clock_jump_max_s = 1e-3;
  const EmulatorOutput out = Run(o, 600.0);
  int jumps = 0;
  std::map<SatId, double> cmc0;
  for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
    const auto& tr = out.truth[k];
    EXPECT_EQ(tr.clock_bias_s, tr.clock_jump_s);  // the receiver clock model is off
    EXPECT_LE(std::fabs(tr.clock_jump_s - (k ? out.truth[k - 1].clock_jump_s : 0.0)), 1e-3);
    if (k > 0 && tr.clock_jump_s != out.truth[k - 1].clock_jump_s) ++jumps;
    for (const auto& so : out.obs.epochs[k].sats) {
      // code minus carrier stays constant across the jumps (no LLI: the phase is continuous)
      const double cmc = L1(so).pseudorange_m - L1(so).phase_cyc * kLambdaL1_m;
      auto it = cmc0.find(so.sat);
      if (it == cmc0.end()) cmc0[so.sat] = cmc;
      else EXPECT_NEAR(cmc, it->second, 1e-3);
    }
  }
  EXPECT_GT(jumps, 30);
  EXPECT_LT(jumps, 95);
}

// The tcxo_jumps class: the bias stays within +-1 ms, steps by exactly 1 ms,
// and code and phase step together (code minus carrier is continuous), as a
// u-blox receiver reports them; the Doppler does not step.
TEST_F(EmulatorTest, MillisecondClockJumpsEnterCodeAndPhaseAlike) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.receiver_clock.enabled = true;
  o.clock.SetClockClass(ClockClass::kTcxoJumps);
  o.clock.initial_bias_max_s = 1e-3;
  o.clock.initial_drift_sigma = 1e-5;  // 1 ms in 100 s at one sigma
  int jumps = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    o.seeds.base = seed;
    const EmulatorOutput out = Run(o, 600.0);
    std::map<SatId, double> cmc0;
    for (size_t k = 0; k < out.obs.epochs.size(); ++k) {
      const auto& tr = out.truth[k];
      EXPECT_LT(std::fabs(tr.clock_bias_s), 1e-3);
      if (k > 0 && std::fabs(tr.clock_bias_s - out.truth[k - 1].clock_bias_s) > 5e-4) {
        ++jumps;
        EXPECT_NEAR(std::fabs(tr.clock_bias_s - out.truth[k - 1].clock_bias_s - out.truth[k - 1].clock_drift), 1e-3, 1e-6);
      }
      for (const auto& so : out.obs.epochs[k].sats) {
        const double cmc = L1(so).pseudorange_m - L1(so).phase_cyc * kLambdaL1_m;
        auto it = cmc0.find(so.sat);
        if (it == cmc0.end()) {
          cmc0[so.sat] = cmc;
        } else {
          EXPECT_NEAR(cmc, it->second, 1e-3);
          EXPECT_EQ(L1(so).phase_lli & kLliSlip, 0);  // no loss of lock at a clock step
        }
      }
    }
  }
  EXPECT_GE(jumps, 4);
}

TEST_F(EmulatorTest, ProfilesAreDeterministicAndTheirStreamsIndependent) {
  for (const std::string& name : ReceiverProfileNames()) {
    SCOPED_TRACE(name);
    EmulatorOptions o;
    ASSERT_TRUE(ApplyReceiverProfile(name, &o));
    std::string why;
    ASSERT_TRUE(o.IsValid(&why)) << why;
    EXPECT_EQ(FormatRinexObs(Run(o, 300.0).obs), FormatRinexObs(Run(o, 300.0).obs));
  }
  // survey is the defaults, byte for byte
  EmulatorOptions survey;
  ASSERT_TRUE(ApplyReceiverProfile("survey", &survey));
  EXPECT_EQ(FormatRinexObs(Run(survey, 120.0).obs), FormatRinexObs(Run(EmulatorOptions(), 120.0).obs));
  EmulatorOptions bad;
  EXPECT_FALSE(ApplyReceiverProfile("m8t", &bad));
  // another half-cycle seed moves only the half-cycle flags and offsets, and the LLI bit 0
  // that ublox sets where a half cycle is removed (half_cycle_shift_lli)
  EmulatorOptions a;
  ApplyReceiverProfile("ublox", &a);
  EmulatorOptions b = a;
  b.seeds.overrides["half_cycle"] = 77;
  const EmulatorOutput x = Run(a, 300.0), y = Run(b, 300.0);
  ASSERT_EQ(x.obs.epochs.size(), y.obs.epochs.size());
  bool flags_differ = false;
  size_t removals_flagged = 0;
  std::map<SatId, int> prev_x, prev_y;  // the previous epoch's LLI of each run
  for (size_t k = 0; k < x.obs.epochs.size(); ++k) {
    ASSERT_EQ(x.obs.epochs[k].sats.size(), y.obs.epochs[k].sats.size());
    std::map<SatId, int> now_x, now_y;
    for (size_t i = 0; i < x.obs.epochs[k].sats.size(); ++i) {
      const SatId sat = x.obs.epochs[k].sats[i].sat;
      const SignalObs &p = L1(x.obs.epochs[k].sats[i]), &q = L1(y.obs.epochs[k].sats[i]);
      EXPECT_EQ(p.pseudorange_m, q.pseudorange_m);
      EXPECT_EQ(p.cn0_dbhz, q.cn0_dbhz);
      EXPECT_EQ(std::isfinite(p.phase_cyc), std::isfinite(q.phase_cyc));
      if ((p.phase_lli & kLliSlip) != (q.phase_lli & kLliSlip)) {
        // the run with the bit resolved its half cycle here: bit 1 set before, clear now
        const bool in_x = p.phase_lli & kLliSlip;
        const SignalObs& r = in_x ? p : q;
        const std::map<SatId, int>& before = in_x ? prev_x : prev_y;
        auto it = before.find(sat);
        ASSERT_NE(it, before.end());
        EXPECT_TRUE(it->second & kLliHalfCycle);
        EXPECT_FALSE(r.phase_lli & kLliHalfCycle);
        ++removals_flagged;
      }
      EXPECT_EQ(x.truth[k].sats[i].ambiguity_cyc, y.truth[k].sats[i].ambiguity_cyc);
      flags_differ |= (p.phase_lli & kLliHalfCycle) != (q.phase_lli & kLliHalfCycle);
      now_x[sat] = p.phase_lli;
      now_y[sat] = q.phase_lli;
    }
    prev_x.swap(now_x);
    prev_y.swap(now_y);
  }
  EXPECT_TRUE(flags_differ);
  EXPECT_GT(removals_flagged, 0u);
}

// The independent truth is what the emulator applies: its troposphere is
// Saastamoinen + GMF of the standard-atmosphere site, its ionosphere the TEC
// field drawn from the tec_waves stream (atmosphere_truth.h, tested against
// published values there), and neither is the estimator's model.
TEST_F(EmulatorTest, IndependentAtmosphereTruthIsApplied) {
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

// With a real navigation file (UrbanNav, 2019-04-28, GPS sets every 2 h) the
// nearest-set truth jumps where the set changes, the blended one does not: the
// third difference of the phase range at 1 s (a few 1e-5 m for a smooth
// orbit) across the set changes of 40 minutes.
TEST(EmulatorTruth, BlendedOrbitIsContinuousAcrossSetChangesOfARealNavFile) {
  const std::string path = gvo::testing::RealDataDir() + "/urbannav_hk_20190428_tst_m8t_vehicle/hksc1180.19n";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data not found at " << path << " (set GVO_REAL_DATA)";
  const NavData nav = ReadRinexNav(path);
  struct Static : AntennaTrajectory {
    Eigen::Vector3d r = GeodeticToEcef({DegToRad(22.30), DegToRad(114.18), 10.0});
    Eigen::Vector3d PositionEcef(const GpsTime&) const override { return r; }
    Eigen::Vector3d VelocityEcef(const GpsTime&) const override { return Eigen::Vector3d::Zero(); }
  } ant;
  const GpsTime t0 = GpsTime::FromCalendar({2019, 4, 28, 12, 40, 0.0});
  auto worst_third_difference = [&](OrbitTruth truth) {
    EmulatorOptions o;
    o.DisableAllErrors();
    o.use_galileo = false;
    o.orbit.enabled = true;  // the blend only: the residual processes at zero
    o.orbit_radial_sigma_m = o.orbit_along_sigma_m = o.orbit_cross_sigma_m = 0.0;
    o.orbit_truth = truth;
    const EmulatorOutput out = Emulate(o, nav, ant, nullptr, t0, t0 + 2400.0);
    std::map<SatId, std::vector<double>> range;
    for (const ObsEpoch& e : out.obs.epochs)
      for (const SatObs& s : e.sats) range[s.sat].push_back(s.signals.at(0).phase_cyc * kLambdaL1_m);
    double worst = 0.0;
    for (const auto& [sat, r] : range)
      for (size_t i = 3; i < r.size(); ++i) worst = std::max(worst, std::fabs(r[i] - 3 * r[i - 1] + 3 * r[i - 2] - r[i - 3]));
    return worst;
  };
  const double nearest = worst_third_difference(OrbitTruth::kNearestSet);
  const double blend = worst_third_difference(OrbitTruth::kBlend);
  EXPECT_GT(nearest, 0.05);
  EXPECT_LT(blend, 1e-3);
  std::printf("worst third difference of the phase range: nearest set %.3f m, blend %.2e m\n", nearest, blend);
}

TEST(EmulatorOptions, Validation) {
  EmulatorOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.mp_phase_alpha = 1.2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("mp_phase_alpha"), std::string::npos);
  o = EmulatorOptions();
  o.use_gps = o.use_galileo = false;
  EXPECT_FALSE(o.IsValid(&why));
  o = EmulatorOptions();
  o.dropouts = {{0.0, -1.0, 0}};
  EXPECT_FALSE(o.IsValid(&why));
}

}  // namespace
}  // namespace gvo::gnss
