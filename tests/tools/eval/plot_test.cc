#include "tools/eval/plot.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include "tests/testing/scratch.h"

namespace gvo::tools::plot {
namespace {

namespace fs = std::filesystem;

class PlotTest : public gvo::testing::ScratchDirTest {
 protected:
  static std::string Bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

// A circle and a spiral: two series, one with a NaN gap and markers.
std::vector<Series> TwoSeries() {
  Series a, b;
  a.name = "truth";
  a.color = {0, 0, 0};
  b.name = "estimate";
  b.color = PaletteColor(0);
  b.marker = Marker::kCircle;
  for (int k = 0; k <= 100; ++k) {
    const double u = 2 * M_PI * k / 100.0;
    a.xs.push_back(50 * std::cos(u));
    a.ys.push_back(20 * std::sin(u));
    b.xs.push_back(k == 50 ? NAN : 45 * std::cos(u) + 0.1 * k);
    b.ys.push_back(18 * std::sin(u));
  }
  return {a, b};
}

// Counts pixels that are neither white nor gray (data drawn in colour).
int ColouredPixels(const cv::Mat& img) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      const int mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
      if (mx - mn > 60) ++n;
    }
  return n;
}

TEST_F(PlotTest, WritesAValidPngOfTheRequestedSize) {
  const std::string path = Path("a.png");
  PlotOptions o;
  o.width = 900;
  o.height = 600;
  LinePlot(path, "A title", "east (m)", "north (m)", TwoSeries(), o);
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << path << " is not a readable PNG";
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 600);
  const std::string bytes = Bytes(path);
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // white background at the corners, black text and frame, coloured data
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(img.at<cv::Vec3b>(599, 899), cv::Vec3b(255, 255, 255));
  EXPECT_GT(ColouredPixels(img), 500);
  int dark = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c)
      if (img.at<cv::Vec3b>(r, c)[0] < 60 && img.at<cv::Vec3b>(r, c)[1] < 60) ++dark;
  EXPECT_GT(dark, 2000);  // the truth line, text, ticks
  // no temporary file left behind
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(PlotTest, SameInputGivesTheSameBytes) {
  const std::string a = RenderLinePlotPng("t", "x", "y", TwoSeries(), PlotOptions());
  const std::string b = RenderLinePlotPng("t", "x", "y", TwoSeries(), PlotOptions());
  EXPECT_EQ(a, b);
  LinePlot(Path("1.png"), "t", "x", "y", TwoSeries(), true);
  LinePlot(Path("2.png"), "t", "x", "y", TwoSeries(), true);
  EXPECT_EQ(Bytes(Path("1.png")), Bytes(Path("2.png")));
  // and a different input gives a different picture
  std::vector<Series> s = TwoSeries();
  s[1].ys[10] += 5.0;
  EXPECT_NE(RenderLinePlotPng("t", "x", "y", s, PlotOptions()), a);
}

TEST_F(PlotTest, EqualAspectKeepsCirclesRound) {
  // a circle of radius 10 drawn in a wide canvas: with equal aspect its
  // coloured extent is as tall as it is wide
  Series c;
  c.color = {213, 94, 0};
  for (int k = 0; k <= 200; ++k) {
    c.xs.push_back(10 * std::cos(2 * M_PI * k / 200));
    c.ys.push_back(10 * std::sin(2 * M_PI * k / 200));
  }
  PlotOptions o;
  o.width = 1200;
  o.height = 500;
  o.equal_aspect = true;
  const std::string png = RenderLinePlotPng("circle", "x", "y", {c}, o);
  const cv::Mat img = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  int r0 = img.rows, r1 = -1, c0 = img.cols, c1 = -1;
  for (int r = 0; r < img.rows; ++r)
    for (int col = 0; col < img.cols; ++col) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, col);
      if (p[2] > 150 && p[0] < 80) r0 = std::min(r0, r), r1 = std::max(r1, r), c0 = std::min(c0, col), c1 = std::max(c1, col);
    }
  ASSERT_GT(r1, r0);
  EXPECT_NEAR(static_cast<double>(c1 - c0) / (r1 - r0), 1.0, 0.03);
}

TEST_F(PlotTest, DegenerateInputsStillRender) {
  // an empty series list, a single point, all-NaN data, identical values
  Series one;
  one.xs = {3.0};
  one.ys = {4.0};
  one.marker = Marker::kCross;
  Series nan;
  nan.name = "nan";
  nan.xs = {NAN, NAN};
  nan.ys = {1.0, NAN};
  Series flat;
  flat.name = "flat";
  flat.xs = {0, 1, 2};
  flat.ys = {5, 5, 5};
  for (const auto& s : std::vector<std::vector<Series>>{{}, {one}, {nan}, {flat}, {one, nan, flat}}) {
    const std::string png = RenderLinePlotPng("degenerate", "x", "y", s, PlotOptions());
    const cv::Mat img = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
    EXPECT_FALSE(img.empty());
  }
  // huge values do not overflow the pixel arithmetic
  Series big;
  big.xs = {-1e300, 0, 1e300};
  big.ys = {0, 1, 2};
  EXPECT_NO_THROW(RenderLinePlotPng("big", "x", "y", {big}, PlotOptions()));
}

TEST_F(PlotTest, RejectsMismatchedSeriesAndBadOptions) {
  Series s;
  s.name = "bad";
  s.xs = {1, 2, 3};
  s.ys = {1, 2};
  EXPECT_THROW(RenderLinePlotPng("t", "x", "y", {s}, PlotOptions()), std::invalid_argument);
  PlotOptions o;
  o.width = 10;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("pixels"), std::string::npos);
  EXPECT_THROW(RenderLinePlotPng("t", "x", "y", {}, o), std::invalid_argument);
}

TEST(PlotTicks, NiceStepsAndLabels) {
  double step = 0;
  std::vector<double> t = NiceTicks(0.0, 100.0, 5, &step);
  EXPECT_DOUBLE_EQ(step, 20.0);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.back(), 100.0);
  t = NiceTicks(-0.013, 0.021, 6, &step);
  EXPECT_DOUBLE_EQ(step, 0.005);
  EXPECT_NEAR(t.front(), -0.010, 1e-12);
  EXPECT_NEAR(t.back(), 0.020, 1e-12);
  EXPECT_EQ(FormatTick(0.02, 0.005), "0.020");
  EXPECT_EQ(FormatTick(-1e-17, 0.005), "0.000");
  EXPECT_EQ(FormatTick(250.0, 50.0), "250");
  EXPECT_EQ(FormatTick(-2.5, 0.5), "-2.5");
  // every tick is inside the range and a multiple of the step
  t = NiceTicks(123.4, 987.6, 7, &step);
  for (double v : t) {
    EXPECT_GE(v, 123.4);
    EXPECT_LE(v, 987.6);
    EXPECT_NEAR(std::remainder(v, step), 0.0, 1e-9);
  }
}

TEST(PlotPalette, DistinctAndWrapping) {
  const Color a = PaletteColor(0), b = PaletteColor(1), c = PaletteColor(7);
  EXPECT_FALSE(a.r == b.r && a.g == b.g && a.b == b.b);
  EXPECT_TRUE(a.r == c.r && a.g == c.g && a.b == c.b);
  const Color n = PaletteColor(-1);
  EXPECT_TRUE(n.r == PaletteColor(6).r && n.g == PaletteColor(6).g);
}

}  // namespace
}  // namespace gvo::tools::plot
