#include "tools/io/csv.h"

#include <gtest/gtest.h>

namespace gvo::tools {
namespace {

TEST(Csv, TrimAndSplit) {
  EXPECT_EQ(Trim("  a b \t\r"), "a b");
  EXPECT_EQ(Trim(" \t "), "");
  EXPECT_EQ(SplitComma("1, 2 ,3"), (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_EQ(SplitComma("a,,b,"), (std::vector<std::string>{"a", "", "b", ""}));
  EXPECT_EQ(SplitComma(""), (std::vector<std::string>{""}));
  EXPECT_EQ(SplitSpace(" a  b\tc "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(SplitSpace("  ").empty());
}

TEST(Csv, NumbersAndTimes) {
  double v = 0;
  EXPECT_TRUE(ParseFinite("-1.5e3", &v));
  EXPECT_EQ(v, -1500.0);
  for (const char* bad : {"", "1.5x", "1 ", "nan", "inf", "1e999"}) EXPECT_FALSE(ParseFinite(bad, &v)) << bad;
  int n = 0;
  EXPECT_TRUE(ParseWhole("042", 3, &n));
  EXPECT_EQ(n, 42);
  EXPECT_FALSE(ParseWhole("1234", 3, &n));
  EXPECT_FALSE(ParseWhole("-1", 3, &n));
  double t = 0;
  EXPECT_TRUE(ParseWeekTow("2134", "223200.5", &t));
  EXPECT_EQ(t, 2134 * 604800.0 + 223200.5);
  EXPECT_FALSE(ParseWeekTow("10001", "0", &t));
  EXPECT_FALSE(ParseWeekTow("2134", "604800", &t));
  EXPECT_FALSE(ParseWeekTow("2134", "-1", &t));
  EXPECT_EQ(FormatFixed(2.345, 1), "2.3");
  EXPECT_EQ(FormatFixed(-0.5, 0), "-0");
  EXPECT_TRUE(Skippable("") && Skippable("# x") && !Skippable("1,2"));
}

}  // namespace
}  // namespace gvo::tools
