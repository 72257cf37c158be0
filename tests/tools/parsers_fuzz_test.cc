// Seeded mutation fuzzing of every text parser in sim/ and tools/, and of the
// TLE parser: each mutated input must parse (and then satisfy the parser's
// contract) or throw gvo::InputError. Any other exception, a crash or a hang
// (an input taking longer than kHangSeconds) fails. Deterministic: fixed
// seeds and iteration counts.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <typeinfo>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <zlib.h>

#include "sensors/camera/stereo_calib.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/png_io.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/constellation.h"
#include "sim/path_trajectory.h"
#include "tests/testing/fuzz_mutator.h"
#include "tools/batch/compare.h"
#include "tools/batch/jobs.h"
#include "tools/batch/sweep.h"
#include "tools/config/scenario.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/eval/evaluate.h"
#include "tools/eval/trajectory_file.h"
#include "tools/tune/tune.h"

namespace gvo {
namespace {

namespace fs = std::filesystem;

constexpr double kHangSeconds = 10.0;

// Aborts the process, printing the input, if one input runs too long.
class Watchdog {
 public:
  Watchdog() : thread_([this] { Run(); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void Arm(const char* parser, const std::string* input) {
    std::lock_guard<std::mutex> lock(mu_);
    parser_ = parser;
    input_ = input;
    since_ = std::chrono::steady_clock::now();
  }
  void Disarm() {
    std::lock_guard<std::mutex> lock(mu_);
    input_ = nullptr;
  }

 private:
  void Run() {
    std::unique_lock<std::mutex> lock(mu_);
    while (!stop_) {
      cv_.wait_for(lock, std::chrono::milliseconds(100));
      if (input_ && std::chrono::duration<double>(std::chrono::steady_clock::now() - since_).count() > kHangSeconds) {
        std::fprintf(stderr, "parsers_fuzz_test: %s hangs (> %.0f s) on:\n%s\n", parser_, kHangSeconds,
                     testing::Escape(*input_).c_str());
        std::abort();
      }
    }
  }
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  const char* parser_ = "";
  const std::string* input_ = nullptr;
  std::chrono::steady_clock::time_point since_;
  std::thread thread_;  // last: starts once the members above exist
};

// Thrown by a check on a successful parse: the parser accepted an input but
// returned something that breaks its contract.
struct ContractBroken : std::logic_error {
  using std::logic_error::logic_error;
};
void Require(bool ok, const std::string& what) {
  if (!ok) throw ContractBroken(what);
}

struct Outcome {
  int parsed = 0, rejected = 0, failures = 0;
};

// Feeds `iterations` mutants of the corpus to `parse`. min_parsed: how many must still parse
// (default 1 in 50; formats with checksums keep fewer).
Outcome Fuzz(const char* name, const std::vector<std::string>& corpus, int iterations, uint64_t seed,
             const std::function<void(const std::string&)>& parse, int min_parsed = -1) {
  // every seed input parses as it is
  for (const auto& c : corpus) {
    try {
      parse(c);
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": a corpus input does not parse: " << e.what() << "\n" << testing::Escape(c);
    }
  }
  Watchdog watchdog;
  Rng rng(seed);
  Outcome out;
  for (int i = 0; i < iterations && out.failures < 5; ++i) {
    const std::string& base = corpus[static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(corpus.size()) - 1))];
    const std::string& donor = corpus[static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(corpus.size()) - 1))];
    std::string input = testing::Mutate(base, rng, &donor);
    if (rng.Uniform() < 0.25) input = testing::Mutate(input, rng, &donor);  // stacked edits
    watchdog.Arm(name, &input);
    try {
      parse(input);
      ++out.parsed;
    } catch (const InputError& e) {
      ++out.rejected;
      const std::string what = e.what();
      if (what.empty()) {
        ++out.failures;
        ADD_FAILURE() << name << " iteration " << i << ": an InputError without a message\n" << testing::Escape(input);
      }
    } catch (const std::exception& e) {
      ++out.failures;
      ADD_FAILURE() << name << " iteration " << i << ": " << typeid(e).name() << ": " << e.what() << "\ninput:\n"
                    << testing::Escape(input);
    } catch (...) {
      ++out.failures;
      ADD_FAILURE() << name << " iteration " << i << ": a non-std exception\ninput:\n" << testing::Escape(input);
    }
    watchdog.Disarm();
  }
  std::printf("%s: %d parsed, %d rejected with InputError\n", name, out.parsed, out.rejected);
  // the mutants exercise both sides: some still parse, many are rejected
  EXPECT_GT(out.parsed, min_parsed >= 0 ? min_parsed : iterations / 50) << name;
  EXPECT_GT(out.rejected, iterations / 5) << name;
  return out;
}

