// gvo gnss-stats: exact arc, LLI and DD statistics on a hand-built log (tests/testing/gnss_stats_log.h),
// the figures of two real receivers (skipped without ../shared/data/real), and the
// CLI's exit statuses with no partial output. The modules' own tests: gnss_stats_*_test.cc.
#include "tools/gnss_quality/gnss_stats.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/rinex/rinex.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/gnss_stats_log.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;
using gnss::kLambdaL1_m;
using testing::ExactOptions;
using testing::MakeSynthetic;
using testing::Synthetic;

TEST(GnssStatsSynthetic, ArcsLliAndDoubleDifferencesAreExact) {
  const Synthetic s = MakeSynthetic();
  ASSERT_TRUE(s.have_low) << "no satellite between 3 and 12 degrees in the test sky";
  const auto epochs = est::SelectL1(s.obs, est::SystemsOptions{});
  const RawLli raw = RawPhaseLli(s.obs, epochs);
  const TruthSource truth = TruthSource::Static(s.r, "test point");
  const GnssStats g = ComputeGnssStats(epochs, s.nav, &truth, ExactOptions(), &raw);
  ASSERT_EQ(g.systems.size(), 1u);
  const SystemStats& st = g.systems[0];
  EXPECT_EQ(g.epochs, 20u);
  EXPECT_DOUBLE_EQ(g.median_interval_s, 1.0);
  EXPECT_EQ(g.epochs_with_truth, 20u);
  // population
  EXPECT_EQ(st.sat_epochs_total, 78u);
  EXPECT_EQ(st.sat_epochs_below_mask, 20u);
  EXPECT_EQ(st.sat_epochs, 58u);
  EXPECT_EQ(st.phase_sat_epochs, 55u);
  EXPECT_DOUBLE_EQ(st.phase_availability, 55.0 / 58.0);
  // arcs split at bit 0: 5 5 10 | 10 2 3 2 | 8 10
  std::vector<int> lengths = st.arc_lengths;
  std::sort(lengths.begin(), lengths.end());
  EXPECT_EQ(lengths, (std::vector<int>{2, 2, 3, 5, 5, 8, 10, 10, 10}));
  EXPECT_DOUBLE_EQ(st.arcs.mean, 55.0 / 9.0);
  EXPECT_DOUBLE_EQ(st.arcs.median, 5.0);
  EXPECT_DOUBLE_EQ(st.arcs.p90, 10.0);
  EXPECT_EQ(st.arc_breaks_lli, 1u);      // A at 5 (C's flag opens its first arc)
  EXPECT_EQ(st.arc_breaks_gap, 3u);      // A, B and C at the gap
  EXPECT_EQ(st.arc_breaks_missing, 2u);  // B at 12 and 17
  // split at any bit: 3 2 5 5 5 | 10 2 3 2 | 8 10
  EXPECT_EQ(st.arcs_any_lli.count, 11u);
  EXPECT_DOUBLE_EQ(st.arcs_any_lli.mean, 5.0);
  // LLI rates over the 55 phase sat-epochs
  EXPECT_EQ(st.lli_slip, 2u);
  EXPECT_EQ(st.lli_half_cycle, 2u);
  EXPECT_DOUBLE_EQ(st.lli_slip_rate, 2.0 / 55.0);
  EXPECT_DOUBLE_EQ(st.lli_half_cycle_rate, 2.0 / 55.0);
  // C/N0: 20 x 35, 18 x 40, 20 x 45 above the mask
  EXPECT_EQ(st.cn0.count, 58u);
  EXPECT_DOUBLE_EQ(st.cn0.median, 40.0);
  EXPECT_DOUBLE_EQ(st.cn0.p10, 35.0);
  // CMC is constant within an arc: one difference per arc epoch after the first
  EXPECT_EQ(st.cmc_diff_m.count, 55u - 9u);
  EXPECT_LT(st.cmc_diff_m.rms, 1e-6);
  // DDs: 15 over the 9 pairs before the gap, 13 over the 9 after it
  EXPECT_EQ(st.dd_pairs_considered, 18u);
  EXPECT_EQ(st.dd_pairs, 18u);
  EXPECT_EQ(st.dd_m.count, 28u);
  EXPECT_DOUBLE_EQ(st.dd_per_pair, 28.0 / 18.0);
  EXPECT_LT(st.dd_m.rms, 1e-5);
  EXPECT_DOUBLE_EQ(st.dd_share_over_threshold, 0.0);
  // by the weakest C/N0: the 13 DDs with B (35 dB-Hz) and the 15 of A and C (45, 40)
  ASSERT_EQ(st.dd_by_cn0.size(), 6u);
  EXPECT_EQ(st.dd_by_cn0[4].count, 13u);
  EXPECT_DOUBLE_EQ(st.dd_by_cn0[4].lo, 35.0);
  EXPECT_EQ(st.dd_by_cn0[5].count, 15u);
  EXPECT_TRUE(std::isinf(st.dd_by_cn0[5].hi));
  EXPECT_EQ(st.dd_by_cn0[0].count + st.dd_by_cn0[1].count + st.dd_by_cn0[2].count + st.dd_by_cn0[3].count, 0u);
  EXPECT_TRUE(std::isnan(st.dd_by_cn0[0].share_over_threshold));
  EXPECT_DOUBLE_EQ(st.dd_by_cn0[5].share_over_threshold, 0.0);
  // by the younger arc's age at b, A the reference (ages by hand from the arcs above):
  // before the gap 2 | 3 | 4 2 | 5 3 | 4 (B, C) | 2 2 | 3 3 | 4 4 | 5 5,
  // after it 2 2 | 3 | 4 | 5 | 2 6 | 3 7 | 8 | 9 | 2 10
  ASSERT_EQ(st.dd_by_age.size(), 5u);
  EXPECT_EQ(st.dd_by_age[0].count, 8u);  // 2
  EXPECT_EQ(st.dd_by_age[1].count, 6u);  // 3
  EXPECT_EQ(st.dd_by_age[2].count, 9u);  // 4-5
  EXPECT_EQ(st.dd_by_age[3].count, 5u);  // 6-10
  EXPECT_EQ(st.dd_by_age[4].count, 0u);  // 11 and more
  // by the half-cycle bit: A's bit at 3 and 15 changes across the pairs 3, 4, 15 and 16
  ASSERT_EQ(st.dd_by_half_cycle.size(), 3u);
  EXPECT_EQ(st.dd_by_half_cycle[0].count, 20u);
  EXPECT_EQ(st.dd_by_half_cycle[1].count, 0u);
  EXPECT_EQ(st.dd_by_half_cycle[2].count, 8u);
  // by motion: the settled DDs (both arcs 6 epochs old or more: the 5 of ages 6-10) all stand still
  ASSERT_EQ(st.dd_by_motion.size(), 5u);
  EXPECT_EQ(st.dd_by_motion[0].count, 5u);
  EXPECT_EQ(st.dd_by_motion[1].count + st.dd_by_motion[2].count + st.dd_by_motion[3].count +
                st.dd_by_motion[4].count,
            0u);
  // half cycles over the arcs: 9 arcs, none begins with bit 1; both set bits clear at the next epoch
  EXPECT_EQ(st.arcs_started, 9u);
  EXPECT_EQ(st.arcs_started_half_cycle, 0u);
  EXPECT_EQ(st.half_cycle_cleared, 2u);
  EXPECT_EQ(st.half_cycle_kept, 0u);
  EXPECT_DOUBLE_EQ(st.half_cycle_clear_rate, 1.0);
  // no gross DD, and the core is the exact DDs
  EXPECT_DOUBLE_EQ(st.dd_share_gross, 0.0);
  EXPECT_LT(st.dd_core_rms_m, 1e-5);
  EXPECT_LT(st.dd_p99_abs_m, 1e-5);
  // tracking by motion: all standing; the 58 scored sat-epochs less those of epoch 0 (A, B) and
  // of epoch 10 (A, B, C; its pair spans the time gap): 53, with phase but B's 12, 13 and 17; arcs
  // start at C's 2, A's 5, B's 14 and 18; C/N0 pairs: A and B 18 each, C 16, all unchanged
  ASSERT_EQ(st.tracking_by_motion.size(), 2u);
  const auto& standing = st.tracking_by_motion[0];
  EXPECT_EQ(standing.sat_epochs, 53u);
  EXPECT_EQ(standing.phase_sat_epochs, 50u);
  EXPECT_EQ(standing.arc_starts, 4u);
  EXPECT_DOUBLE_EQ(standing.arc_start_rate, 4.0 / 50.0);
  EXPECT_EQ(standing.cn0_pairs, 52u);
  EXPECT_DOUBLE_EQ(standing.cn0_change_rms_db, 0.0);
  EXPECT_EQ(st.tracking_by_motion[1].sat_epochs, 0u);
  EXPECT_TRUE(std::isnan(st.tracking_by_motion[1].phase_share));
  // across a one-epoch gap: B over 16 -> 18 against A (C the DD tracked throughout), off by its
  // 3 cycles; its 2-epoch gap (12, 13) and the triplets across the time gap do not count
  EXPECT_EQ(st.gap_dd_m.count, 1u);
  EXPECT_NEAR(st.gap_dd_m.median_abs, 3.0 * kLambdaL1_m, 1e-5);
  EXPECT_DOUBLE_EQ(st.gap_dd_share_over_threshold, 1.0);
  EXPECT_DOUBLE_EQ(st.gap_dd_whole_cycle_share, 1.0);
  EXPECT_EQ(st.gap_cont_dd_m.count, 1u);
  EXPECT_LT(st.gap_cont_dd_m.median_abs, 1e-5);
  EXPECT_DOUBLE_EQ(st.gap_cont_dd_share_over_threshold, 0.0);
  // phase present by C/N0: B (35 dB-Hz) lacks it on 3 of 20, A and C (45, 40) never
  ASSERT_EQ(st.by_cn0.size(), 6u);
  EXPECT_EQ(st.by_cn0[4].sat_epochs, 20u);
  EXPECT_EQ(st.by_cn0[4].phase_sat_epochs, 17u);
  EXPECT_EQ(st.by_cn0[5].sat_epochs, 38u);
  EXPECT_EQ(st.by_cn0[5].phase_sat_epochs, 38u);
  // Doppler: exact, with the clock drift fitted
  EXPECT_EQ(st.doppler_epochs, 20u);
  EXPECT_LT(st.doppler_residual_mps.rms, 1e-6);
  // the by-elevation table counts D in its bin
  size_t binned = 0;
  for (const auto& b : st.by_elevation) binned += b.sat_epochs;
  EXPECT_EQ(binned, 78u);
  EXPECT_EQ(st.by_elevation.at(0).sat_epochs, 20u);
}

