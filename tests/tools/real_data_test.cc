// Regression on real recorded logs in ../shared/data/real (or $GVO_REAL_DATA):
// the estimators run unchanged on field data. Thresholds sit just above the
// figures measured when they were set (see the notes of the estimator issue);
// a worse estimator fails here. Skips with a message when the data is absent.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "tools/pipeline/estimate.h"
#include "tools/pipeline/estimate_vo.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/eval/evaluate.h"
#include "tools/eval/trajectory_file.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

using gvo::testing::RealDataDir;

// 50 m drift means measured on 2026-12-14 (GPS + BeiDou), plus about 10 %; TDCP on 2026-12-16
// after the WNOA sign fix, the epoch screening, C/N0 weighting, heading re-initialisation
// and 20 iterations.
double UrbanNavThreshold(const std::string& method) {
  // TDCP measured 2.76 m with the Doppler factors weighted by their solution's geometry and the
  // car-capable prior (WNOA Qc forward 2; 3.17 m before, 4.69 m before C/N0-weighted Doppler
  // velocities, 6.66 m with DCS(2), 13.1 m on 2026-12-14, 23.6 m with the WNOA sign fix alone)
  if (method == "tdcp") return 3.1;
  if (method == "doppler") return 9.1;   // measured 8.26 m (19.2 m before the same change)
  return 52.0;                           // spp: measured 47.4 m (rnx2rtkp GPS+BDS: 18.7 m on 140 of 485 epochs)
}

class RealDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = RealDataDir();
    if (!fs::exists(root_)) GTEST_SKIP() << "real data not found at " << root_ << " (set GVO_REAL_DATA)";
    tmp_ = fs::temp_directory_path() / ("gvo_real_" + std::to_string(::getpid()));
    fs::create_directories(tmp_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!tmp_.empty()) fs::remove_all(tmp_, ec);
  }
  // Runs a method and returns its folder.
  std::string Run(const std::string& method, const std::string& obs, const std::string& nav, const std::string& tag,
                  EstimatorParams params = EstimatorParams{}) {
    EstimateTiming timing;
    est::TdcpStats stats;
    Method m;
    EXPECT_TRUE(ParseMethod(method, &m)) << method;
    const auto traj = Estimate(m, obs, nav, Eigen::Vector3d::Zero(), params, &timing, &stats);
    const std::string out = (tmp_ / (tag + "_" + method)).string();
    WriteEstimate(out, traj, params, timing, stats, obs, nav);
    return out;
  }
  std::string root_;
  fs::path tmp_;
};

TEST_F(RealDataTest, NagoyaStaticReceiversStayNearZero) {
  const std::string dir = root_ + "/matrtklib_nagoya_20240624_mosaicx5_static";
  if (!fs::exists(dir + "/rover.obs")) GTEST_SKIP() << "Nagoya static data not found in " << dir;
  for (const char* rx : {"rover", "base"}) {
    // as shipped (standstill detection on), and the TDCP factors alone (zupt off)
    for (bool zupt : {true, false}) {
      EstimatorParams params;
      if (!zupt) params.tdcp.zupt_speed_mps = 0.0;
      const std::string folder =
          Run("tdcp", dir + "/" + rx + ".obs", dir + "/base.nav", std::string(rx) + (zupt ? "_zupt" : ""), params);
      const Truth truth = LoadTruth(dir + "/" + rx + "_position.txt");
      const Evaluation ev = Evaluate(truth, {ReadEstimateFolder(folder)}, EvaluateOptions{});
      const MethodResult& m = ev.methods.at(0);
      std::printf("Nagoya %s, TDCP over 5 min, zupt %s: displacement final %.3f m, max %.3f m, RMS %.3f m "
                  "(horizontal max %.3f m)\n",
                  rx, zupt ? "on" : "off", m.static_final_m, m.static_max_m, m.static_rms_m, m.static_max_h_m);
      EXPECT_GE(m.epochs, 300u);
      // measured 0.007 m with the standstill factors and 0.386 m without (broadcast-ephemeris and
      // atmosphere errors of ~1 mm/s per double difference, the same on both receivers)
      EXPECT_LT(m.static_max_m, zupt ? 0.02 : 0.42);
    }
  }
}

