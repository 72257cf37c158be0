// Stage "signal" (sensors/gnss/emulator/signal.h): the tracking loops' thermal-noise jitter
// against the values tabulated in docs/reference_values.md section 7, the noise the stage draws
// against the same values, the C/N0's shapes, and the fading in distance travelled.
#include "sensors/gnss/emulator/signal.h"

#include <cmath>
#include <map>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/wgs84.h"
#include "tests/sensors/gnss/emulator/fixture.h"

namespace gvo::gnss {
namespace {

using SignalTest = EmulatorTest;

// value rounds to the table's entry at the table's last digit (unit): e.g. 1.2577 with unit 1e-4
// holds for [1.25765, 1.25775].
void ExpectRoundsTo(double value, double table, double unit) {
  EXPECT_LE(std::fabs(value - table), 0.5 * unit) << value << " against the table's " << table;
}

// Kaplan and Hegarty (eds.), "Understanding GPS: Principles and Applications", 2nd ed., 2006,
// ch. 5 (Ward, Betz and Hegarty): PLL section 5.6.1.1, FLL section 5.6.2, DLL eq. (5.23); the
// numeric examples of docs/reference_values.md section 7, at C/N0 = 45 dB-Hz (31622.8 Hz)
// except the last DLL row (30 dB-Hz). The FLL row is F = 1; the DLL rows are the wide front
// end form (D >= pi Rc / Bfe), the one the emulator uses.
TEST(SignalJitter, TrackingLoopJitterIsKaplanAndHegartysTable) {
  const double c45 = emulator::DbToRatio(45.0), c30 = emulator::DbToRatio(30.0);
  ExpectRoundsTo(c45, 31622.8, 0.1);
  // PLL: Bn = 15 Hz, T = 1 ms -> 1.2577 deg = 0.665 mm at L1; Bn = 10 Hz, T = 20 ms -> 1.0193 deg
  const double pll_15 = emulator::PllJitterRad(15.0, 1e-3, c45);
  ExpectRoundsTo(RadToDeg(pll_15), 1.2577, 1e-4);
  ExpectRoundsTo(pll_15 / (2.0 * M_PI) * kLambdaL1_m * 1e3, 0.665, 1e-3);
  ExpectRoundsTo(RadToDeg(emulator::PllJitterRad(10.0, 20e-3, c45)), 1.0193, 1e-4);
  // FLL: Bn = 2 Hz, T = 5 ms, F = 1 -> 0.50788 Hz = 0.0966 m/s at L1
  const double fll = emulator::FllJitterHz(2.0, 5e-3, c45);
  ExpectRoundsTo(fll, 0.50788, 1e-5);
  ExpectRoundsTo(fll * kLambdaL1_m, 0.0966, 1e-4);
  EXPECT_EQ(emulator::FllJitterHz(2.0, 5e-3, c45, 1.0), fll);
  // F = 2 near threshold: sqrt(2) times
  EXPECT_NEAR(emulator::FllJitterHz(2.0, 5e-3, c45, 2.0), std::sqrt(2.0) * fll, 1e-12);
  // DLL: Bn = 1 Hz, T = 20 ms, D = 1 -> 3.9826e-3 chip = 1.167 m; D = 0.5 -> 2.8147e-3 chip =
  // 0.825 m; at 30 dB-Hz, D = 1 -> 2.3452e-2 chip = 6.87 m (1 chip = 293.05 m)
  ExpectRoundsTo(emulator::DllJitterChips(1.0, 1.0, 20e-3, c45), 3.9826e-3, 1e-7);
  ExpectRoundsTo(emulator::DllJitterChips(1.0, 1.0, 20e-3, c45) * kChipCa_m, 1.167, 1e-3);
  ExpectRoundsTo(emulator::DllJitterChips(1.0, 0.5, 20e-3, c45), 2.8147e-3, 1e-7);
  ExpectRoundsTo(emulator::DllJitterChips(1.0, 0.5, 20e-3, c45) * kChipCa_m, 0.825, 1e-3);
  ExpectRoundsTo(emulator::DllJitterChips(1.0, 1.0, 20e-3, c30), 2.3452e-2, 1e-6);
  ExpectRoundsTo(emulator::DllJitterChips(1.0, 1.0, 20e-3, c30) * kChipCa_m, 6.87, 1e-2);
  ExpectRoundsTo(kChipCa_m, 293.05, 1e-2);
}

// The noise the stage puts on the observations has those sigmas: at a C/N0 of exactly 45 dB-Hz
// (no C/N0 noise) its code, phase and Doppler noise are the stage's 2nd, 3rd and 4th normal
// draws times the table's jitter in metres and hertz.
TEST(SignalJitter, DrawnNoiseHasTheTablesSigmas) {
  struct Row {
    double dll_hz, spacing, pll_hz, fll_hz, t_s;
  };
  EmulatorOptions o;
  o.cn0_zenith_dbhz = o.cn0_horizon_dbhz = 45.0;
  o.cn0_sigma_db = 0.0;
  auto draw = [&](const Row& r, double* normals) {
    o.dll_bandwidth_hz = r.dll_hz;
    o.correlator_spacing_chips = r.spacing;
    o.pll_bandwidth_hz = r.pll_hz;
    o.fll_bandwidth_hz = r.fll_hz;
    o.integration_time_s = r.t_s;
    emulator::SignalState st;
    st.noise = Rng(99);
    Rng copy = st.noise;
    for (int i = 0; i < 4; ++i) normals[i] = copy.Normal();
    return emulator::Signal(o, DegToRad(40.0), false, 0.0, &st);
  };
  double n[4];
  emulator::SignalTerms s = draw({1.0, 1.0, 15.0, 2.0, 1e-3}, n);
  EXPECT_EQ(s.cn0_dbhz, 45.0);
  ExpectRoundsTo(s.phase_m / n[2] * 1e3, 0.665, 1e-3);  // PLL 15 Hz, 1 ms: mm
  s = draw({1.0, 1.0, 15.0, 2.0, 5e-3}, n);
  ExpectRoundsTo(s.doppler_hz / n[3], 0.50788, 1e-5);  // FLL 2 Hz, 5 ms: Hz
  s = draw({1.0, 1.0, 10.0, 2.0, 20e-3}, n);
  ExpectRoundsTo(s.code_m / n[1], 1.167, 1e-3);  // DLL 1 Hz, D = 1, 20 ms: m
  ExpectRoundsTo(RadToDeg(s.phase_m / n[2] / kLambdaL1_m * 2.0 * M_PI), 1.0193, 1e-4);  // PLL 10 Hz, 20 ms
  s = draw({1.0, 0.5, 10.0, 2.0, 20e-3}, n);
  ExpectRoundsTo(s.code_m / n[1], 0.825, 1e-3);  // D = 0.5
}

// C/N0: the survey shape horizon + (zenith - horizon) sqrt(sin el), the tracking model's linear
// shape zenith - (zenith - horizon)(1 - sin el), an NLOS signal reflection_loss_db lower; below
// min_cn0_dbhz the signal is lost (with the noise model on).
TEST(SignalCn0, ShapesOfTheSurveyAndTheTrackingModel) {
  EmulatorOptions o;
  o.cn0_sigma_db = 0.0;
  o.cn0_zenith_dbhz = 50.0;
  o.cn0_horizon_dbhz = 30.0;
  emulator::SignalState st;
  const double el = DegToRad(30.0);
  EXPECT_NEAR(emulator::Signal(o, el, false, 0.0, &st).cn0_dbhz, 30.0 + 20.0 * std::sqrt(std::sin(el)), 1e-12);
  EXPECT_NEAR(emulator::Signal(o, M_PI / 2, false, 0.0, &st).cn0_dbhz, 50.0, 1e-12);
  EXPECT_NEAR(emulator::Signal(o, 0.0, false, 0.0, &st).cn0_dbhz, 30.0, 1e-12);
  o.nlos.reflection_loss_db = 8.0;
  EXPECT_NEAR(emulator::Signal(o, el, true, 0.0, &st).cn0_dbhz, 22.0 + 20.0 * std::sqrt(std::sin(el)), 1e-12);
  o.tracking.enabled = true;  // an empty fading process: none
  EXPECT_NEAR(emulator::Signal(o, el, false, 0.0, &st).cn0_dbhz, 50.0 - 20.0 * (1.0 - std::sin(el)), 1e-12);
  EXPECT_TRUE(emulator::Trackable(o, o.min_cn0_dbhz));
  EXPECT_FALSE(emulator::Trackable(o, o.min_cn0_dbhz - 0.01));
  o.noise.enabled = false;
  EXPECT_TRUE(emulator::Trackable(o, o.min_cn0_dbhz - 0.01));
  const emulator::SignalTerms quiet = emulator::Signal(o, el, false, 0.0, &st);
  EXPECT_EQ(quiet.code_m, 0.0);
  EXPECT_EQ(quiet.phase_m, 0.0);
  EXPECT_EQ(quiet.doppler_hz, 0.0);
}

// The cabin's loss by the direction in the vehicle's frame: a car at Toronto heading 30 deg
// east of north (the vehicle's x axis), lines of sight built from their azimuth (from the
// forward axis, positive to the left) and elevation in that frame, and taken to ECEF through the
// local ENU frame: windshield (within 70 deg of the axis, up to 75 deg), the other windows (up
// to 40 deg), the roof above them.
TEST(SignalCabin, TheRoofAboveTheWindowsTheGlassBelow) {
  CabinOptions c;
  c.roof_loss_db = 30.0;
  c.glass_loss_db = 1.0;
  c.windshield_half_width_deg = 70.0;
  c.windshield_top_deg = 75.0;
  c.window_top_deg = 40.0;
  const LocalFrame frame({DegToRad(43.782), DegToRad(-79.466), 150.0});
  const double heading = DegToRad(30.0);  // from north towards east
  // the vehicle's axes in ENU: forward, left, up
  const Eigen::Vector3d fwd(std::sin(heading), std::cos(heading), 0.0), up(0.0, 0.0, 1.0);
  const Eigen::Vector3d left = up.cross(fwd);
  Eigen::Matrix3d C_gv;
  C_gv << fwd, left, up;
  const Eigen::Matrix3d C_ev = frame.C_ge().transpose() * C_gv;
  auto loss = [&](double az_deg, double el_deg) {
    const double az = DegToRad(az_deg), el = DegToRad(el_deg);
    const Eigen::Vector3d u_g = std::cos(el) * (std::cos(az) * fwd + std::sin(az) * left) + std::sin(el) * up;
    return emulator::CabinLossDb(c, C_ev, frame.C_ge().transpose() * u_g);
  };
  EXPECT_EQ(loss(0.0, 10.0), 1.0);     // straight ahead, low
  EXPECT_EQ(loss(60.0, 70.0), 1.0);    // windshield, high on the left
  EXPECT_EQ(loss(-69.0, 74.0), 1.0);   // its right edge
  EXPECT_EQ(loss(0.0, 80.0), 30.0);    // above the windshield
  EXPECT_EQ(loss(100.0, 50.0), 30.0);  // beside the car, above the window
  EXPECT_EQ(loss(100.0, 30.0), 1.0);   // through the side window
  EXPECT_EQ(loss(180.0, 39.0), 1.0);   // the rear window
  EXPECT_EQ(loss(180.0, 60.0), 30.0);  // the roof behind
  EXPECT_EQ(emulator::CabinLossDb(CabinOptions{}, C_ev, frame.C_ge().transpose() * up), 0.0);  // no cabin
  // the signal stage takes the loss off the C/N0
  EmulatorOptions o;
  o.cn0_zenith_dbhz = o.cn0_horizon_dbhz = 40.0;
  o.noise.enabled = false;
  emulator::SignalState st;
  EXPECT_EQ(emulator::Signal(o, DegToRad(80.0), false, 0.0, &st, 1.0, 30.0).cn0_dbhz, 10.0);
}

// A static antenna whose vehicle faces a fixed yaw (its x axis yaw_rad counter-clockwise from
// east).
class YawedAntenna : public AntennaTrajectory {
 public:
  explicit YawedAntenna(double yaw_rad) : frame_({DegToRad(43.782), DegToRad(-79.466), 150.0}), yaw_(yaw_rad) {}
  Eigen::Vector3d PositionEcef(const GpsTime&) const override { return frame_.EcefFromEnu(Eigen::Vector3d::Zero()); }
  Eigen::Vector3d VelocityEcef(const GpsTime&) const override { return Eigen::Vector3d::Zero(); }
  bool AttitudeEcef(const GpsTime&, Eigen::Matrix3d* C) const override {
    *C = frame_.C_ge().transpose() * Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return true;
  }

