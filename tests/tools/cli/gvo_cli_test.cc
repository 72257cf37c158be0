// The gvo binary end to end: exit statuses, messages, no partial output and
// byte-identical datasets from the same scenario and seed.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/testing/scratch.h"
#include "tests/testing/run_gvo.h"
#include "sensors/common/atomic_file.h"

namespace {

namespace fs = std::filesystem;

using Result = gvo::testing::GvoResult;

Result Gvo(const std::string& args) { return gvo::testing::RunGvo(args); }

class CliTest : public gvo::testing::ScratchDirTest {
 protected:
};

const std::string kDefault = std::string(GVO_SOURCE_DIR) + "/scenarios/default.yaml";

TEST_F(CliTest, UsageAndUnknownCommands) {
  EXPECT_EQ(Gvo("").status, 2);
  const Result help = Gvo("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.output.find("simulate"), std::string::npos);
  EXPECT_EQ(Gvo("simulate --help").status, 0);
  const Result bad = Gvo("frobnicate");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("unknown command 'frobnicate'"), std::string::npos);
}

TEST_F(CliTest, SimulateWritesTheDatasetAndIsByteIdentical) {
  const std::string a = (dir_ / "a").string(), b = (dir_ / "b").string();
  ASSERT_EQ(Gvo("simulate " + kDefault + " --out " + a + " --quiet").status, 0);
  ASSERT_EQ(Gvo("simulate " + kDefault + " --out " + b + " --quiet").status, 0);
  for (const char* f : {"gnss/obs.rnx", "gnss/nav.rnx", "truth.csv", "meta.yaml"}) {
    const std::string x = gvo::ReadFileOrThrow(a + "/" + f), y = gvo::ReadFileOrThrow(b + "/" + f);
    EXPECT_GT(x.size(), 100u) << f;
    EXPECT_TRUE(x == y) << f << " differs between two runs";
  }
  // a rerun replaces the folder whole
  ASSERT_EQ(Gvo("simulate " + kDefault + " --out " + a + " --quiet").status, 0);
  EXPECT_TRUE(fs::exists(a + "/truth.csv"));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos);
}