// A scratch folder for the files that the file-reading parsers need.
class ParsersFuzz : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gvo_parsers_fuzz." + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string WriteFile(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    return path;
  }
  fs::path dir_;
};

bool Finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

void CheckTrajectory(const sim::PathTrajectory& p) {
  Require(std::isfinite(p.duration_s()) && p.duration_s() >= 0.0, "duration is not finite");
  Require(std::isfinite(p.path_length_m()) && p.path_length_m() >= 0.0, "path length is not finite");
  for (double f : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    const double t = f * p.duration_s();
    const sim::VehiclePose pose = p.PoseAt(t);
    Require(Finite(pose.r_vg_ing) && Finite(pose.C_gv), "pose is not finite at t = " + std::to_string(t));
    Require((pose.C_gv.transpose() * pose.C_gv - Eigen::Matrix3d::Identity()).norm() < 1e-6,
            "C_gv is not a rotation at t = " + std::to_string(t));
    Require(Finite(p.VelocityIng(t)), "velocity is not finite at t = " + std::to_string(t));
  }
}

const char* const kEveryKeyScenario = R"(name: fuzz
seed: 42
world:
  origin: {lat_deg: -33.5, lon_deg: 151.25, h_m: 25.5}
vehicle:
  lever_arm_m: [0.1, -0.2, 1.5]
path:
  type: waypoints
  waypoints: [[0, 0], [10, 0, 2], [10, 10, 4.5], [30, 12], [30, 40, 1]]
  speed_mps: 2.5
  accel_mps2: 0.75
  turn_radius_m: 4
  start_wait_s: 12
  end_wait_s: 7
gnss:
  start: "2021-02-28 23:59:30.5"
  nav_file: nav/brdc.rnx
  interval_s: 0.5
  elevation_mask_deg: 15
  constellations: [galileo, gps]
  errors:
    all_enabled: false
    receiver_clock: {enabled: true, scale: 2, h0: 1e-19, hm2: 3e-21, initial_bias_max_s: 1e-4,
                     initial_drift_sigma: 2e-8, millisecond_jumps: true, class: tcxo_jumps,
                     steering_time_constant_s: 20}
    orbit: {enabled: true, scale: 0.5, radial_sigma_m: 0.1, along_sigma_m: 0.2, cross_sigma_m: 0.3,
            truth: blend}
    satellite_clock: {scale: 3, sigma_m: 0.7}
    troposphere: {enabled: true, wet_residual_sigma_m: 0.05, truth: saastamoinen_gmf, relative_humidity: 0.5}
    ionosphere: {enabled: true, residual_fraction: 0.25, residual_sat_fraction: 0.05, truth: tec_field,
                  vtec_day_tecu: 25, vtec_night_tecu: 5, peak_local_time_h: 13, shell_height_km: 400,
                  tid_fraction: 0.05}
    multipath: {enabled: true, code_sigma_m: 1.2, phase_alpha: 0.5, elevation_scale_deg: 15,
                reflector_height_m: 2.5, period_min_s: 30, period_max_s: 200}
    noise: {enabled: true, cn0_zenith_dbhz: 50, cn0_horizon_dbhz: 30, cn0_sigma_db: 2,
            dll_bandwidth_hz: 1, correlator_spacing_chips: 0.2, pll_bandwidth_hz: 15,
            fll_bandwidth_hz: 5, integration_time_s: 0.01}
    cycle_slips: {enabled: true, per_hour: 2, weak_cn0_dbhz: 34, min_cn0_dbhz: 26}
  occlusion:
    sectors:
      - {az_min_deg: 350, az_max_deg: 20, el_max_deg: 40}
      - {az_min_deg: 90, az_max_deg: 180, el_max_deg: 90}
  dropouts:
    - {start_s: 60, duration_s: 10, keep: 3}
  seeds: {noise: 7, ambiguity: 18446744073709551615}
truth:
  rate_hz: 10
)";