TEST(GnssStatsSynthetic, InvalidOptionsAndEpochOrder) {
  const Synthetic s = MakeSynthetic();
  auto epochs = est::SelectL1(s.obs, est::SystemsOptions{});
  GnssStatsOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.elevation_mask_deg = 95;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("elevation_mask_deg"), std::string::npos);
  EXPECT_THROW(ComputeGnssStats(epochs, s.nav, nullptr, o), InputError);
  o = GnssStatsOptions{};
  o.dd_cn0_edges_dbhz = {0.0, 30.0, 25.0};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("dd_cn0_edges_dbhz"), std::string::npos);
  o = GnssStatsOptions{};
  o.cn0_lags_s = {0.0};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("cn0_lags_s"), std::string::npos);
  o = GnssStatsOptions{};
  o.dd_age_edges_epochs = {1.0, 5.0};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("dd_age_edges_epochs"), std::string::npos);
  std::swap(epochs[3], epochs[4]);
  EXPECT_THROW(ComputeGnssStats(epochs, s.nav, nullptr, GnssStatsOptions{}), InputError);
}

// ---------------------------------------------------------------- real logs

class GnssStatsRealTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::RealDataDir();
    if (!fs::exists(root_)) GTEST_SKIP() << "real data not found at " << root_ << " (set GVO_REAL_DATA)";
  }
  std::string root_;
};

