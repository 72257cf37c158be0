// The simulation driver: the MuJoCo vehicle's truth, its optional RTK-like
// noise, static runs, and the checks made before any physics.
#include "tools/simulate/simulate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "sensors/camera/stereo_calib.h"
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

namespace gvo::tools {
namespace {

// camera.enabled: the stereo pair rendered at 16 Hz on the simulation clock
// from the recorded poses, written as the DATASET contract says; the same
// scenario writes the same bytes; the GNSS output does not change.
TEST_F(SimulateScratch, CameraWritesStereoFramesOnTheSimulationClock) {
  const std::string base =
      "vehicle: {dynamics: kinematic}\npath: {waypoints: [[0, 0], [0.8, 0]], speed_mps: 1.5, start_wait_s: 0.1, "
      "end_wait_s: 0.1}\ngnss: {constellations: [gps]}\n";
  const Scenario with = ParseScenario(base + "camera: {enabled: true}\n", "c.yaml", "");
  EXPECT_NEAR(with.vehicle.camera_fovy_deg, 51.937, 1e-3);  // 2 atan(tan(33 deg) x 384 / 512)
  const Simulation sim = RunSimulation(with);
  const size_t frames = static_cast<size_t>(std::floor(sim.duration_s * 16.0 + 1e-9)) + 1;
  ASSERT_EQ(sim.camera_times_s.size(), frames);
  DatasetWriteStats ws;
  try {
    WriteDataset(Path("ds"), sim, &ws);
  } catch (const camera::GlUnavailableError& e) {
    GTEST_SKIP() << "no offscreen GL context: " << e.what();
  }
  EXPECT_EQ(ws.stereo_frames, static_cast<long>(frames));
  std::printf("%zu stereo pairs: rendering %.2f s (%.1f pairs/s), PNG %.2f s\n", frames, ws.render_s,
              frames / ws.render_s, ws.png_s);
  char name[32];
  for (size_t k = 0; k < frames; ++k) {
    std::snprintf(name, sizeof(name), "%06zu.png", k);
    for (const char* side : {"left", "right"})
      ASSERT_TRUE(std::filesystem::exists(Path(std::string("ds/stereo/") + side + "/" + name))) << side << name;
  }
  std::snprintf(name, sizeof(name), "%06zu.png", frames);
  EXPECT_FALSE(std::filesystem::exists(Path(std::string("ds/stereo/left/") + name)));
  const cv::Mat img = cv::imread(Path("ds/stereo/left/000000.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.cols, 512);
  EXPECT_EQ(img.rows, 384);
  // frames.csv: the exposure times, 1/16 s apart from the scenario start
  const std::string csv = ReadFileOrThrow(Path("ds/stereo/frames.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,gps_week,tow_s");
  char row[64];
  std::snprintf(row, sizeof(row), "\n1,%d,%.4f\n", with.start.week(), with.start.tow_s() + 0.0625);
  EXPECT_NE(csv.find(row), std::string::npos) << csv.substr(0, 80);
  EXPECT_EQ(static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')), frames + 1);
  // calib.yaml and meta.yaml's T_cv: the left camera 0.35 m ahead, 0.12 m left and 1.45 m above v
  const camera::StereoCalibration calib = camera::ReadStereoCalibration(Path("ds/stereo/calib.yaml"));
  EXPECT_NEAR(calib.baseline_m, 0.24, 1e-12);
  EXPECT_LT((calib.T_cv.inverse().translation() - Eigen::Vector3d(0.35, 0.12, 1.45)).norm(), 1e-12);
  const std::string meta = ReadFileOrThrow(Path("ds/meta.yaml"));
  EXPECT_NE(meta.find("T_cv:\n    - [0, -1, 0, 0.12]\n    - [0, 0, -1, 1.45]\n    - [1, 0, 0, -0.35]\n"), std::string::npos)
      << meta;
  // the same scenario: the same bytes
  WriteDataset(Path("again"), sim);
  std::snprintf(name, sizeof(name), "%06zu.png", frames / 2);
  EXPECT_EQ(ReadFileOrThrow(Path(std::string("ds/stereo/right/") + name)),
            ReadFileOrThrow(Path(std::string("again/stereo/right/") + name)));
  // off (the default): no stereo/, no camera in meta.yaml, the same observations
  const Simulation off = RunSimulation(ParseScenario(base, "o.yaml", ""));
  WriteDataset(Path("off"), off);
  EXPECT_FALSE(std::filesystem::exists(Path("off/stereo")));
  EXPECT_EQ(ReadFileOrThrow(Path("off/meta.yaml")).find("camera:"), std::string::npos);
  EXPECT_EQ(ReadFileOrThrow(Path("off/gnss/obs.rnx")), ReadFileOrThrow(Path("ds/gnss/obs.rnx")));
  EXPECT_EQ(ReadFileOrThrow(Path("off/truth.csv")), ReadFileOrThrow(Path("ds/truth.csv")));
}

TEST(Simulate, CameraKeysAreChecked) {
  ExpectInputError([] { ParseScenario("camera: {enabled: true, fps: 16}\n", "k.yaml", ""); }, {"k.yaml", "camera.fps"});
  ExpectInputError([] { ParseScenario("camera: {rate_hz: 0}\n", "r.yaml", ""); }, {"r.yaml", "camera.rate_hz"});
  ExpectInputError([] { ParseScenario("camera: {hfov_deg: 200}\n", "h.yaml", ""); }, {"h.yaml", "camera.hfov_deg"});
  // disabled: the vehicle keeps its default camera, so old datasets stay byte-identical
  EXPECT_EQ(ParseScenario("camera: {hfov_deg: 90}\n", "d.yaml", "").vehicle.camera_fovy_deg, 51.94);
}

}  // namespace
}  // namespace gvo::tools

namespace gvo::tools {
namespace {

// camera.effects and camera.sun change the images (the streams' repeatability
// is image_effects_test's) and leave the geometry: the calibration is the same.
TEST_F(SimulateScratch, CameraEffectsAreSeededAndSwitchable) {
  const std::string base =
      "vehicle: {dynamics: kinematic}\npath: {waypoints: [[0, 0], [0.5, 0]], speed_mps: 1.0, start_wait_s: 0.05, "
      "end_wait_s: 0.05}\ngnss: {constellations: [gps]}\ncamera:\n  enabled: true\n";
  const std::string fx = base +
                         "  sun: true\n  effects: {noise: true, exposure: true, vignetting: true, motion_blur: true, "
                         "exposure_time_s: 0.02}\n";
  try {
    WriteDataset(Path("ideal"), RunSimulation(ParseScenario(base, "i.yaml", "")));
  } catch (const camera::GlUnavailableError& e) {
    GTEST_SKIP() << "no offscreen GL context: " << e.what();
  }
  WriteDataset(Path("fx"), RunSimulation(ParseScenario(fx, "f.yaml", "")));
  const std::string f = "/stereo/left/000008.png";
  EXPECT_NE(ReadFileOrThrow(Path("ideal" + f)), ReadFileOrThrow(Path("fx" + f)));
  EXPECT_EQ(ReadFileOrThrow(Path("ideal/stereo/calib.yaml")), ReadFileOrThrow(Path("fx/stereo/calib.yaml")));
  // vignetting darkens the corners against the centre
  const cv::Mat ideal = cv::imread(Path("ideal" + f), cv::IMREAD_GRAYSCALE), real = cv::imread(Path("fx" + f), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(ideal.empty());
  ASSERT_FALSE(real.empty());
  const cv::Rect corner(0, 0, 40, 40), centre(236, 20, 40, 40);  // both in the sky
  const double ratio_ideal = cv::mean(ideal(corner))[0] / cv::mean(ideal(centre))[0];
  const double ratio_real = cv::mean(real(corner))[0] / cv::mean(real(centre))[0];
  EXPECT_LT(ratio_real, ratio_ideal - 0.1);
  ExpectInputError([&] { ParseScenario(base + "  effects: {grain: true}\n", "e.yaml", ""); }, {"e.yaml", "camera.effects.grain"});
}

}  // namespace
}  // namespace gvo::tools