TEST_F(ParsersFuzz, ParseScenario) {
  std::vector<std::string> corpus = {
      ReadFileOrThrow(GVO_SOURCE_DIR "/scenarios/default.yaml"), kEveryKeyScenario,
      "name: still\npath:\n  type: static\n  duration_s: 600\n  heading_deg: 45\ngnss:\n  start: \"2020-12-01 "
      "14:00:00\"\n  constellations: [gps]\n",
      "path: {type: poses_file, poses_file: poses.csv}\ngnss: {tle_file: ../t.txt, seeds: {orbit: 3}}\n",
      "# block style lists\npath:\n  waypoints:\n    - [0, 0]\n    - [5, 5, 1]\n    - [10, 0]\n  turn_radius_m: "
      "0\ngnss:\n  dropouts:\n    - start_s: 1\n      duration_s: 2\n      keep: 0\n",
      // the MuJoCo world, the vehicle and gvo run's sections
      "world:\n  layout: open\n  min_m: [-50, -50]\n  max_m: [50, 60]\n  surface: grass\n  terrain: {amplitude_m: 0.5, "
      "wavelength_m: 40, cell_m: 2}\n  patches:\n    - {min_m: [0, 0], max_m: [10, 20], surface: snow_grass}\n  "
      "buildings:\n    - {centre_m: [30, 30], size_m: [10, 8, 12], yaw_deg: 20}\nvehicle:\n  dynamics: mujoco\n  "
      "mass_kg: 800\n  wheel_kv: 2000\n  follower: {lookahead_m: 2, skid_factor: 1.8}\nestimators: [spp, {method: tdcp, "
      "label: t2, params: {tdcp: {window_s: 5}}}]\nevaluation: {segment_lengths_m: [50, 250], segment_spacing_m: 50}\n",
      // gates (tools/eval/gates.h) and the in-memory camera
      "camera: {enabled: true, in_memory: true}\nestimators: [tdcp, vo]\nevaluation: {segment_lengths_m: [10, 50]}\n"
      "gates:\n  tdcp: {drift_50m_mean_m: 0.2, final_drift_m: 1, ape_rmse_m: 3}\n  vo: {drift_10m_max_m: 0.5, "
      "drift_10m_mean_pct: 2}\n"};
  const Outcome o = Fuzz("ParseScenario", corpus, 12000, 20201201, [](const std::string& text) {
    const tools::Scenario s = tools::ParseScenario(text, "fuzz.yaml", "/base");
    std::string why;
    Require(s.emulator.IsValid(&why), "accepted emulator options that are not valid: " + why);
    Require(s.path.IsValid(&why), "accepted path options that are not valid: " + why);
    Require(std::isfinite(s.origin.lat_rad) && std::isfinite(s.origin.lon_rad) && std::isfinite(s.origin.h_m),
            "origin is not finite");
    Require(Finite(s.vehicle.r_rv_inv), "lever arm is not finite");
    Require(std::isfinite(s.start.tow_s()) && s.start.tow_s() >= 0.0 && s.start.tow_s() < 604800.0,
            "start time is not a valid GPS time");
    Require(s.truth_rate_hz >= 0.1 && s.truth_rate_hz <= 1000.0, "truth rate out of range");
    Require(s.world.IsValid(&why), "accepted world options that are not valid: " + why);
    Require(s.vehicle.IsValid(&why), "accepted vehicle options that are not valid: " + why);
    Require(s.ugv.IsValid(&why), "accepted physics options that are not valid: " + why);
    Require(!s.estimators.empty(), "no estimators");
    if (s.path.type != sim::PathOptions::Type::kPosesFile) CheckTrajectory(sim::PathTrajectory(s.path));
  });
  EXPECT_EQ(o.failures, 0);
}

TEST_F(ParsersFuzz, ParseTuneSpace) {
  // scenarios resolve against the source tree; base_params against the scratch folder
  const std::string base = WriteFile("base.yaml", "tdcp: {robust_k: 3}\n");
  const std::vector<std::string> corpus = {
      "scenarios: [scenarios/paper/comparison]\ntrain_seeds: [1, 2]\nheldout_seeds: [3]\nmethod: tdcp\n"
      "objective: {length_m: 50, worst_weight: 0.2}\nsearch: {methods: [coordinate, grid, random], budget: 64, "
      "seed: 4, threads: 2, sensitivity_points: 5}\nparameters:\n  - {key: tdcp.robust_k, range: [0.5, 8], log: "
      "true}\n  - {name: nhc, keys: [tdcp.nhc_sigma_y_mps, tdcp.nhc_sigma_z_mps], range: [0.01, 1]}\n"
      "  - {key: 'tdcp.qc[0]', grid: [0.1, 1, 10]}\n  - {key: tdcp.window_s, range: [3, 30], integer: true}\n"
      "  - {key: tdcp.robust, grid: [dcs, cauchy]}\n",
      "scenarios: scenarios/default.yaml\ntrain_seeds: [7]\nbase_params: " + base +
          "\nparameters:\n  - key: tdcp.tdcp_sigma_m\n    grid: [0.01, 0.03]\n",
      "scenarios: [scenarios/paper/comparison/comparison_1.yaml]\ntrain_seeds: [1]\nmethod: vo\n"
      "search: {methods: [coordinate], budget: 21, sensitivity_points: 0}\nparameters:\n"
      "  - {key: vo.frontend.max_features, range: [100, 500], integer: true}\n"
      "  - {name: qc_rp, keys: ['vo.qc[3]', 'vo.qc[4]'], range: [0.005, 0.5], log: true}\n"
      "  - {key: vo.window_keyframes, grid: [4, 8]}\n"};
  const Outcome o = Fuzz("ParseTuneSpace", corpus, 3000, 20261216, [](const std::string& text) {
    const tools::TuneSpace s = tools::ParseTuneSpace(text, "fuzz_space.yaml", GVO_SOURCE_DIR);
    std::string why;
    Require(s.objective.IsValid(&why), "accepted an objective that is not valid: " + why);
    Require(s.search.IsValid(&why), "accepted a search that is not valid: " + why);
    Require(!s.scenario_files.empty() && !s.train_seeds.empty() && !s.parameters.empty(), "empty sweep accepted");
    for (uint64_t h : s.heldout_seeds)
      Require(std::find(s.train_seeds.begin(), s.train_seeds.end(), h) == s.train_seeds.end(),
              "a held-out seed is a train seed");
    for (const auto& p : s.parameters) {
      Require(!p.keys.empty(), "a parameter without keys");
      Require(p.is_range() ? (p.lo < p.hi && (!p.log || p.lo > 0.0)) : !p.grid.empty(), "a bad range or grid");
    }
    // the base point builds valid params
    const tools::EstimatorParams e = tools::CandidateParams(s, tools::BasePoint(s));
    Require(e.tdcp.IsValid(&why), "base point params not valid: " + why);
  });
  EXPECT_EQ(o.failures, 0);
}

