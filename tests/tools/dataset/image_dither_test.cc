// gvo_image_dither: the noise it adds against its sigma (with Sheppard's correction for the
// rounding), the same bytes for the same seed, the folder's other files copied, and bad input
// (exit 2 naming the file, frame or option, nothing written).
#include "tools/dataset/image_dither.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "sensors/common/error.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

class ImageDitherTest : public testing::ScratchDirTest {
 protected:
  // A KITTI folder of n pairs of a flat grey 100, 128 x 96, with calib.txt and poses.txt.
  std::string MakeFolder(int n) {
    const std::string d = Path("clip");
    for (const char* side : {"image_l", "image_r"}) {
      fs::create_directories(d + "/" + side);
      for (int i = 0; i < n; ++i) {
        char f[32];
        std::snprintf(f, sizeof(f), "/%06d.png", i);
        cv::imwrite(d + "/" + side + f, cv::Mat(96, 128, CV_8UC1, cv::Scalar(100)));
      }
    }
    Write("clip/calib.txt", "100 0 63.5 0 0 100 47.5 0 0 0 1 0\n100 0 63.5 -50 0 100 47.5 0 0 0 1 0\n");
    std::string poses;
    for (int i = 0; i < n; ++i) poses += "1 0 0 0 0 1 0 0 0 0 1 " + std::to_string(i) + "\n";
    Write("clip/poses.txt", poses);
    return d;
  }
};

// The added noise over 4 pairs (49152 pixels, none clipped at 100 +- 2 sigma): mean 0 and a
// standard deviation of sqrt(sigma^2 + 1/12), the variance of a normal rounded to whole grey
// levels (Sheppard's correction: W. F. Sheppard, Proc. London Math. Soc. 29, 1898, 353-380),
// within 1.5 % (the standard error of a sample sd here is sd / sqrt(2 N) = 0.32 %).
TEST_F(ImageDitherTest, NoiseHasItsSigma) {
  const std::string in = MakeFolder(4), out = Path("dithered");
  DitherOptions o;
  o.sigma_grey = 2.0;
  o.seed = 7;
  ASSERT_EQ(DitherKittiFolder(in, o, out), 4u);
  double sum = 0.0, sum2 = 0.0;
  size_t n = 0;
  for (const char* side : {"image_l", "image_r"})
    for (int i = 0; i < 4; ++i) {
      char f[32];
      std::snprintf(f, sizeof(f), "/%06d.png", i);
      const cv::Mat m = cv::imread(out + "/" + side + f, cv::IMREAD_UNCHANGED);
      ASSERT_EQ(m.type(), CV_8UC1) << side << f;
      ASSERT_EQ(m.size(), cv::Size(128, 96));
      for (int r = 0; r < m.rows; ++r)
        for (int c = 0; c < m.cols; ++c) {
          const double d = m.at<uint8_t>(r, c) - 100.0;
          sum += d, sum2 += d * d, ++n;
        }
    }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean), expected = std::sqrt(4.0 + 1.0 / 12.0);
  std::printf("dither sigma 2: mean %.4f, sd %.4f against %.4f\n", mean, sd, expected);
  EXPECT_NEAR(mean, 0.0, 4.0 * expected / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(sd / expected, 1.0, 0.015);
}

TEST_F(ImageDitherTest, SameSeedSameBytesAndTheRestCopied) {
  const std::string in = MakeFolder(2);
  DitherOptions o;
  ASSERT_EQ(DitherKittiFolder(in, o, Path("a")), 2u);
  ASSERT_EQ(DitherKittiFolder(in, o, Path("b")), 2u);
  o.seed = 2;
  ASSERT_EQ(DitherKittiFolder(in, o, Path("c")), 2u);
  for (const char* f : {"image_l/000000.png", "image_r/000001.png"}) {
    EXPECT_EQ(testing::Slurp(Path("a/") + f), testing::Slurp(Path("b/") + f)) << f;
    EXPECT_NE(testing::Slurp(Path("a/") + f), testing::Slurp(Path("c/") + f)) << f;
  }
  // the left and right images of a pair draw their own noise
  EXPECT_NE(testing::Slurp(Path("a/image_l/000000.png")), testing::Slurp(Path("a/image_r/000000.png")));
  for (const char* f : {"calib.txt", "poses.txt"}) EXPECT_EQ(testing::Slurp(Path("a/") + f), testing::Slurp(in + "/" + f));
  EXPECT_FALSE(fs::exists(Path("a/times.txt")));
}

TEST_F(ImageDitherTest, BadInputExitsTwoAndWritesNothing) {
  const std::string in = MakeFolder(3);
  const auto run = [&](const std::string& args) { return testing::RunTool("gvo_image_dither", args); };
  const std::string out = Path("out");
  testing::GvoResult r = run(in + " --sigma 0 --seed 1 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--sigma"), std::string::npos) << r.output;
  r = run(in + " --sigma x --seed 1 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  r = run(in + " --sigma 1 --seed -3 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
  r = run(in + " --sigma 1 --seed 1 --out " + in);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("input folder"), std::string::npos) << r.output;
  r = run(Path("nowhere") + " --sigma 1 --seed 1 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;
  // a truncated PNG: its file and frame are named
  const std::string png = testing::Slurp(in + "/image_r/000002.png");
  std::ofstream(in + "/image_r/000002.png", std::ios::binary) << png.substr(0, png.size() / 2);
  r = run(in + " --sigma 1 --seed 1 --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("000002.png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // a run that succeeds prints its count
  fs::remove(in + "/image_r/000002.png");
  fs::remove(in + "/image_l/000002.png");
  r = run(in + " --sigma 1 --seed 1 --out " + out);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 pairs"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace gvo::tools
