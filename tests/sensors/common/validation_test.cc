// The options checker: interval specs, the first violation, scopes, and IsValidBy.
#include "sensors/common/validation.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sensors/common/enum_names.h"

namespace gvo {
namespace {

TEST(Interval, OpenAndClosedEnds) {
  const Interval closed = ParseInterval("[1, 600]");
  EXPECT_TRUE(closed.Contains(1.0));
  EXPECT_TRUE(closed.Contains(600.0));
  EXPECT_FALSE(closed.Contains(0.999));
  EXPECT_FALSE(closed.Contains(600.001));
  const Interval half = ParseInterval("(0, 10]");
  EXPECT_FALSE(half.Contains(0.0));
  EXPECT_TRUE(half.Contains(1e-300));
  EXPECT_TRUE(half.Contains(10.0));
  const Interval open = ParseInterval("(0.5, 1)");
  EXPECT_FALSE(open.Contains(0.5));
  EXPECT_FALSE(open.Contains(1.0));
  EXPECT_TRUE(open.Contains(0.75));
  const Interval ray = ParseInterval("[0, inf)");
  EXPECT_TRUE(ray.Contains(1e300));
  EXPECT_FALSE(ray.Contains(INFINITY));
  EXPECT_FALSE(ray.Contains(-1e-12));
  EXPECT_FALSE(ParseInterval("[-inf, inf]").Contains(NAN));
  EXPECT_TRUE(ParseInterval("[-inf, inf]").Contains(-INFINITY));
}

TEST(Interval, MalformedSpecsAreProgrammingErrors) {
  for (const char* bad : {"", "[1 600]", "1, 600", "[1, 600", "[a, 2]", "[2, 1]", "[1, 2, 3]", "{1, 2}"})
    EXPECT_THROW(ParseInterval(bad), std::logic_error) << bad;
}

struct Inner {
  int n = 3;
  void Check(Checker c) const {
    c.Range("n", n, "[1, 5]");
    c.Require("n", n % 2 == 1, "expected an odd number");
  }
};

struct Outer {
  double sigma_m = 0.03;
  Inner inner;
  void Check(Checker c) const {
    c.Range("sigma_m", sigma_m, "(0, 10]");
    inner.Check(c.Scope("inner"));
  }
};

TEST(Checker, TheFirstViolationNamesTheKeyAndTheValue) {
  Outer o;
  std::string why = "untouched";
  EXPECT_TRUE(IsValidBy(o, "outer", &why));
  EXPECT_EQ(why, "untouched");
  o.sigma_m = 0.0;
  o.inner.n = 4;
  EXPECT_FALSE(IsValidBy(o, "outer", &why));
  EXPECT_EQ(why, "outer.sigma_m: value 0 is out of range (0, 10]");
  o.sigma_m = 1.0;
  EXPECT_FALSE(IsValidBy(o, "", &why));
  EXPECT_EQ(why, "inner.n: expected an odd number");
  o.inner.n = 7;
  Checker c;
  o.Check(c);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.first().key, "inner.n");
  EXPECT_EQ(c.first().interval, "[1, 5]");
  EXPECT_EQ(c.first().message, "value 7 is out of range [1, 5]");
  o.sigma_m = NAN;
  EXPECT_FALSE(IsValidBy(o, "", nullptr));
}

enum class Colour { kRed, kGreen };

TEST(EnumNames, BothWays) {
  const std::vector<std::string> names = {"red", "green"};
  EXPECT_EQ(EnumName(Colour::kGreen, names), "green");
  Colour c = Colour::kRed;
  EXPECT_TRUE(EnumFromName("green", names, &c));
  EXPECT_EQ(c, Colour::kGreen);
  EXPECT_FALSE(EnumFromName("blue", names, &c));
  EXPECT_EQ(c, Colour::kGreen);
}

}  // namespace
}  // namespace gvo