TEST_F(ParsersFuzz, ParseTleSet) {
  // a few satellites of the shipped set: the comments, three GPS and two Galileo satellites
  std::istringstream in(ReadFileOrThrow(GVO_SOURCE_DIR "/scenarios/data/gnss_tle_20201201.txt"));
  std::string line, comments, gps, galileo;
  int gps_lines = 0, galileo_lines = 0, pending = 0;
  std::string* into = nullptr;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      comments += line + "\n";
      continue;
    }
    if (pending == 0) {
      into = nullptr;
      if (line[0] == 'G' && gps_lines < 9) into = &gps, gps_lines += 3;
      if (line[0] == 'E' && galileo_lines < 6) into = &galileo, galileo_lines += 3;
      pending = 3;
    }
    if (into) *into += line + "\n";
    --pending;
  }
  ASSERT_EQ(gps_lines, 9);
  ASSERT_EQ(galileo_lines, 6);
  const std::vector<std::string> corpus = {comments + gps, gps + galileo, galileo, comments + gps + galileo};
  const Outcome o = Fuzz("ParseTleSet", corpus, 30000, 1, [](const std::string& text) {
    const auto tles = gnss::ParseTleSet(text, "fuzz_tle.txt");
    Require(!tles.empty(), "parsed no satellites without an error");
    for (const auto& t : tles) {
      Require(std::isfinite(t.eccentricity) && t.eccentricity >= 0.0 && t.eccentricity < 0.5,
              "eccentricity out of range");
      for (double a : {t.inclination_rad, t.raan_rad, t.arg_perigee_rad, t.mean_anomaly_rad})
        Require(std::isfinite(a) && a >= 0.0 && a <= 2.0 * 3.14159265358979323846 + 1e-9, "angle out of range");
      const double rev_per_day = t.mean_motion_radps * 86400.0 / (2.0 * 3.14159265358979323846);
      Require(rev_per_day >= 0.5 - 1e-9 && rev_per_day <= 17.0 + 1e-9, "mean motion out of range");
      Require(std::isfinite(t.epoch.tow_s()) && t.epoch.tow_s() >= 0.0 && t.epoch.tow_s() < 604800.0,
              "epoch is not a valid GPS time");
      Require(t.sat.sys == gnss::System::kGps || t.sat.sys == gnss::System::kGalileo, "not a GPS or Galileo PRN");
    }
  });
  EXPECT_EQ(o.failures, 0);
}

TEST_F(ParsersFuzz, ReadTruthCsv) {
  std::vector<tools::TruthSample> samples;
  for (int k = 0; k < 6; ++k) {
    tools::TruthSample s;
    s.t = gnss::GpsTime(2134, 604799.0 + 0.25 * k);  // crosses into week 2135
    s.r_ve_ine = Eigen::Vector3d(850000.0 + k, -4600000.0 - 0.5 * k, 4390000.25);
    s.q_ev = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d(1, 2, 3).normalized()));
    samples.push_back(s);
  }
  std::string crlf;
  for (char c : tools::FormatTruthCsv(samples)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const std::vector<std::string> corpus = {tools::FormatTruthCsv(samples), crlf,
                                           tools::FormatTruthCsv({samples.begin(), samples.begin() + 2})};
  const std::string path = (dir_ / "truth.csv").string();
  const Outcome o = Fuzz("ReadTruthCsv", corpus, 8000, 7, [&](const std::string& text) {
    WriteFile("truth.csv", text);
    const auto out = tools::ReadTruthCsv(path);
    Require(!out.empty(), "no samples without an error");
    for (size_t k = 0; k < out.size(); ++k) {
      Require(Finite(out[k].r_ve_ine) && Finite(out[k].q_ev.coeffs()), "a sample is not finite");
      Require(std::fabs(out[k].q_ev.norm() - 1.0) < 1e-9, "a quaternion is not of unit length");
      Require(out[k].t.tow_s() >= 0.0 && out[k].t.tow_s() < 604800.0, "tow out of range");
      Require(k == 0 || out[k - 1].t < out[k].t, "times do not increase");
    }
  });
  EXPECT_EQ(o.failures, 0);
}