void Print(const char* what, const SystemStats& st) {
  std::printf("%s: phase %.1f %%, arcs mean %.1f (split at any LLI %.1f) epochs, C/N0 %.1f (%.1f) dB-Hz, "
              "DD RMS %.1f mm / median %.1f mm / > 5 cm %.1f %%, %.2f DDs per pair over %zu pairs, "
              "CMC %.3f m, Doppler %.3f m/s\n",
              what, 100 * st.phase_availability, st.arcs.mean, st.arcs_any_lli.mean, st.cn0.median, st.cn0.p10,
              1000 * st.dd_m.rms, 1000 * st.dd_m.median_abs, 100 * st.dd_share_over_threshold, st.dd_per_pair,
              st.dd_pairs, st.cmc_diff_m.rms, st.doppler_residual_mps.rms);
}

TEST_F(GnssStatsRealTest, NagoyaStaticRoverFirstTwoMinutes) {
  const std::string dir = root_ + "/matrtklib_nagoya_20240624_mosaicx5_static";
  if (!fs::exists(dir + "/rover.obs")) GTEST_SKIP() << "Nagoya static data not found in " << dir;
  const gnss::ObsData obs = gnss::ReadRinexObs(dir + "/rover.obs");
  const gnss::NavData nav = gnss::ReadRinexNav(dir + "/base.nav");
  auto epochs = est::SelectL1(obs, est::SystemsOptions{});
  RawLli raw = RawPhaseLli(obs, epochs);
  epochs.resize(120);
  raw.resize(120);
  const TruthSource truth = TruthSource::FromTruth(LoadTruth(dir + "/rover_position.txt"), 2.5);
  const GnssStats g = ComputeGnssStats(epochs, nav, &truth, GnssStatsOptions{}, &raw);
  const SystemStats& st = g.systems.at(0);
  Print("Nagoya rover, 120 epochs", st);
  // measured: 100 %, 120 epochs, DD 2.6 mm RMS, 8 DDs per pair
  EXPECT_EQ(g.epochs_with_truth, 120u);
  EXPECT_GT(st.phase_availability, 0.90);
  EXPECT_GT(st.arcs.mean, 100.0);
  EXPECT_LT(st.dd_m.rms, 0.005);
  EXPECT_GE(st.dd_per_pair, 6.0);
  EXPECT_EQ(st.dd_pairs, 119u);
  // the slow error: one 60 s window per satellite (the reference stays the same)
  std::printf("Nagoya rover, 120 epochs: slow DD error %.2f mm/s RMS over %zu windows\n", 1e3 * st.dd_slow.rms,
              st.dd_slow.count);
  EXPECT_GE(st.dd_slow.count, 6u);
  EXPECT_GT(st.dd_slow.rms, 3e-4);  // far above the noise floor sigma_DD / 60 = 0.05 mm/s
  EXPECT_LT(st.dd_slow.rms, 5e-3);
  // without the truth: SPP positions, the displacement fitted to the DDs (post-fit, so smaller)
  const GnssStats nt = ComputeGnssStats(epochs, nav, nullptr, GnssStatsOptions{}, &raw);
  const SystemStats& n = nt.systems.at(0);
  Print("Nagoya rover, 120 epochs, no truth", n);
  EXPECT_EQ(n.dd_mode, "post-fit");
  EXPECT_EQ(n.dd_pairs, 119u);
  EXPECT_LT(n.dd_m.rms, st.dd_m.rms);
  EXPECT_EQ(n.arcs.count, st.arcs.count);
}