TEST_F(RealDataTest, UrbanNavDriveFiftyMetreDrift) {
  const std::string dir = root_ + "/urbannav_hk_20190428_tst_m8t_vehicle";
  if (!fs::exists(dir + "/COM3_190428_124409.obs")) GTEST_SKIP() << "UrbanNav data not found in " << dir;
  // GPS and BeiDou navigation: the receiver tracks both (GPS alone gives 5-7 satellites here)
  const std::string obs = dir + "/COM3_190428_124409.obs", nav = dir + "/hksc1180.19n," + dir + "/hksc1180.19b";
  std::vector<EstimateFolder> folders;
  for (const char* m : {"tdcp", "doppler", "spp"}) folders.push_back(ReadEstimateFolder(Run(m, obs, nav, "urbannav")));
  const Evaluation ev = Evaluate(LoadTruth(dir + "/groundTruth_TST.csv"), folders, EvaluateOptions{});
  std::map<std::string, double> drift50;
  for (const auto& m : ev.methods)
    for (const auto& d : m.drift)
      if (d.length_m == 50.0) {
        drift50[m.method] = d.m.mean;
        std::printf("UrbanNav %s: %zu segments of 50 m, mean %.2f m (%.1f %%), median %.2f m, max %.2f m\n",
                    m.method.c_str(), d.m.count, d.m.mean, d.pct.mean, d.m.median, d.m.max);
      }
  ASSERT_EQ(drift50.size(), 3u);
  // deep urban canyon: far from the paper's open-sky figures (see the issue notes)
  EXPECT_LT(drift50["tdcp"], UrbanNavThreshold("tdcp"));
  EXPECT_LT(drift50["doppler"], UrbanNavThreshold("doppler"));
  EXPECT_LT(drift50["spp"], UrbanNavThreshold("spp"));
  // the field promise: TDCP is never worse than integrating the Doppler velocity
  EXPECT_LT(drift50["tdcp"], drift50["doppler"]);
}

// The level-ground prior (LevelGroundFactor; docs/field.md): in the canyon it holds the vertical
// that the high satellites leave weak. Measured, 50 m drift 3-D / horizontal: without it
// 2.757 / 1.581 m; the default (sigma 0.02 beyond a 10 degree deadband) 2.701 / 1.583 m, GPS
// only 7.369 m against 11.215 m without; a plain prior of 0.1 rad 1.786 / 1.428 m (an option:
// it pulls against real grades). Nagoya unchanged.
TEST_F(RealDataTest, UrbanNavLevelGroundPriorHoldsTheVertical) {
  const std::string dir = root_ + "/urbannav_hk_20190428_tst_m8t_vehicle";
  if (!fs::exists(dir + "/COM3_190428_124409.obs")) GTEST_SKIP() << "UrbanNav data not found in " << dir;
  const std::string obs = dir + "/COM3_190428_124409.obs", nav = dir + "/hksc1180.19n," + dir + "/hksc1180.19b";
  EstimatorParams off, level, off_gps, def_gps;
  off.tdcp.level_sigma_rad = 0.0;
  level.tdcp.level_sigma_rad = 0.1;
  level.tdcp.level_deadband = 0.0;
  off_gps = off;
  off_gps.systems.galileo = off_gps.systems.beidou = false;
  def_gps.systems.galileo = def_gps.systems.beidou = false;
  const Truth truth = LoadTruth(dir + "/groundTruth_TST.csv");
  auto drift50 = [&](const EstimatorParams& p, const std::string& tag) {
    const Evaluation ev = Evaluate(truth, {ReadEstimateFolder(Run("tdcp", obs, nav, tag, p))}, EvaluateOptions{});
    for (const auto& d : ev.methods.at(0).drift)
      if (d.length_m == 50.0) return std::make_pair(d.m.mean, d.h_m.mean);
    return std::make_pair(0.0, 0.0);
  };
  const auto [off_3d, off_h] = drift50(off, "urbannav_off");
  const auto [def_3d, def_h] = drift50(EstimatorParams{}, "urbannav_default");
  const auto [lev_3d, lev_h] = drift50(level, "urbannav_level");
  const auto [off_gps_3d, off_gps_h] = drift50(off_gps, "urbannav_off_gps");
  const auto [def_gps_3d, def_gps_h] = drift50(def_gps, "urbannav_default_gps");
  std::printf("UrbanNav TDCP 50 m drift, 3-D / horizontal: no level prior %.3f / %.3f m, default %.3f / %.3f m, "
              "0.1 rad %.3f / %.3f m; GPS only: none %.3f / %.3f m, default %.3f / %.3f m\n",
              off_3d, off_h, def_3d, def_h, lev_3d, lev_h, off_gps_3d, off_gps_h, def_gps_3d, def_gps_h);
  EXPECT_LT(def_3d, off_3d);
  EXPECT_LT(def_h, 1.02 * off_h);
  EXPECT_LT(def_gps_3d, 0.8 * off_gps_3d);
  EXPECT_LT(lev_3d, 0.75 * off_3d);
  EXPECT_LT(lev_3d, 2.0);
  EXPECT_LT(lev_h, 1.05 * off_h);
  // on the static log the prior changes nothing that matters
  const std::string ndir = root_ + "/matrtklib_nagoya_20240624_mosaicx5_static";
  if (!fs::exists(ndir + "/rover.obs")) GTEST_SKIP() << "Nagoya static data not found in " << ndir;
  const Evaluation ev = Evaluate(LoadTruth(ndir + "/rover_position.txt"),
                                 {ReadEstimateFolder(Run("tdcp", ndir + "/rover.obs", ndir + "/base.nav", "nagoya_level", level))},
                                 EvaluateOptions{});
  EXPECT_LT(ev.methods.at(0).static_max_m, 0.01);
}