TEST_F(ParsersFuzz, ReadStereoCalibration) {
  camera::StereoCalibration c;
  c.width_px = 512;
  c.height_px = 384;
  c.K_left << 394.18, 0.0, 255.5, 0.0, 394.18, 191.5, 0.0, 0.0, 1.0;
  c.K_right = c.K_left;
  c.dist_right << 0.1, -0.02, 0.001, -0.002, 0.003;
  c.baseline_m = 0.24;
  c.T_cv.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  c.T_cv.translation() = Eigen::Vector3d(0.12, 1.45, -0.35);
  camera::WriteStereoCalibration((dir_ / "seed.yaml").string(), c);
  const std::vector<std::string> corpus = {ReadFileOrThrow((dir_ / "seed.yaml").string())};
  const std::string path = (dir_ / "calib.yaml").string();
  const Outcome o = Fuzz("ReadStereoCalibration", corpus, 2000, 16, [&](const std::string& text) {
    WriteFile("calib.yaml", text);
    const camera::StereoCalibration r = camera::ReadStereoCalibration(path);
    std::string why;
    Require(r.IsValid(&why), "an accepted calibration is not valid: " + why);
  });
  EXPECT_EQ(o.failures, 0);
}

TEST_F(ParsersFuzz, ReadStatesCsv) {
  const std::string header = "gps_week,tow_s,nu_x,nu_y,nu_z,omega_x,omega_y,omega_z\n";
  const std::vector<std::string> corpus = {
      header + "2134,604798.999984,1.250000,0.010000,-0.002000,0.000100000,-0.000200000,0.250000000\n"
               "2134,604799.999984,1.300000,0.000000,0.001000,0.000000000,0.000000000,0.240000000\n"
               "2135,0.999984,1.350000,-0.010000,0.000000,-0.000100000,0.000100000,0.230000000\n",
      "# written by gvo estimate\r\n" + header + "2134,223200,0,0,0,0,0,0\r\n2134,223201,5e-1,0,0,0,0,1e-2\r\n",
      header + "2134,10.5,-3,0.1,0,0,0,-0.5\n"};
  const std::string path = (dir_ / "states.csv").string();
  const Outcome o = Fuzz("ReadStatesCsv", corpus, 8000, 31, [&](const std::string& text) {
    WriteFile("states.csv", text);
    const auto out = tools::ReadStatesCsv(path);
    Require(!out.empty(), "no epochs without an error");
    for (size_t k = 0; k < out.size(); ++k) {
      Require(out[k].w.allFinite() && out[k].w.cwiseAbs().maxCoeff() <= 1e4, "a velocity is not finite or too large");
      Require(std::isfinite(out[k].t_s) && out[k].t_s >= 0.0, "a time is not finite");
      Require(k == 0 || out[k - 1].t_s < out[k].t_s, "times do not increase");
      Require(out[k].line >= 2, "a row before the header");
    }
  });
  EXPECT_EQ(o.failures, 0);
}

