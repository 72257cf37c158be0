// `gvo run`: a scenario from simulation to report, several scenarios to a
// summary, determinism, and the errors and warnings of bad input.
#include "tools/pipeline/run.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"
#include "tools/pipeline/estimate_vo.h"
#include "tools/dataset/stereo_folder.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;
using gvo::testing::ExpectInputError;

using gvo::testing::Slurp;

// A short MuJoCo drive on the campus (about 70 m), GPS only.
const char* kShort =
    "name: short\nseed: 5\n"
    "path: {waypoints: [[0, 0], [40, 0], [40, 25]], start_wait_s: 3, end_wait_s: 2}\n"
    "gnss: {constellations: [gps]}\n";

class RunTest : public testing::ScratchDirTest {};

TEST_F(RunTest, OneScenarioGivesAReportWithEveryMethod) {
  const Scenario s = ParseScenario(kShort, Write("short.yaml", kShort), Path(""));
  const RunFigures f = RunScenario(s, Path("out"), RunOptions{});
  for (const char* file : {"report.md", "run.json", "dataset/gnss/obs.rnx", "dataset/truth.csv", "dataset/sim/world.xml",
                           "tdcp/trajectory.tum", "doppler/antenna_ecef.csv", "spp/solution.json",
                           "evaluation/metrics.json", "evaluation/overhead.png"})
    EXPECT_TRUE(fs::exists(Path("out/") + file)) << file;
  ASSERT_EQ(f.methods.size(), 3u);
  const std::string report = Slurp(Path("out/report.md"));
  for (const char* label : {"| spp |", "| doppler |", "| tdcp |", "satellites with L1 phase", "cross-track"})
    EXPECT_NE(report.find(label), std::string::npos) << label;
  EXPECT_GT(f.distance_m, 60.0);
  EXPECT_GE(f.sats_min, 1);
  EXPECT_LE(f.sats_max, 14);
  // the figures the report shows come from the evaluation: TDCP beats Doppler and SPP over 25 m
  const auto& spp = f.methods[0].drift[0];
  const auto& dop = f.methods[1].drift[0];
  const auto& tdcp = f.methods[2].drift[0];
  ASSERT_GT(tdcp.count, 0u);
  EXPECT_LT(tdcp.mean_m, dop.mean_m);
  EXPECT_LT(tdcp.mean_m, spp.mean_m);
  const auto j = nlohmann::json::parse(Slurp(Path("out/run.json")));
  EXPECT_EQ(j["methods"][2]["label"], "tdcp");
  EXPECT_DOUBLE_EQ(j["methods"][2]["drift"][0]["mean_m"].get<double>(), tdcp.mean_m);
  EXPECT_TRUE(f.warnings.empty());
}