TEST_F(GnssStatsRealTest, UrbanNavCanyonDrive) {
  const std::string dir = root_ + "/urbannav_hk_20190428_tst_m8t_vehicle";
  if (!fs::exists(dir + "/COM3_190428_124409.obs")) GTEST_SKIP() << "UrbanNav data not found in " << dir;
  const gnss::ObsData obs = gnss::ReadRinexObs(dir + "/COM3_190428_124409.obs");
  gnss::NavData nav = gnss::ReadRinexNav(dir + "/hksc1180.19n");
  const gnss::NavData bds = gnss::ReadRinexNav(dir + "/hksc1180.19b");
  nav.ephemerides.insert(nav.ephemerides.end(), bds.ephemerides.begin(), bds.ephemerides.end());
  const auto epochs = est::SelectL1(obs, est::SystemsOptions{});
  const RawLli raw = RawPhaseLli(obs, epochs);
  const TruthSource truth = TruthSource::FromTruth(LoadTruth(dir + "/groundTruth_TST.csv"), 2.5);
  const GnssStats g = ComputeGnssStats(epochs, nav, &truth, GnssStatsOptions{}, &raw);
  const SystemStats& st = g.systems.at(0);
  Print("UrbanNav M8T", st);
  // measured: 62.5 %, 8.9 epochs (2.1 split at any LLI bit), C/N0 33 (21), DD 218 mm / 12.2 mm / 23.6 %, 2.7
  EXPECT_EQ(g.epochs_with_truth, 484u);
  EXPECT_GT(st.phase_availability, 0.40);
  EXPECT_LT(st.phase_availability, 0.80);
  EXPECT_GT(st.dd_m.median_abs, 0.005);
  EXPECT_LT(st.dd_m.median_abs, 0.030);
  EXPECT_LT(st.arcs_any_lli.mean, 4.0);  // the M8T sets the half-cycle bit on about half the epochs
  EXPECT_GT(st.lli_half_cycle_rate, 0.2);
  // measured: the M8T gives no phase below 20 dB-Hz and 0.9 % at 20-25; 92.6 % of its arcs begin with
  // the half-cycle bit, which clears at 0.028 per epoch; DDs over a pending half cycle have 34 % over
  // 5 cm (median 27 mm), the others 14 % (6 mm)
  EXPECT_EQ(st.by_cn0.at(0).phase_sat_epochs, 0u);
  EXPECT_LT(double(st.by_cn0.at(1).phase_sat_epochs), 0.05 * double(st.by_cn0.at(1).sat_epochs));
  EXPECT_GT(st.arcs_started_half_cycle_share, 0.85);
  EXPECT_LT(st.half_cycle_clear_rate, 0.06);
  EXPECT_GT(st.dd_by_half_cycle.at(1).share_over_threshold, 2.0 * st.dd_by_half_cycle.at(0).share_over_threshold);
  // its settled phase is quiet standing (443 DDs, 2.9 % over 5 cm, median 4.3 mm) and poor in turns
  // (2-10 deg/s: 55.2 %, 56 mm; 10 deg/s or more: 64.6 %, 76 mm), against 16.5 % driving straight
  ASSERT_EQ(st.dd_by_motion.size(), 5u);
  EXPECT_LT(st.dd_by_motion[0].median_abs_m, 0.008);
  EXPECT_GT(st.dd_by_motion[3].share_over_threshold, 2.0 * st.dd_by_motion[1].share_over_threshold);
  EXPECT_GT(st.dd_by_motion[1].share_over_threshold, 2.0 * st.dd_by_motion[0].share_over_threshold);
  // its route: standing on about a third of the pairs; turning at 20 deg/s or more on 2 %
  EXPECT_GT(g.truth_motion.standing_share, 0.25);
  EXPECT_LT(g.truth_motion.standing_share, 0.45);
  EXPECT_LT(g.truth_motion.turn_over_20_share, 0.05);
  // it tracks far better standing than moving (phase 75.4 % against 46.5 %, arc starts 2.6 %
  // against 21.5 % of its phase sat-epochs, C/N0 change from one second to the next 1.06 dB
  // against 4.53 dB); its DDs over 0.5 m are 0.72 %
  ASSERT_EQ(st.tracking_by_motion.size(), 2u);
  EXPECT_GT(st.tracking_by_motion[0].phase_share, st.tracking_by_motion[1].phase_share + 0.2);
  EXPECT_GT(st.tracking_by_motion[1].arc_start_rate, 4.0 * st.tracking_by_motion[0].arc_start_rate);
  EXPECT_GT(st.tracking_by_motion[1].cn0_change_rms_db, 3.0 * st.tracking_by_motion[0].cn0_change_rms_db);
  EXPECT_LT(st.dd_share_gross, 0.02);
  // its phase after a one-epoch gap without LLI bit 0 is a new lock (16 DDs, all over 5 cm, median
  // 1.38 m) while the satellites tracked throughout have a median of 60 mm over the same 2 s
  EXPECT_GE(st.gap_dd_m.count, 10u);
  EXPECT_GT(st.gap_dd_share_over_threshold, 0.8);
  EXPECT_GT(st.gap_dd_m.median_abs, 5.0 * st.gap_cont_dd_m.median_abs);
  // and its C/N0 fades slowly: 3.5 dB RMS over 1 s, 9.4 dB over 30 s
  ASSERT_EQ(st.cn0_change.size(), 4u);
  EXPECT_GT(st.cn0_change[0].rms_db, 2.5);
  EXPECT_LT(st.cn0_change[0].rms_db, 4.5);
  EXPECT_GT(st.cn0_change[3].rms_db, 2.0 * st.cn0_change[0].rms_db);
}