// Trajectory files of other estimators (tools/eval/trajectory_file.h), read through the format
// detection: RTKLIB .pos in its three layouts, TUM with its origin comment, an ECEF CSV. KITTI
// times.txt too.
TEST_F(ParsersFuzz, TrajectoryFiles) {
  const std::string pos_head =
      "% program   : rnx2rtkp ver.2.4.3 b34\n"
      "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n";
  const std::vector<std::string> corpus = {
      pos_head + "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)\n"
                 "2134 223200.000   43.782020219  -79.465986404   159.7103   5   6   7.9010\n"
                 "2134 223201.000   43.782033701  -79.465989151   158.8830   5   6   7.9010\n",
      "%  GPST                      x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns\n"
      "2020/12/01 14:00:00.000    843232.1677  -4534648.3755   4390747.9208   5   6\r\n"
      "2020/12/01 14:00:01.000    843231.6516  -4534646.8097   4390748.4299   5   6\r\n",
      pos_head + "%  UTC             latitude(d'\")   longitude(d'\")  height(m)   Q  ns\n"
                 "2134 223182.000   43 46 55.27279  -79 27 57.55105   159.7103   5   6\n",
      "# gvo estimate: tdcp\n# g origin: lat_deg 43.782006711 lon_deg -79.465984296 h_m 151.3185\n"
      "# t tx ty tz qx qy qz qw\n1290783618.999664 0.0 0.0 0.0 0.0 0.0 0.0 1.0\n"
      "1290783619.999664 0.5 0.1 0.0 0.0 0.0 0.0998 0.995\n",
      "gps_week,tow_s,x_m,y_m,z_m\n2134,223199.999664,843231.41676,-4534643.40892,4390741.03068\n"
      "2134,223200.999664,843231.41130,-4534643.39378,4390741.02509\n"};
  const std::string path = (dir_ / "trajectory").string();
  tools::TrajectoryContext context;  // a DATASET truth's
  context.truth_has_vehicle = true;
  const Outcome o = Fuzz("trajectory files", corpus, 8000, 41, [&](const std::string& text) {
    WriteFile("trajectory", text);
    const tools::EstimateFolder e =
        tools::ReadTrajectoryFile(path, tools::TrajectoryFormat::kAuto, tools::TrajectoryPoint::kDefault, context);
    Require(!e.antenna.empty(), "no epochs without an error");
    for (size_t k = 0; k < e.antenna.size(); ++k) {
      Require(e.antenna[k].r.allFinite() && std::isfinite(e.antenna[k].t_s), "a point is not finite");
      Require(k == 0 || e.antenna[k - 1].t_s < e.antenna[k].t_s, "times do not increase");
    }
  });
  EXPECT_EQ(o.failures, 0);
  const Outcome ot = Fuzz("KITTI times.txt", {"0.000000e+00\n1.036000e-01\n2.072000e-01\n", "0\r\n\r\n0.1\r\n"}, 3000, 43,
                          [&](const std::string& text) {
                            WriteFile("times.txt", text);
                            const std::vector<double> t = tools::ReadKittiTimes((dir_ / "times.txt").string());
                            for (size_t k = 0; k < t.size(); ++k)
                              Require(std::isfinite(t[k]) && (k == 0 || t[k - 1] < t[k]), "times do not increase");
                          });
  EXPECT_EQ(ot.failures, 0);
}

