// The side-by-side rows of the compare commands: the runs' mean, the relative difference and
// the inclusive verdict, the JSON paths, and the number format.
#include "tools/eval/side_by_side.h"

#include <cmath>

#include <gtest/gtest.h>

namespace gvo::tools {
namespace {

TEST(SideBySide, RowsOfRunsWithGaps) {
  const CompareRow r = MakeCompareRow("noise", "grey level", 2.0, {1.0, NAN, 2.0}, 0.25);
  EXPECT_EQ(r.sims.size(), 2u);
  EXPECT_DOUBLE_EQ(r.sim_mean, 1.5);
  EXPECT_DOUBLE_EQ(r.sim_min, 1.0);
  EXPECT_DOUBLE_EQ(r.sim_max, 2.0);
  EXPECT_DOUBLE_EQ(r.rel_diff, -0.25);
  EXPECT_TRUE(r.compared);
  EXPECT_TRUE(r.within);  // the tolerance is inclusive
  EXPECT_FALSE(MakeCompareRow("x", "", 2.0, {1.0}, 0.25).within);
  const CompareRow zero = MakeCompareRow("dark", "%", 0.0, {0.0}, 0.3);
  EXPECT_FALSE(zero.compared);  // no relative difference to a zero
  EXPECT_TRUE(std::isnan(zero.rel_diff));
  const CompareRow none = MakeCompareRow("y", "", 1.0, {NAN}, 0.3);
  EXPECT_TRUE(std::isnan(none.sim_mean));
  EXPECT_FALSE(none.compared);
}

TEST(SideBySide, JsonPathsAndMarkdown) {
  const auto j = nlohmann::json::parse(R"({"a": {"b": [1.5, {"c": 3}]}, "s": "text"})");
  EXPECT_DOUBLE_EQ(JsonNumberAt(j, "a.b.0"), 1.5);
  EXPECT_DOUBLE_EQ(JsonNumberAt(j, "a.b.1.c"), 3.0);
  EXPECT_TRUE(std::isnan(JsonNumberAt(j, "a.b.2")));
  EXPECT_TRUE(std::isnan(JsonNumberAt(j, "s")));
  EXPECT_EQ(FormatCompareNumber(-0.0001, "%.1f"), "0.0");
  EXPECT_EQ(FormatCompareNumber(1234.6), "1235");
  EXPECT_EQ(FormatCompareNumber(NAN), "n/a");
  const std::vector<CompareRow> rows = {MakeCompareRow("a", "px", 10.0, {11.0}, 0.3),
                                        MakeCompareRow("b", "px", 10.0, {20.0}, 0.3)};
  const std::string md = CompareRowsMarkdown(rows, 0.3);
  EXPECT_EQ(md.rfind("**1 of 2 statistics within +-30 %.** Outside: b (+100 %).", 0), 0u) << md;
  const nlohmann::json js = CompareRowsJson(rows);
  ASSERT_EQ(js.size(), 2u);
  EXPECT_EQ(js[1]["within"], false);
  EXPECT_DOUBLE_EQ(js[1]["rel_diff"].get<double>(), 1.0);
}

}  // namespace
}  // namespace gvo::tools