// The stereo methods in `gvo run`: rendered images, VO once for all of them, and
// the three in the report and the metrics; a scenario without the camera is refused.
TEST_F(RunTest, StereoMethodsRunOnTheRenderedImages) {
  const std::string text =
      "name: stereo\nseed: 6\n"
      "path: {waypoints: [[0, 0], [14, 0]], start_wait_s: 2}\n"
      "gnss: {constellations: [gps]}\n"
      "evaluation: {segment_lengths_m: [5], segment_spacing_m: 2, vo_align_m: 3}\n"
      "camera: {enabled: true}\n"
      "estimators: [tdcp, vo, tdcp+vo, tdcp+vo_tight]\n";
  const Scenario s = ParseScenario(text, Write("stereo.yaml", text), Path(""));
  const RunFigures f = RunScenario(s, Path("out"), RunOptions{});
  ASSERT_EQ(f.methods.size(), 4u);
  EXPECT_GT(f.stereo_frames, 200);
  EXPECT_EQ(f.methods[1].epochs, static_cast<size_t>(f.stereo_frames));  // one VO pose per pair
  const std::string report = Slurp(Path("out/report.md"));
  for (const char* m : {"| vo |", "| tdcp+vo |", "| tdcp+vo_tight |"}) EXPECT_NE(report.find(m), std::string::npos) << m;
  const std::string vo = Slurp(Path("out/vo/solution.json"));
  EXPECT_NE(vo.find("\"ok\""), std::string::npos);
  EXPECT_NE(Slurp(Path("out/tdcp+vo_tight/solution.json")).find("\"vo_landmark_factors\": "), std::string::npos);
  // VO over 5 m sections of a straight textured drive: measured 0.027 m (0.55 %) mean when written
  ASSERT_FALSE(f.methods[1].drift.empty());
  EXPECT_EQ(f.methods[1].drift[0].count, 3u);  // the first two have no 3 m of truth before them to align on
  EXPECT_LT(f.methods[1].drift[0].mean_m, 0.06);
  EXPECT_LT(f.methods[1].drift[0].max_m, 0.1);
  // VO ran on the pairs in memory, beside the renderer: the same poses as VO on the dataset's PNGs
  const StereoFolder folder = OpenStereoFolder(Path("out/dataset"));
  WriteVoEstimate(Path("vo_png"), folder, RunVo(folder, est::VoOptions{}, false), est::VoOptions{});
  const std::string tum = Slurp(Path("out/vo/trajectory.tum"));
  EXPECT_EQ(tum, Slurp(Path("vo_png/trajectory.tum")));
  // camera.in_memory: no PNG written, and the same estimates
  std::string mem_text = text;
  mem_text.replace(mem_text.find("camera: {enabled: true}"), 23, "camera: {enabled: true, in_memory: true}");
  const Scenario sm = ParseScenario(mem_text, Write("stereo_mem.yaml", mem_text), Path(""));
  const RunFigures fm = RunScenario(sm, Path("mem"), RunOptions{});
  EXPECT_EQ(fm.stereo_frames, f.stereo_frames);
  EXPECT_EQ(fm.png_frames, 0);
  EXPECT_EQ(f.png_frames, f.stereo_frames);
  EXPECT_FALSE(fs::exists(Path("mem/dataset/stereo/left")));
  EXPECT_TRUE(fs::exists(Path("mem/dataset/stereo/calib.yaml")));
  EXPECT_NE(Slurp(Path("mem/report.md")).find("camera.in_memory"), std::string::npos);
  EXPECT_EQ(Slurp(Path("mem/vo/trajectory.tum")), tum);
  EXPECT_EQ(Slurp(Path("mem/tdcp+vo_tight/trajectory.tum")), Slurp(Path("out/tdcp+vo_tight/trajectory.tum")));
  // in memory VO runs once: stereo methods with other parameters are refused
  const std::string two = mem_text.substr(0, mem_text.find("estimators:")) +
                          "estimators:\n  - vo\n  - {method: tdcp+vo, params: {vo: {sigma_px: 2}}}\n";
  ExpectInputError([&] { RunScenario(ParseScenario(two, Write("two.yaml", two), Path("")), Path("two"), RunOptions{}); },
                   {"two.yaml", "estimators[1]", "camera.in_memory runs VO once"});
  EXPECT_FALSE(fs::exists(Path("two")));
  const std::string bad = "name: nocam\npath: {waypoints: [[0, 0], [10, 0]]}\nestimators: [tdcp, vo]\n";
  ExpectInputError([&] { ParseScenario(bad, Write("nocam.yaml", bad), Path("")); },
                   {"nocam.yaml", "estimators[1]", "method vo needs stereo images", "camera: {enabled: true}"});
}

TEST_F(RunTest, TheSameScenarioGivesByteIdenticalOutputs) {
  const Scenario s = ParseScenario(kShort, Write("short.yaml", kShort), Path(""));
  RunScenario(s, Path("a"), RunOptions{});
  RunScenario(s, Path("b"), RunOptions{});
  // everything but the wall-clock timing (report.md, run.json and solution.json carry it)
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(Path("a"))) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), Path("a")).string();
    const std::string name = e.path().filename().string();
    if (name == "report.md" || name == "run.json" || name == "solution.json") continue;
    ++compared;
    EXPECT_EQ(Slurp(e.path().string()), Slurp(Path("b/") + rel)) << rel << " differs between two runs";
  }
  EXPECT_GT(compared, 15);
}