TEST_F(ParsersFuzz, KittiCalibAndPoses) {
  // calib.txt as KITTI ships it (labelled, with P2, P3, Tr) and as the shared clip has it (unlabelled)
  const std::string p0 = "7.188560000000e+02 0 6.071928000000e+02 0 0 7.188560000000e+02 1.852157000000e+02 0 0 0 1 0";
  const std::string p1 = "7.188560000000e+02 0 6.071928000000e+02 -3.861448000000e+02 0 7.188560000000e+02 "
                         "1.852157000000e+02 0 0 0 1 0";
  const std::vector<std::string> calib_corpus = {
      "P0: " + p0 + "\nP1: " + p1 + "\nP2: " + p0 + "\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n", p0 + "\n" + p1 + "\n",
      "P1: " + p1 + "\r\nP0: " + p0 + "\r\n"};
  const std::string dir = (dir_ / "clip").string();
  fs::create_directories(dir + "/image_0");
  fs::create_directories(dir + "/image_1");
  for (const char* side : {"image_0", "image_1"})
    cv::imwrite(dir + "/" + side + "/000000.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(100)));
  const Outcome oc = Fuzz("KITTI calib.txt", calib_corpus, 4000, 17, [&](const std::string& text) {
    WriteFile("clip/calib.txt", text);
    const tools::StereoFolder f = tools::OpenStereoFolder(dir);
    std::string why;
    Require(f.rig.IsValid(&why), "an invalid rig without an error: " + why);
  });
  EXPECT_EQ(oc.failures, 0);
  const std::vector<std::string> poses_corpus = {
      "1 0 0 0 0 1 0 0 0 0 1 0\n9.990498e-01 -1.649780e-03 4.355194e-02 5.154656e-02 1.760423e-03 9.999953e-01 "
      "-2.502237e-03 -2.424883e-02 -4.354760e-02 2.576529e-03 9.990480e-01 1.000725e+00\n",
      "1 0 0 0 0 1 0 0 0 0 1 0\r\n\r\n1 0 0 1 0 1 0 2 0 0 1 3\r\n"};
  const std::string path = (dir_ / "poses.txt").string();
  const Outcome op = Fuzz("KITTI poses.txt", poses_corpus, 4000, 23, [&](const std::string& text) {
    WriteFile("poses.txt", text);
    const auto poses = tools::ReadKittiPoses(path);
    Require(!poses.empty(), "no poses without an error");
    for (const auto& T : poses) Require(T.allFinite(), "a pose is not finite");
  });
  EXPECT_EQ(op.failures, 0);
}

TEST_F(ParsersFuzz, StereoFramePng) {
  // the frames of a stereo folder as LoadStereoImage reads them (sensors/common/png_io): grey
  // PNGs at two zlib levels (0 keeps the pixels visible to the mutator) and a colour one, which
  // is refused for its channels; damaged files are InputErrors that name the frame
  const std::string dir = (dir_ / "frames").string();
  fs::create_directories(dir + "/image_0");
  Rng rng(5);
  cv::Mat grey(24, 32, CV_8UC1), colour(24, 32, CV_8UC3, cv::Scalar(10, 20, 30));
  for (int r = 0; r < grey.rows; ++r)
    for (int c = 0; c < grey.cols; ++c) grey.at<uint8_t>(r, c) = static_cast<uint8_t>(rng.UniformInt(0, 255));
  auto encode = [](const cv::Mat& m, int level) {
    const std::vector<uint8_t> b = EncodePng(m.data, m.cols, m.rows, m.channels(), m.step, level);
    return std::string(b.begin(), b.end());
  };
  const std::vector<std::string> corpus = {encode(grey, 0), encode(grey, 6)};
  tools::StereoFolder f;
  f.left = {dir + "/image_0/000000.png"};
  f.right = f.left;
  f.rig.width_px = 32;
  f.rig.height_px = 24;
  // each chunk's CRC is recomputed after the mutation (where its length still fits), so that
  // the mutants reach the header checks and the zlib stream instead of stopping at a CRC
  auto fix_crcs = [](std::string b) {
    size_t pos = 8;
    while (pos + 12 <= b.size()) {
      const auto u = [&](size_t i) { return static_cast<uint32_t>(static_cast<uint8_t>(b[i])); };
      const uint32_t len = u(pos) << 24 | u(pos + 1) << 16 | u(pos + 2) << 8 | u(pos + 3);
      if (len > b.size() - pos - 12) break;
      const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(b.data() + pos + 4), len + 4);
      for (int i = 0; i < 4; ++i) b[pos + 8 + len + i] = static_cast<char>(crc >> (24 - 8 * i));
      pos += 12 + len;
    }
    return b;
  };
  const Outcome o = Fuzz("stereo frame PNG", corpus, 3000, 29, [&](const std::string& bytes) {
    WriteFile("frames/image_0/000000.png", fix_crcs(bytes));
    const cv::Mat img = tools::LoadStereoImage(f, 0, false);
    Require(img.type() == CV_8UC1 && img.cols == 32 && img.rows == 24, "an accepted frame of the wrong shape");
  }, /*min_parsed=*/10);  // zlib's Adler-32 still refuses most mutants of the image data
  EXPECT_EQ(o.failures, 0);
  WriteFile("frames/image_0/000000.png", encode(colour, 6));
  try {
    tools::LoadStereoImage(f, 0, false);
    ADD_FAILURE() << "a colour frame was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0: expected 8-bit grayscale, got 3 channel(s)"), std::string::npos)
        << e.what();
  }
}

TEST_F(ParsersFuzz, PathPosesFile) {
  const std::vector<std::string> corpus = {
      "t_s,x_m,y_m,z_m,yaw_deg\n0,0,0,0,170\n1.5,1.5,0.1,0,-170\n3,3,0.5,0.1,-120\n4.25,3.5,2,0.2,-90\n",
      "# logged poses\n100.0 0 0 0 0\n\n100.5 0.5 0 0 10\n101.0 1.0 0.1 0 20\n",
      "0,0,0,0,0\r\n10,10,10,1,720\r\n"};
  const std::string path = (dir_ / "poses.csv").string();
  const Outcome o = Fuzz("PathTrajectory poses file", corpus, 8000, 99, [&](const std::string& text) {
    WriteFile("poses.csv", text);
    sim::PathOptions opt;
    opt.type = sim::PathOptions::Type::kPosesFile;
    opt.poses_file = path;
    const sim::PathTrajectory p(opt);
    Require(p.duration_s() > 0.0 && p.duration_s() <= 86400.0, "duration out of range");
    CheckTrajectory(p);
  });
  EXPECT_EQ(o.failures, 0);
}

