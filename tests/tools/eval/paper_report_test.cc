// `gvo paper-report`: the paper's tables and figures from `gvo run` folders. The
// figures it recomputes agree with each run's own evaluation (a second path
// through the scenario's evaluation settings), the dropout window is found from
// the satellites, the output is byte-identical on a second pass, and bad folders
// are named.
#include "tools/eval/paper_report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;
using gvo::testing::ExpectInputError;

using gvo::testing::Slurp;

class PaperReportTest : public testing::ScratchDirTest {
 protected:
  RunFigures RunOne(const std::string& name, const std::string& body) {
    const std::string text = "name: " + name + "\n" + body;
    const Scenario s = ParseScenario(text, Write(name + ".yaml", text), Path(""));
    RunOptions ro;
    ro.quiet = true;
    return RunScenario(s, Path("runs/" + name), ro);
  }
  static const MethodFigures& Method(const RunFigures& f, const std::string& label) {
    for (const auto& m : f.methods)
      if (m.label == label) return m;
    throw std::runtime_error("no method " + label);
  }
};

TEST_F(PaperReportTest, RegeneratesTheTablesFromTheRuns) {
  const RunFigures cmp = RunOne("comparison_t",
                                "seed: 3\npath: {waypoints: [[0, 0], [60, 0], [60, 55]], start_wait_s: 3}\n"
                                "gnss: {constellations: [gps]}\n"
                                "evaluation: {segment_lengths_m: [25, 50], segment_spacing_m: 50, "
                                "segment_offset_m: 10}\n");
  const RunFigures gps = RunOne("gps_only_t",
                                "seed: 4\npath: {waypoints: [[0, 0], [35, 0], [35, 25]], start_wait_s: 3}\n"
                                "gnss: {constellations: [gps]}\n"
                                "evaluation: {segment_lengths_m: [50], segment_spacing_m: 500}\n");
  RunOne("dropout_t",
         "seed: 5\npath: {waypoints: [[0, 0], [40, 0]], start_wait_s: 3}\n"
         "gnss: {constellations: [gps], dropouts: [{start_s: 12, duration_s: 10, keep: 0}]}\n");
  PaperReportOptions o;
  o.long_run_m = 50.0;  // the short GPS-only run stands in for the paper's 250 m
  const PaperReportSummary s = WritePaperReport({Path("runs")}, Path("report"), o);
  EXPECT_EQ(s.comparison_runs, 1);
  EXPECT_EQ(s.gps_only_runs, 1);
  EXPECT_EQ(s.dropout_runs, 1);
  for (const char* f : {"report.md", "fig1_error_vs_distance.png", "fig6_gps_only_error.png",
                        "fig7_overhead_comparison_t.png", "fig7_overhead_gps_only_t.png", "fig8_satellites_vs_error.png",
                        "fig9_dropout_t.png"})
    EXPECT_TRUE(fs::exists(Path("report/") + f)) << f;
  // the 50 m sections: the run's own evaluation (its scenario's settings) gives the same mean
  const auto& tdcp50 = Method(cmp, "tdcp").drift[1];
  ASSERT_EQ(tdcp50.length_m, 50.0);
  EXPECT_EQ(s.sections, static_cast<int>(tdcp50.count));
  EXPECT_GE(s.sections, 2);
  EXPECT_NEAR(s.tdcp_50m_mean_pct, tdcp50.mean_pct, 1e-9);
  if (s.sections >= 3) EXPECT_TRUE(s.satellites_r >= -1.0 && s.satellites_r <= 1.0) << s.satellites_r;
  else EXPECT_TRUE(std::isnan(s.satellites_r)) << "r needs 3 sections";
  const std::string report = Slurp(Path("report/report.md"));
  // the GPS-only error at the long-run length, as the run's own 50 m segment from the start
  const auto& gps50 = Method(gps, "tdcp").drift[0];
  ASSERT_EQ(gps50.count, 1u);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "| %.3f m |", gps50.errors_m[0]);
  EXPECT_NE(report.find(buf), std::string::npos) << buf << "\n" << report;
  // the dropout window (12 s to 22 s), seen in the TDCP satellite counts: no pair at 12..22 s (the
  // epoch at 22 s has phase again, but no previous epoch to difference with)
  EXPECT_NE(report.find("| dropout_t | 12-22 s, 0 sats |"), std::string::npos) << report;
  for (const char* t : {"0.57 % / 0.56 %", "TDCP better on 14 of 15", "r = -0.10", "mean 0.78 m", "TDCP+VO is barely affected"})
    EXPECT_NE(report.find(t), std::string::npos) << t;
  // byte-identical on a second pass
  WritePaperReport({Path("runs")}, Path("again"), o);
  for (const char* f : {"report.md", "fig1_error_vs_distance.png", "fig9_dropout_t.png"})
    EXPECT_EQ(Slurp(Path("report/") + f), Slurp(Path("again/") + f)) << f;
  // the same dropout scenario at a second seed pools with the first; both are labelled by seed
  const std::string body =
      "seed: 6\npath: {waypoints: [[0, 0], [40, 0]], start_wait_s: 3}\n"
      "gnss: {constellations: [gps], dropouts: [{start_s: 12, duration_s: 10, keep: 0}]}\n";
  const std::string text = "name: dropout_t\n" + body;
  RunOptions ro;
  ro.quiet = true;
  RunScenario(ParseScenario(text, Write("seed6/dropout_t.yaml", text), Path("")), Path("runs2/dropout_t"), ro);
  const PaperReportSummary two = WritePaperReport({Path("runs"), Path("runs2")}, Path("two"), o);
  EXPECT_EQ(two.dropout_runs, 2);
  for (const char* f : {"fig9_dropout_t_seed5.png", "fig9_dropout_t_seed6.png"})
    EXPECT_TRUE(fs::exists(Path("two/") + f)) << f;
  const std::string r2 = Slurp(Path("two/report.md"));
  for (const char* t : {"| dropout_t (seed 5) |", "| dropout_t (seed 6) |", "(n=2)"})
    EXPECT_NE(r2.find(t), std::string::npos) << t << "\n" << r2;
}

TEST_F(PaperReportTest, BadFoldersAreNamed) {
  fs::create_directories(Path("empty"));
  ExpectInputError([&] { WritePaperReport({Path("empty")}, Path("out")); }, {"no comparison_*", "gvo run"});
  ExpectInputError([&] { WritePaperReport({Path("missing")}, Path("out")); }, {"missing", "not a folder"});
  fs::create_directories(Path("broken/run/dataset"));
  Write("broken/run/run.json", "{\"name\": ");
  ExpectInputError([&] { WritePaperReport({Path("broken")}, Path("out")); }, {"broken/run/run.json", "expected the JSON"});
  EXPECT_FALSE(fs::exists(Path("out")));
}

}  // namespace
}  // namespace gvo::tools