 private:
  LocalFrame frame_;
  double yaw_;
};

// The emulator takes the cabin's loss along each satellite's line of sight in the vehicle's
// frame: a windshield over the whole front half (no other windows), the roof 30 dB. A car facing
// east sees the satellites of the eastern sky (azimuth 0-180 deg from north, from the truth)
// through the glass and the others through the roof; facing west, the reverse.
TEST_F(SignalTest, TheEmulatorTakesTheCabinsLossInTheVehiclesFrame) {
  EmulatorOptions o;
  o.DisableAllErrors();
  o.cn0_zenith_dbhz = o.cn0_horizon_dbhz = 40.0;
  o.cabin.roof_loss_db = 30.0;
  o.cabin.windshield_half_width_deg = 90.0;
  o.cabin.windshield_top_deg = 90.0;
  o.cabin.window_top_deg = -90.0;
  const YawedAntenna east(0.0), west(M_PI);
  const EmulatorOutput e = Emulate(o, nav_, east, nullptr, t0_, t0_ + 600.0);
  const EmulatorOutput w = Emulate(o, nav_, west, nullptr, t0_, t0_ + 600.0);
  ASSERT_EQ(e.obs.epochs.size(), w.obs.epochs.size());
  int eastern = 0, western = 0;
  for (size_t k = 0; k < e.obs.epochs.size(); ++k) {
    ASSERT_EQ(e.obs.epochs[k].sats.size(), w.obs.epochs[k].sats.size());
    for (size_t i = 0; i < e.obs.epochs[k].sats.size(); ++i) {
      const double az = std::fmod(RadToDeg(e.truth[k].sats[i].az_rad) + 360.0, 360.0);
      if (std::fabs(az) < 1e-3 || std::fabs(az - 180.0) < 1e-3) continue;
      const bool east_half = az < 180.0;
      EXPECT_NEAR(L1(e.obs.epochs[k].sats[i]).cn0_dbhz, east_half ? 40.0 : 10.0, 1e-9) << "az " << az;
      EXPECT_NEAR(L1(w.obs.epochs[k].sats[i]).cn0_dbhz, east_half ? 10.0 : 40.0, 1e-9) << "az " << az;
      (east_half ? eastern : western) += 1;
    }
  }
  EXPECT_GT(eastern, 500);
  EXPECT_GT(western, 500);
  // without an attitude (a StaticAntenna) there is no cabin
  const StaticAntenna plain(YawedAntenna(0.0).PositionEcef(t0_));
  for (const auto& ep : Emulate(o, nav_, plain, nullptr, t0_, t0_ + 60.0).obs.epochs)
    for (const auto& so : ep.sats) EXPECT_NEAR(L1(so).cn0_dbhz, 40.0, 1e-9);
}

// With fading_speed_ref_mps the fading runs in fading_time_rate t + distance / speed_ref: a
// run at 2 m/s with speed_ref 2 (time rate 0) sees exactly the fading that a run in time sees
// at 1 m/s, and a standing antenna with time rate 0 sees none change.
TEST_F(SignalTest, FadingRunsInDistanceTravelled) {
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

}  // namespace
}  // namespace gvo::gnss