// The sweep file, the job manifest, a job's result.json and the stored baseline (tools/batch/sweep.h, jobs.h, compare.h).
TEST_F(ParsersFuzz, SweepFile) {
  WriteFile("a.yaml", "name: a\n");
  WriteFile("b.yaml", "name: b\n");
  WriteFile("p.yaml", "tdcp: {robust: none}\n");
  const std::vector<std::string> corpus = {"scenarios: [a.yaml, b.yaml]\nseeds: 8\nparams: p.yaml\nmethods: [spp, tdcp]\n",
                                           "scenarios: a.yaml\nseed_list: [3, 1, 99]\n",
                                           "# a sweep\nscenarios:\n  - a.yaml\nseeds: 2\nmethods: tdcp\n"};
  const Outcome o = Fuzz("ParseSweep", corpus, 1500, 101, [&](const std::string& text) {
    const tools::SweepSpec s = tools::ParseSweep(text, "fuzz_sweep.yaml", dir_.string());
    std::string why;
    Require(s.IsValid(&why), "an accepted sweep is not valid: " + why);
    for (uint64_t seed : s.seeds) Require(std::count(s.seeds.begin(), s.seeds.end(), seed) == 1, "a seed twice");
  });
  EXPECT_EQ(o.failures, 0);
}

TEST_F(ParsersFuzz, JobManifestResultAndBaseline) {
  std::vector<tools::Job> jobs(2);
  jobs[0].scenario = "/s/a.yaml";
  jobs[0].seed = 4;
  jobs[0].out = "/o/a/seed_4";
  jobs[1] = jobs[0];
  jobs[1].params = "/p.yaml";
  jobs[1].methods = {"tdcp"};
  const std::vector<std::string> manifests = {tools::JobManifestJson(jobs).dump(2), tools::JobManifestJson({}).dump()};
  Outcome o = Fuzz("ParseJobManifest", manifests, 3000, 102, [&](const std::string& text) {
    for (const auto& j : tools::ParseJobManifest(text, "jobs.json")) {
      std::string why;
      Require(j.IsValid(&why), "an accepted job is not valid: " + why);
    }
  });
  EXPECT_EQ(o.failures, 0);
  tools::JobResult r;
  r.scenario = "a.yaml";
  r.scenario_name = "a";
  r.scenario_hash = "0123456789abcdef";
  r.seed = 4;
  r.methods.push_back({"tdcp", "tdcp", {{"ape_rmse_m", 0.12}, {"drift_50m_mean_m", NAN}}, {{"drift_50m", {0.1, 0.25}}}});
  r.methods.push_back({"spp", "spp", {{"ape_rmse_m", 2.5}}, {}});
  r.estimator_failures["rtklib_spp"] = "exit status 1";
  tools::JobResult failed = r;
  failed.status = 2;
  failed.error = "a.yaml: path.waypoints[1] leaves the world";
  failed.methods.clear();
  o = Fuzz("ParseJobResult", {tools::JobResultJson(r).dump(2), tools::JobResultJson(failed).dump()}, 3000, 103,
           [&](const std::string& text) {
             const tools::JobResult p = tools::ParseJobResult(text, "result.json");
             Require(p.status >= 0 && p.status <= 255, "status out of range");
           });
  EXPECT_EQ(o.failures, 0);
  tools::ComparePlanFile plan;
  plan.baseline_arg = "A.yaml";
  plan.candidate = "/B.yaml";
  plan.base_jobs = {jobs[0]};
  plan.cand_jobs = jobs;
  o = Fuzz("ParseComparePlan", {tools::ComparePlanJson(plan).dump(2)}, 2000, 105, [&](const std::string& text) {
    const tools::ComparePlanFile p = tools::ParseComparePlan(text, "compare_plan.json");
    std::string why;
    Require(p.options.IsValid(&why) && !p.cand_jobs.empty(), "an accepted plan is not usable");
  });
  EXPECT_EQ(o.failures, 0);
  tools::Baseline b;
  b.seeds = {4};
  b.scenarios = {"ci/a.yaml"};
  b.results = {r};
  o = Fuzz("ParseBaseline", {tools::BaselineJson(b).dump(2)}, 3000, 104, [&](const std::string& text) {
    const tools::Baseline p = tools::ParseBaseline(text, "baseline.json");
    Require(!p.seeds.empty() && !p.scenarios.empty(), "an accepted baseline without seeds or scenarios");
    for (const auto& x : p.results) Require(x.status == 0, "a failed job in a baseline");
  });
  EXPECT_EQ(o.failures, 0);
}

TEST(FuzzMutator, IsDeterministicAndChangesTheInput) {
  const std::string text = "a: 1\nb: [2, 3.5]\nc: -4e2\n";
  Rng a(5), b(5);
  int changed = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::string x = testing::Mutate(text, a), y = testing::Mutate(text, b);
    ASSERT_EQ(x, y);
    changed += x != text;
  }
  EXPECT_GT(changed, 900);
  // the size cap holds
  Rng r(1);
  std::string big(5000, 'x');
  for (int i = 0; i < 200; ++i) big = testing::Mutate(big + big, r, nullptr, 8000);
  EXPECT_LE(big.size(), 8000u);
}

}  // namespace
}  // namespace gvo