TEST_F(RealDataTest, KittiClipStereoVoEndPointError) {
  const std::string dir = root_ + "/kitti_clip2_stereo";
  if (!fs::exists(dir + "/calib.txt")) GTEST_SKIP() << "KITTI clip not found in " << dir;
  const StereoFolder folder = OpenStereoFolder(dir);
  const auto truth = ReadKittiPoses(dir + "/poses.txt");
  ASSERT_EQ(truth.size(), folder.left.size());
  const VoRun run = RunVo(folder, est::VoOptions{}, false);
  ASSERT_EQ(run.frames.size(), truth.size());
  // the left camera of each frame in the first camera frame: T_c0_ck = T_cv T_gv T_vc
  const Eigen::Matrix4d& T_cv = folder.rig.T_cv;
  double length = 0.0, worst_step = 0.0;
  int ok = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (i > 0) length += (truth[i].topRightCorner<3, 1>() - truth[i - 1].topRightCorner<3, 1>()).norm();
    ok += run.frames[i].status == est::VoStatus::kOk;
  }
  const Eigen::Matrix4d T_c0_cn = T_cv * Se3Inverse(run.frames.back().T_vg) * Se3Inverse(T_cv);
  const double end_error = (T_c0_cn.topRightCorner<3, 1>() - truth.back().topRightCorner<3, 1>()).norm();
  const double rot_error = So3Log(T_c0_cn.topLeftCorner<3, 3>() * truth.back().topLeftCorner<3, 3>().transpose()).norm();
  for (size_t i = 1; i < truth.size(); ++i) {
    const Eigen::Matrix4d a = Se3Inverse(run.frames[i - 1].T_vg), b = Se3Inverse(run.frames[i].T_vg);
    worst_step = std::max(worst_step, (b.topRightCorner<3, 1>() - a.topRightCorner<3, 1>()).norm());
  }
  std::printf("KITTI clip: %zu frames, %.2f m; VO end-point error %.3f m (%.2f %%), rotation %.3f deg, %d ok, "
              "%.1f frames/s\n",
              truth.size(), length, end_error, 100.0 * end_error / length, rot_error * 180.0 / M_PI, ok,
              run.frames.size() / run.estimate_s);
  EXPECT_EQ(ok, static_cast<int>(truth.size()) - 1);
  // measured 2026-12-16: 2.14 m (4.14 %) of 51.8 m, 0.90 deg of rotation (0.1 deg of it in
  // yaw); the position error is a scale excess of 5.3 % (see docs/vo.md)
  EXPECT_LT(end_error / length, 0.046);
  EXPECT_LT(rot_error, 1.2 * M_PI / 180.0);
  EXPECT_LT(worst_step, 1.5);  // about 1 m per frame at 10 Hz; no wild pose
  // the same poses through poses_kitti.txt and gvo evaluate with the clip as a KITTI truth: the
  // camera placed on the Earth, scored by the evaluation's own drift from the start
  const std::string out = (fs::temp_directory_path() / ("gvo_kitti_vo_" + std::to_string(::getpid()))).string();
  WriteVoEstimate(out, folder, run, est::VoOptions{}, Eigen::Vector3d::Zero());
  const Truth kitti = LoadTruth(dir);
  const Evaluation ev = Evaluate(
      kitti, {ReadTrajectoryFile(out + "/poses_kitti.txt", TrajectoryFormat::kAuto, TrajectoryPoint::kDefault,
                                 ContextOfTruth(kitti))},
      EvaluateOptions{});
  EXPECT_NEAR(ev.methods.at(0).drift_from_start_final_m, end_error, 1e-5);
  std::error_code ec;
  fs::remove_all(out, ec);
}

}  // namespace
}  // namespace gvo::tools
