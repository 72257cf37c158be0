// The simulation driver: the MuJoCo vehicle's truth, its optional RTK-like
// noise, static runs, and the checks made before any physics.
#include "tools/simulate.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

using gvo::testing::ExpectInputError;

const char* kDrive = "path: {waypoints: [[0, 0], [25, 0]], start_wait_s: 2, end_wait_s: 1}\ngnss: {constellations: [gps]}\n";

// truth.rtk_noise: positions carry 1 cm + 1 ppm of noise per axis (the paper's
// RTK logger: 1 cm + 1 ppm RMS), from their own seeded stream: the GNSS
// observations and the physics are untouched, the same seed repeats it and
// another seed changes it.
TEST(Simulate, RtkNoiseOnTruthHasItsStatedSize) {
  const Simulation exact = RunSimulation(ParseScenario(kDrive, "a.yaml", ""));
  const std::string noisy_text = std::string(kDrive) + "truth: {rtk_noise: true}\n";
  const Simulation noisy = RunSimulation(ParseScenario(noisy_text, "b.yaml", ""));
  const Simulation again = RunSimulation(ParseScenario(noisy_text, "c.yaml", ""));
  const Simulation other = RunSimulation(ParseScenario(noisy_text + "seed: 9\n", "d.yaml", ""));
  ASSERT_EQ(exact.truth.size(), noisy.truth.size());
  ASSERT_GT(exact.truth.size(), 100u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < exact.truth.size(); ++i) {
    const Eigen::Vector3d e = exact.frame.C_ge() * (noisy.truth[i].r_ve_ine - exact.truth[i].r_ve_ine);
    sum += e;
    sum2 += e.cwiseProduct(e);
    EXPECT_EQ(noisy.truth[i].r_ve_ine, again.truth[i].r_ve_ine);
    EXPECT_TRUE(noisy.truth[i].q_ev.coeffs() == exact.truth[i].q_ev.coeffs());
  }
  const double n = static_cast<double>(exact.truth.size());
  for (int k = 0; k < 3; ++k) {
    const double rms = std::sqrt(sum2[k] / n);
    EXPECT_GT(rms, 0.008) << "axis " << k;  // 1 cm + 1 ppm of under 30 m, within sampling (n > 100)
    EXPECT_LT(rms, 0.012) << "axis " << k;
    EXPECT_LT(std::fabs(sum[k] / n), 0.004) << "axis " << k;
  }
  EXPECT_NE(noisy.truth[10].r_ve_ine, other.truth[10].r_ve_ine);
  // the observations do not see the truth's noise
  ASSERT_EQ(exact.gnss.obs.epochs.size(), noisy.gnss.obs.epochs.size());
  EXPECT_EQ(exact.gnss.obs.epochs[20].sats.front().signals.front().phase_cyc,
            noisy.gnss.obs.epochs[20].sats.front().signals.front().phase_cyc);
}

// A static run in MuJoCo: the vehicle settles and stays put; the campus still
// blocks part of the sky.
TEST(Simulate, StaticVehicleStaysPutInMujoco) {
  const Simulation s =
      RunSimulation(ParseScenario("path: {type: static, duration_s: 30, heading_deg: 90}\n", "s.yaml", ""));
  ASSERT_TRUE(s.physics());
  EXPECT_TRUE(s.ugv.warnings.empty());
  const Eigen::Vector3d r0 = s.truth[8].r_ve_ine;  // after 2 s of settling
  double moved = 0.0;
  for (size_t i = 8; i < s.truth.size(); ++i) moved = std::max(moved, (s.truth[i].r_ve_ine - r0).norm());
  EXPECT_LT(moved, 0.005);
  EXPECT_NEAR(s.duration_s, 30.0, 0.01);
  EXPECT_GT(s.occlusion_rays, 0);
}

// Checked before any physics: a poses file cannot drive the MuJoCo vehicle.
TEST(Simulate, PosesFileNeedsTheKinematicPath) {
  ExpectInputError([] { RunSimulation(ParseScenario("path: {type: poses_file, poses_file: p.csv}\n", "p.yaml", "")); },
                   {"p.yaml", "poses_file", "vehicle.dynamics: kinematic"});
}

// A car on the kinematic path down an urban_canyon street: the world's
// buildings block the sky although there is no physics (fewer satellites
// than with world.kinematic_occlusion off); with the ublox profile blocked
// satellites come back by reflection (NLOS), never without a world; meta.yaml
// then lists the tracking streams' seeds and the NLOS count. Stops need the
// kinematic path.
class SimulateScratch : public gvo::testing::ScratchDirTest {};

TEST_F(SimulateScratch, KinematicCarInTheUrbanCanyonSeesNlos) {
  auto car = [](bool rays, const std::string& profile) {
    return std::string("world: {layout: urban_canyon, min_m: [-160, -120], max_m: [300, 220], terrain: {amplitude_m: 0}") +
           (rays ? "" : ", kinematic_occlusion: false") +
           "}\nvehicle: {dynamics: kinematic, lever_arm_m: [0.15, 0, 1.7]}\n"
           "path: {waypoints: [[-100, 0], [-12, 0], [130, 0]], speed_mps: 10, accel_mps2: 2, start_wait_s: 2,"
           " end_wait_s: 2, stops: [{waypoint: 1, wait_s: 5}]}\ngnss: {receiver_profile: " + profile + "}\n";
  };
  auto count = [](const Simulation& s, long* nlos) {
    long n = 0;
    *nlos = 0;
    for (const auto& e : s.gnss.truth)
      for (const auto& st : e.sats) {
        ++n;
        *nlos += st.nlos ? 1 : 0;
      }
    return n;
  };
  long nlos = 0;
  const long open = count(RunSimulation(ParseScenario(car(false, "survey"), "o.yaml", "")), &nlos);
  EXPECT_EQ(nlos, 0);
  const long survey = count(RunSimulation(ParseScenario(car(true, "survey"), "s.yaml", "")), &nlos);
  EXPECT_EQ(nlos, 0);
  EXPECT_LT(survey, open * 3 / 4);
  const Simulation ub = RunSimulation(ParseScenario(car(true, "ublox"), "u.yaml", ""));
  const long ublox = count(ub, &nlos);
  EXPECT_GT(nlos, 20);
  EXPECT_GT(ublox, survey);
  const long ub_open = count(RunSimulation(ParseScenario(car(false, "ublox"), "uo.yaml", "")), &nlos);
  EXPECT_GT(ub_open, 0);
  EXPECT_EQ(nlos, 0);
  const std::string dir = Path("d");
  WriteDataset(dir, ub);
  const std::string meta = ReadFileOrThrow(dir + "/meta.yaml");
  for (const char* key : {"  fading: ", "  loss_of_lock: ", "  half_cycle: ", "  undetected_slips: ", "  adr_resets: ",
                          "  duty_cycle: ", "  clock_jumps: ", "  nlos_satellite_epochs: "})
    EXPECT_NE(meta.find(key), std::string::npos) << key;
  ExpectInputError([] { RunSimulation(ParseScenario("path: {stops: [{waypoint: 1, wait_s: 3}]}\n", "m.yaml", "")); },
                   {"m.yaml", "path.stops", "vehicle.dynamics: kinematic"});
}

}  // namespace
}  // namespace gvo::tools