// ---------------------------------------------------------------- the CLI

using Result = gvo::testing::GvoResult;

Result Gvo(const std::string& args) { return gvo::testing::RunGvo("gnss-stats " + args); }

class GnssStatsCliTest : public testing::ScratchDirTest {
 protected:
  // Writes the synthetic log as RINEX; returns "--obs F --nav F".
  std::string WriteLog() {
    const Synthetic s = MakeSynthetic();
    gnss::WriteRinexObs(Path("obs.rnx"), s.obs);
    gnss::WriteRinexNav(Path("nav.rnx"), s.nav);
    where_ = s.where;
    return "--obs " + Path("obs.rnx") + " --nav " + Path("nav.rnx");
  }
  gnss::Geodetic where_;
};

TEST_F(GnssStatsCliTest, WritesTheReportWithAStaticPointTruth) {
  const std::string in = WriteLog();
  char point[128];
  std::snprintf(point, sizeof(point), "\"%.9f %.9f %.4f\"", gnss::RadToDeg(where_.lat_rad),
                gnss::RadToDeg(where_.lon_rad), where_.h_m);
  const std::string out = Path("out");
  const Result r = Gvo(in + " --truth " + point + " --out " + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"stats.json", "stats.md", "cn0_G.png", "arcs_G.png", "dd_G.png", "cmc_G.png"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  const auto j = nlohmann::json::parse(ReadFileOrThrow(out + "/stats.json"));
  const auto& g = j["systems"]["G"];
  EXPECT_EQ(g["arcs"]["count"], 9);
  EXPECT_EQ(g["arcs_split_at_any_lli"]["count"], 11);  // the half-cycle flags survive RINEX
  EXPECT_EQ(g["dd"]["residual_m"]["count"], 28);
  EXPECT_LT(g["dd"]["residual_m"]["rms"].get<double>(), 0.002);  // RINEX rounds to 1e-3 (with troposphere on)
  EXPECT_EQ(j["options"]["elevation_mask_deg"], 15.0);
  // a second run replaces its own output
  EXPECT_EQ(Gvo(in + " --truth " + point + " --mask 10 --out " + out + " --quiet").status, 0);
  EXPECT_EQ(nlohmann::json::parse(ReadFileOrThrow(out + "/stats.json"))["options"]["elevation_mask_deg"], 10.0);
  EXPECT_EQ(Gvo("--help").status, 0);
}

TEST_F(GnssStatsCliTest, BadInputExitsWithTwoAndWritesNothing) {
  const std::string in = WriteLog();
  const std::string out = Path("out");
  struct Case {
    std::string args, expect;
  };
  const std::string bad_truth = Write("bad_truth.txt", "35.1 136.9\n");
  const std::vector<Case> cases = {
      {"--obs " + Path("missing.obs") + " --nav " + Path("nav.rnx"), "missing.obs"},
      {"--obs " + Path("obs.rnx") + " --nav " + Path("missing.nav"), "missing.nav"},
      {in + " --mask abc", "--mask"},
      {in + " --mask 95", "--mask"},
      {in + " --system R", "--system"},
      {in + " --lever-arm 1,2", "--lever-arm"},
      {in + " --truth " + bad_truth, "bad_truth.txt:1"},
      {in + " --truth \"91 0 0\"", "--truth"},
      {in + " --frobnicate", "--frobnicate"},
      {"--obs " + Path("obs.rnx"), "--nav"},
  };
  for (const Case& c : cases) {
    const Result r = Gvo(c.args + " --out " + out);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // a folder that is not an earlier output is not replaced
  Write("notmine/keep.txt", "x");
  const Result r = Gvo(in + " --out " + Path("notmine"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(fs::exists(Path("notmine/keep.txt")));
}

}  // namespace
}  // namespace gvo::tools