TEST_F(CliTest, BadInputExitsTwoWithTheFileLineAndKeyAndWritesNothing) {
  const std::string out = (dir_ / "out").string();
  const std::string unknown = Write("unknown.yaml", "name: x\ngnss:\n  elevation_mask: 10\n");
  Result r = Gvo("simulate " + unknown + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("unknown.yaml:3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gnss.elevation_mask"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("elevation_mask_deg"), std::string::npos) << "the expected keys are listed: " << r.output;
  EXPECT_FALSE(fs::exists(out));

  const std::string range = Write("range.yaml", "gnss:\n  interval_s: 0\n");
  r = Gvo("simulate " + range + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("range.yaml:2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("out of range"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));

  r = Gvo("simulate " + (dir_ / "missing.yaml").string() + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("missing.yaml: cannot open"), std::string::npos) << r.output;

  EXPECT_EQ(Gvo("simulate " + kDefault).status, 2);
  EXPECT_EQ(Gvo("simulate " + kDefault + " --out").status, 2);
  EXPECT_EQ(Gvo("simulate " + kDefault + " --out " + out + " --bogus").status, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliTest, NavigationFileThatDoesNotCoverTheRunIsBadInput) {
  // a nav file of our own, for 2020-12-01, used for a run in 2021
  const std::string ds = (dir_ / "ds").string();
  ASSERT_EQ(Gvo("simulate " + kDefault + " --out " + ds + " --quiet").status, 0);
  const std::string sc = Write("late.yaml", "gnss:\n  start: \"2021-06-01 00:00:00\"\n  nav_file: ds/gnss/nav.rnx\n");
  const Result r = Gvo("simulate " + sc + " --out " + (dir_ / "late").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("nav.rnx: no GPS or Galileo ephemeris is valid"), std::string::npos) << r.output;
  // and one that does cover it works, read back through the RINEX navigation reader
  const std::string ok = Write("same.yaml", "gnss:\n  nav_file: ds/gnss/nav.rnx\npath: {type: static, duration_s: 60}\n");
  EXPECT_EQ(Gvo("simulate " + ok + " --out " + (dir_ / "same").string() + " --quiet").status, 0);
}

}  // namespace

namespace {

TEST_F(CliTest, EstimateAndEvaluateEndToEnd) {
  const std::string ds = (dir_ / "ds").string();
  ASSERT_EQ(Gvo("simulate " + kDefault + " --out " + ds + " --quiet").status, 0);
  for (const char* m : {"spp", "doppler", "tdcp"}) {
    const std::string out = (dir_ / m).string();
    const Result r = Gvo("estimate --dataset " + ds + " --method " + m + " --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("per epoch median"), std::string::npos) << "timing report: " << r.output;
    for (const char* f : {"trajectory.tum", "antenna_ecef.csv", "satellites.csv", "solution.json"})
      EXPECT_TRUE(fs::exists(out + "/" + f)) << m << " " << f;
    // the body velocities of the continuous-time trajectory: TDCP only
    EXPECT_EQ(fs::exists(out + "/states.csv"), std::string(m) == "tdcp") << m;
  }
  // the same input gives the same trajectory bytes
  ASSERT_EQ(Gvo("estimate --dataset " + ds + " --method tdcp --out " + (dir_ / "tdcp2").string() + " --quiet").status, 0);
  EXPECT_TRUE(gvo::ReadFileOrThrow((dir_ / "tdcp/trajectory.tum").string()) ==
              gvo::ReadFileOrThrow((dir_ / "tdcp2/trajectory.tum").string()));
  const std::string ev = (dir_ / "ev").string();
  const Result r = Gvo("evaluate --estimate " + (dir_ / "tdcp").string() + " --estimate " + (dir_ / "doppler").string() +
                       " --truth " + ds + " --out " + ev + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"metrics.json", "overhead.png", "error_vs_distance.png", "segment_drift.png", "satellites.png"})
    EXPECT_TRUE(fs::exists(ev + "/" + f)) << f;
  // TDCP is interpolated along its WNOA trajectory, Doppler linearly
  const std::string metrics = gvo::ReadFileOrThrow(ev + "/metrics.json");
  EXPECT_NE(metrics.find("\"interpolation\": \"wnoa\""), std::string::npos);
  EXPECT_NE(metrics.find("\"interpolation\": \"linear\""), std::string::npos);
}

TEST_F(CliTest, EstimateBadInputExitsTwoWithAMessage) {
  const std::string ds = (dir_ / "ds").string();
  ASSERT_EQ(Gvo("simulate " + kDefault + " --out " + ds + " --quiet").status, 0);
  const std::string out = (dir_ / "est").string();
  auto expect_bad = [&](const std::string& args, const std::string& needle) {
    const Result r = Gvo("estimate " + args + " --out " + out);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  const std::string obs = ds + "/gnss/obs.rnx", nav = ds + "/gnss/nav.rnx";
  expect_bad("--dataset " + ds + " --method kalman", "'kalman' is not one of");
  expect_bad("--dataset " + ds, "expected --method");
  expect_bad("--obs " + obs + " --method tdcp", "--obs and --nav go together");
  expect_bad("--dataset " + ds + " --method tdcp --lever-arm 1,2", "--lever-arm");
  // a navigation file with no ephemeris for these observations
  std::string nav_text = gvo::ReadFileOrThrow(nav);
  const std::string empty_nav = Write("empty.nav", nav_text.substr(0, nav_text.find('\n', nav_text.find("END OF HEADER")) + 1));
  expect_bad("--obs " + obs + " --nav " + empty_nav + " --method spp", "no ephemeris matches");
  // observations without L1 phase, for a phase method
  std::string obs_text = gvo::ReadFileOrThrow(obs);
  std::string no_phase;
  std::istringstream in(obs_text);
  std::string line;
  bool body = false;
  while (std::getline(in, line)) {
    if (body && !line.empty() && line[0] != '>' && line.size() > 3 + 32) line.replace(3 + 16, 16, std::string(16, ' '));
    if (line.find("END OF HEADER") != std::string::npos) body = true;
    no_phase += line + "\n";
  }
  expect_bad("--obs " + Write("nophase.obs", no_phase) + " --nav " + nav + " --method tdcp", "no L1 carrier phase");
  EXPECT_EQ(Gvo("estimate --obs " + (dir_ / "nophase.obs").string() + " --nav " + nav + " --method spp --out " +
                (dir_ / "spp_ok").string() + " --quiet").status, 0)
      << "SPP does not need the phase";
  // a corrupt observation line
  std::string corrupt = obs_text;
  corrupt.replace(corrupt.find("> 2020 12 01 14 00 10"), 21, "> 2020 12 01 1x 00 10");
  expect_bad("--obs " + Write("corrupt.obs", corrupt) + " --nav " + nav + " --method tdcp", "corrupt.obs:");
  // parameters out of range and unknown
  expect_bad("--dataset " + ds + " --method tdcp --params " + Write("p1.yaml", "tdcp:\n  window_s: 0\n"), "p1.yaml:2");
  expect_bad("--dataset " + ds + " --method tdcp --params " + Write("p2.yaml", "tdcp:\n  windw_s: 5\n"), "unknown key");
  expect_bad("--dataset " + ds + " --method tdcp --params " + Write("p3.yaml", "tdcp: {robust: tukey}\n"), "'tukey' is not one of");
  expect_bad("--dataset " + ds + " --method tdcp --params " + Write("p3b.yaml", "tdcp: {dd_covariance: block}\n"),
             "'block' is not one of");
  expect_bad("--dataset " + ds + " --method tdcp --params " + Write("p4.yaml", "lever_arm_m: [0.6, 0]\n"), "p4.yaml:1");
  expect_bad("--dataset " + ds + " --method tdcp --params " + Write("p5.yaml", "lever_arm_m: [0.6, 0, 11]\n"), "lever_arm_m");
  // a bad lever arm in the DATASET's meta.yaml is bad input too (the one strict reader), naming the key
  const std::string meta_path = ds + "/meta.yaml";
  std::string meta = gvo::ReadFileOrThrow(meta_path);
  const size_t at = meta.find("r_rv_inv_m: [0.6,");
  ASSERT_NE(at, std::string::npos);
  meta.replace(at, std::string("r_rv_inv_m: [0.6,").size(), "r_rv_inv_m: [zero,");
  std::ofstream(meta_path) << meta;
  expect_bad("--dataset " + ds + " --method tdcp", "r_rv_inv_m");
}

}  // namespace
