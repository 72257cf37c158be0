// gvo gnss-compare: rows, means, relative differences and verdicts computed by hand from
// hand-written stats.json documents; the DD bins pooled by count; the real logs against a
// simulated UrbanNav-like drive; bad input.
#include "tools/gnss_quality/gnss_compare.h"
#include "tools/cli/commands.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

using nlohmann::json;

json Doc(double phase, double arc_mean, double dd_median_m, json bins = json::array()) {
  json sys = {{"phase_availability", phase},
              {"arcs", {{"mean", arc_mean}, {"count", 10}, {"breaks", {{"lli", 2}}}}},
              {"dd", {{"residual_m", {{"median_abs", dd_median_m}}}, {"settled_by_motion", bins}}}};
  return {{"tool", "gvo gnss-stats"}, {"systems", {{"G", sys}}}};
}

const CompareRow* Row(const GnssCompare& c, const std::string& name) {
  for (const auto& r : c.rows)
    if (r.name == name) return &r;
  return nullptr;
}

TEST(GnssCompare, RowsAreTheRunsMeanAgainstTheRealValue) {
  const json real = Doc(0.5, 8.0, 0.012);
  // phase 0.6 and 0.7: mean 65 %, +30 % of 50 % (inside, the bound is inclusive); arcs 12 and 14:
  // 13 against 8, +62.5 % (outside); DD median 10 and 14 mm: 12 mm, 0 %
  const std::vector<json> sims = {Doc(0.6, 12.0, 0.010), Doc(0.7, 14.0, 0.014)};
  const GnssCompare c = CompareGnssStats(real, sims, "G", 0.3);
  const CompareRow* phase = Row(c, "phase present");
  ASSERT_NE(phase, nullptr);
  EXPECT_DOUBLE_EQ(phase->real, 50.0);
  EXPECT_DOUBLE_EQ(phase->sim_mean, 65.0);
  EXPECT_DOUBLE_EQ(phase->sim_min, 60.0);
  EXPECT_DOUBLE_EQ(phase->sim_max, 70.0);
  EXPECT_NEAR(phase->rel_diff, 0.3, 1e-12);
  EXPECT_TRUE(phase->within);
  const CompareRow* arcs = Row(c, "mean phase arc");
  ASSERT_NE(arcs, nullptr);
  EXPECT_DOUBLE_EQ(arcs->rel_diff, 0.625);
  EXPECT_FALSE(arcs->within);
  const CompareRow* dd = Row(c, "DD median abs");
  ASSERT_NE(dd, nullptr);
  EXPECT_NEAR(dd->real, 12.0, 1e-12);
  EXPECT_NEAR(dd->rel_diff, 0.0, 1e-12);
  // arcs begun by LLI: 2 of 10 on both sides
  const CompareRow* lli = Row(c, "arcs begun by LLI bit 0 right after a phase");
  ASSERT_NE(lli, nullptr);
  EXPECT_DOUBLE_EQ(lli->real, 20.0);
  EXPECT_TRUE(lli->within);
  // statistics neither side has are left out; compared and within are counted
  EXPECT_EQ(Row(c, "C/N0 median"), nullptr);
  EXPECT_EQ(c.compared, 4u);
  EXPECT_EQ(c.within, 3u);
  // a tighter tolerance turns the phase row
  EXPECT_FALSE(Row(CompareGnssStats(real, sims, "G", 0.29), "phase present")->within);
}

TEST(GnssCompare, RealZeroOrMissingIsNotCompared) {
  json real = Doc(0.0, 8.0, 0.012);
  real["systems"]["G"].erase("arcs");
  const GnssCompare c = CompareGnssStats(real, {Doc(0.6, 12.0, 0.010)}, "G", 0.3);
  const CompareRow* phase = Row(c, "phase present");
  ASSERT_NE(phase, nullptr);
  EXPECT_FALSE(phase->compared);
  EXPECT_TRUE(std::isnan(phase->rel_diff));
  const CompareRow* arcs = Row(c, "mean phase arc");
  ASSERT_NE(arcs, nullptr);  // the runs have it
  EXPECT_TRUE(std::isnan(arcs->real));
  EXPECT_FALSE(arcs->compared);
  const std::string md = GnssCompareMarkdown(c, "real.json", {"a.json"});
  EXPECT_NE(md.find("| phase present | % | 0 | 60 | n/a | n/a |"), std::string::npos) << md;
}

TEST(GnssCompare, BinsArePooledByCount) {
  const json bin_real = json::array({{{"lo", 0}, {"hi", 1}, {"count", 100}, {"share_over_threshold", 0.03},
                                      {"median_abs_m", 0.004}}});
  // 30 DDs at 10 % (median 5 mm) and 10 at 50 % (median 9 mm): 40 DDs, 20 %, 6 mm
  const json a = json::array({{{"lo", 0}, {"hi", 1}, {"count", 30}, {"share_over_threshold", 0.1},
                               {"median_abs_m", 0.005}}});
  const json b = json::array({{{"lo", 0}, {"hi", 1}, {"count", 10}, {"share_over_threshold", 0.5},
                               {"median_abs_m", 0.009}}});
  const GnssCompare c =
      CompareGnssStats(Doc(0.5, 8, 0.01, bin_real), {Doc(0.5, 8, 0.01, a), Doc(0.5, 8, 0.01, b)}, "G", 0.3);
  ASSERT_EQ(c.bins.size(), 1u);
  EXPECT_EQ(c.bins[0].table, "settled DDs by motion");
  EXPECT_EQ(c.bins[0].bin, "standing");
  EXPECT_DOUBLE_EQ(c.bins[0].real_count, 100.0);
  EXPECT_DOUBLE_EQ(c.bins[0].sim_count, 40.0);
  EXPECT_NEAR(c.bins[0].sim_share, 0.2, 1e-12);
  EXPECT_NEAR(c.bins[0].sim_median_m, 0.006, 1e-12);
}