// The world.xml of a dataset loads on its own in Debian's MuJoCo tools (the
// viewer, mujoco-simulate, uses the same loader as mujoco-compile).
TEST_F(RunTest, TheWrittenWorldLoadsInDebiansMujocoTools) {
  if (std::system("command -v mujoco-compile >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "mujoco-compile not found (Debian package libmujoco-samples; tools/setup.sh installs it)";
  const Scenario s = ParseScenario(kShort, Write("short.yaml", kShort), Path(""));
  RunScenario(s, Path("out"), RunOptions{});
  const std::string cmd = "cd " + Path("") + " && mujoco-compile out/dataset/sim/world.xml world.mjb > compile.log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << Slurp(Path("compile.log"));
  EXPECT_GT(fs::file_size(Path("world.mjb")), 1000u);
}

TEST_F(RunTest, APathThatLeavesTheWorldIsBadInputAndWritesNothing) {
  const std::string text = std::string(kShort) + "world: {max_m: [30, 100]}\n";
  const Scenario s = ParseScenario(text, Write("leave.yaml", text), Path(""));
  ExpectInputError([&] { RunScenario(s, Path("out"), RunOptions{}); },
                   {"leave.yaml", "path.waypoints[1] (40.0, 0.0) m leaves the world"});
  EXPECT_FALSE(fs::exists(Path("out")));
}

TEST_F(RunTest, APathThroughABuildingIsBadInput) {
  const std::string text = std::string(kShort) + "world: {buildings: [{centre_m: [20, 0], size_m: [4, 4, 10]}]}\n";
  const Scenario s = ParseScenario(text, Write("wall.yaml", text), Path(""));
  ExpectInputError([&] { RunScenario(s, Path("out"), RunOptions{}); }, {"wall.yaml", "building 0 (world.buildings)"});
}

TEST_F(RunTest, ABrokenMjcfIncludeNamesTheFile) {
  Write("extra.xml", "<mujoco><worldbody><geom type=\"box\" size=\"1 1 1\"></worldbody></mujoco>\n");
  const std::string text = std::string(kShort) + "world: {include_mjcf: extra.xml}\n";
  const Scenario s = ParseScenario(text, Write("inc.yaml", text), Path(""));
  ExpectInputError([&] { RunScenario(s, Path("out"), RunOptions{}); },
                   {"world.include_mjcf", "extra.xml", "MuJoCo could not load the model"});
  EXPECT_FALSE(fs::exists(Path("out")));
}

TEST_F(RunTest, AStuckVehicleIsAWarningInTheReport) {
  const std::string text = std::string(kShort) + "vehicle: {wheel_torque_max_nm: 5, stuck_after_s: 5}\n";
  const Scenario s = ParseScenario(text, Write("stuck.yaml", text), Path(""));
  const RunFigures f = RunScenario(s, Path("out"), RunOptions{});
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_NE(f.warnings[0].find("stuck"), std::string::npos) << f.warnings[0];
  const std::string report = Slurp(Path("out/report.md"));
  EXPECT_NE(report.find("**WARNING:** the vehicle is stuck"), std::string::npos) << report.substr(0, 800);
  EXPECT_NE(Slurp(Path("out/dataset/meta.yaml")).find("the vehicle is stuck"), std::string::npos);
}

TEST_F(RunTest, BadEstimatorParametersFailBeforeTheSimulation) {
  const std::string text = std::string(kShort) + "estimators: [{method: tdcp, params: {tdcp: {window_s: -1}}}]\n";
  const Scenario s = ParseScenario(text, Write("p.yaml", text), Path(""));
  ExpectInputError([&] { RunScenario(s, Path("out"), RunOptions{}); }, {"p.yaml", "estimators[0].params", "window_s"});
  EXPECT_FALSE(fs::exists(Path("out")));
}

TEST_F(RunTest, ScenarioListsAndLabels) {
  EXPECT_THROW(ParseScenario("estimators: [vo_magic]\n", "x.yaml", ""), InputError);
  EXPECT_THROW(ParseScenario("estimators: [tdcp, tdcp]\n", "x.yaml", ""), InputError);  // the same label twice
  const Scenario s = ParseScenario("estimators: [tdcp, {method: tdcp, label: tdcp_paper, params: {tdcp: "
                                   "{doppler_sigma_mps: 0}}}]\nevaluation: {segment_lengths_m: [50], "
                                   "segment_spacing_m: 50}\n",
                                   "x.yaml", "");
  ASSERT_EQ(s.estimators.size(), 2u);
  EXPECT_EQ(s.estimators[1].label, "tdcp_paper");
  EXPECT_NE(s.estimators[1].params_yaml.find("doppler_sigma_mps"), std::string::npos);
  EXPECT_EQ(s.evaluation.segment_lengths_m, std::vector<double>{50.0});
  fs::create_directories(Path("empty"));
  EXPECT_THROW(ScenarioFiles(Path("empty")), InputError);
  EXPECT_THROW(ScenarioFiles(Path("missing.yaml")), InputError);
}

TEST(RunSummary, PoolsTheSegmentsOfEveryRun) {
  RunFigures a, b;
  a.name = "a";
  b.name = "b";
  MethodFigures m;
  m.label = "tdcp";
  MethodFigures::Drift d;
  d.length_m = 50;
  d.count = 1;
  d.mean_m = 0.1;
  d.mean_pct = 0.2;
  d.errors_m = {0.1};
  m.drift = {d};
  a.methods = {m};
  d.count = 3;
  d.errors_m = {0.2, 0.3, 0.4};
  d.mean_m = 0.3;
  m.drift = {d};
  b.methods = {m};
  const std::string md = SummaryMarkdown({a, b});
  // pooled mean over the 4 segments: (0.1 + 0.2 + 0.3 + 0.4) / 4 = 0.25 m = 0.50 % of 50 m
  EXPECT_NE(md.find("**0.250 m (0.50 %)**, n=4"), std::string::npos) << md;
  EXPECT_EQ(md.find("pooled, all runs"), std::string::npos) << "one group: one pooled row";
  // two folders: a pooled row for each, then one for all
  a.group = "first";
  b.group = "second";
  const std::string md2 = SummaryMarkdown({a, b});
  EXPECT_NE(md2.find("| **pooled first** | | | **0.100 m (0.20 %)**, n=1 |"), std::string::npos) << md2;
  EXPECT_NE(md2.find("| **pooled second** | | | **0.300 m (0.60 %)**, n=3 |"), std::string::npos) << md2;
  EXPECT_NE(md2.find("| **pooled, all runs** | | | **0.250 m (0.50 %)**, n=4 |"), std::string::npos) << md2;
}

}  // namespace
}  // namespace gvo::tools