TEST(GnssCompare, NotAStatsFileOrNoSuchSystemIsAnInputError) {
  const json good = Doc(0.5, 8, 0.01);
  EXPECT_THROW(CompareGnssStats(json{{"tool", "gvo run"}}, {good}, "G", 0.3, "r.json"), InputError);
  EXPECT_THROW(CompareGnssStats(good, {good}, "E", 0.3), InputError);
  EXPECT_THROW(CompareGnssStats(good, {}, "G", 0.3), InputError);
  EXPECT_THROW(CompareGnssStats(good, {good}, "G", 0.0), InputError);
  // a "tool" that is not a string, bins without numbers: refused or labelled, never a crash
  EXPECT_THROW(CompareGnssStats(json{{"tool", 5}, {"systems", {{"G", json::object()}}}}, {good}, "G", 0.3),
               InputError);
  const json odd_bins = json::array({{{"lo", "x"}, {"count", "many"}}, {{"lo", 1e300}}, json::array()});
  const GnssCompare c = CompareGnssStats(Doc(0.5, 8, 0.01, odd_bins), {Doc(0.5, 8, 0.01, odd_bins)}, "G", 0.3);
  ASSERT_EQ(c.bins.size(), 3u);
  EXPECT_EQ(c.bins[0].bin, "?");
  EXPECT_EQ(c.bins[1].bin, "?");
  (void)GnssCompareMarkdown(c, "a", {"b"});
  try {
    CompareGnssStats(good, {json::array()}, "G", 0.3, "real", {"sims/a/stats.json"});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sims/a/stats.json"), std::string::npos) << e.what();
  }
}

// Random documents never crash the comparison: they are compared or refused.
TEST(GnssCompare, FuzzedDocumentsAreComparedOrRefused) {
  std::mt19937 rng(11);
  const json base = Doc(0.5, 8.0, 0.012);
  for (int i = 0; i < 2000; ++i) {
    std::string text = base.dump();
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits; ++e) text[rng() % text.size()] = static_cast<char>(32 + rng() % 95);
    json doc;
    try {
      doc = json::parse(text);
    } catch (const json::parse_error&) {
      continue;  // the command refuses these (RunGnssCompareCommand, below)
    }
    try {
      const GnssCompare c = CompareGnssStats(base, {doc}, "G", 0.3);
      (void)GnssCompareMarkdown(c, "a", {"b"});
      (void)GnssCompareJson(c, "a", {"b"});
    } catch (const InputError&) {
    } catch (const json::exception& ex) {
      FAIL() << "json exception on " << text << ": " << ex.what();
    }
  }
}

class GnssCompareCliTest : public testing::ScratchDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = Path(name);
    std::ofstream(p) << text;
    return p;
  }
};

TEST_F(GnssCompareCliTest, WritesTheComparisonAndRefusesBadInputWithExitTwo) {
  const std::string real = Write("real.json", Doc(0.5, 8.0, 0.012).dump());
  const std::string a = Write("a.json", Doc(0.6, 12.0, 0.010).dump());
  const std::string b = Write("b.json", Doc(0.7, 14.0, 0.014).dump());
  auto r = gvo::testing::RunGvo("gnss-compare --real " + real + " --sim " + a + "," + b + " --out " + Path("out"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("3 of 4 statistics within +-30 %"), std::string::npos) << r.output;
  std::ifstream md(Path("out/compare.md"));
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| mean phase arc | epochs | 8 | 13 (12-14) | +62 % | **no** |"), std::string::npos) << text;
  const json j = json::parse(std::ifstream(Path("out/compare.json")));
  EXPECT_EQ(j["within"], 3);
  // bad input: exit 2, the file or option named, nothing written
  const std::string broken = Write("broken.json", "{\"tool\": \"gvo gnss-stats\", ");
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"--real " + broken + " --sim " + a, "broken.json"},
           {"--real " + real + " --sim " + Path("none.json"), "none.json"},
           {"--real " + real + " --sim " + a + " --system R", "--system"},
           {"--real " + real + " --sim " + a + " --tolerance -1", "--tolerance"},
           {"--real " + real, "--sim"},
           {"--real " + real + " --sim " + a + ",", "--sim"},
       }) {
    auto bad = gvo::testing::RunGvo("gnss-compare " + args + " --out " + Path("bad"));
    EXPECT_EQ(bad.status, 2) << args << "\n" << bad.output;
    EXPECT_NE(bad.output.find(needle), std::string::npos) << bad.output;
    EXPECT_FALSE(std::filesystem::exists(Path("bad")));
  }
}

}  // namespace
}  // namespace gvo::tools
