// Stereo image folders: the KITTI layout, and bad folders reported with the
// file and frame index (exit 2 and no output through the CLI).
#include "tools/dataset/stereo_folder.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "sensors/common/error.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"
#include "tests/testing/synthetic_stereo.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

class StereoFolderTest : public testing::ScratchDirTest {
 protected:
  // A KITTI-layout folder of n frames of the synthetic wall (P0/P1 of the simulated rig).
  std::string MakeFolder(int n, const std::string& name = "clip") {
    const std::string d = Path(name);
    fs::create_directories(d + "/image_0");
    fs::create_directories(d + "/image_1");
    const est::StereoRig rig = testing::SimulationRig();
    const testing::SyntheticWall wall(10.0);
    for (int i = 0; i < n; ++i) {
      char f[32];
      std::snprintf(f, sizeof(f), "%06d.png", i);
      const Eigen::Vector3d c(0, 0, 0.1 * i);
      cv::imwrite(d + "/image_0/" + f, wall.Render(rig, c));
      cv::imwrite(d + "/image_1/" + f, wall.Render(rig, c + Eigen::Vector3d(rig.baseline_m, 0, 0)));
    }
    std::ofstream calib(d + "/calib.txt");
    calib << "P0: " << rig.fx << " 0 " << rig.cx << " 0 0 " << rig.fy << " " << rig.cy << " 0 0 0 1 0\n"
          << "P1: " << rig.fx << " 0 " << rig.cx << " " << -rig.fx * rig.baseline_m << " 0 " << rig.fy << " "
          << rig.cy << " 0 0 0 1 0\n";
    return d;
  }
  // The InputError message of opening and loading every frame ("" when none).
  static std::string OpenError(const std::string& d) {
    try {
      const StereoFolder f = OpenStereoFolder(d);
      for (size_t i = 0; i < f.left.size(); ++i) LoadStereoImage(f, i, false), LoadStereoImage(f, i, true);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(StereoFolderTest, ReadsTheKittiLayout) {
  const std::string d = MakeFolder(3);
  const StereoFolder f = OpenStereoFolder(d);
  EXPECT_EQ(f.layout, "kitti");
  ASSERT_EQ(f.left.size(), 3u);
  EXPECT_NEAR(f.rig.baseline_m, 0.24, 1e-6);
  EXPECT_EQ(f.rig.width_px, 512);
  EXPECT_NEAR(f.t_s[2], 0.2, 1e-12);  // 10 Hz without times.txt
  EXPECT_EQ(OpenError(d), "");
}

TEST_F(StereoFolderTest, TimesFileGivesTheFrameTimes) {
  const std::string d = MakeFolder(2);
  std::ofstream(d + "/times.txt") << "1.5\n1.5625\n";
  EXPECT_NEAR(OpenStereoFolder(d).t_s[1], 1.5625, 1e-12);
  std::ofstream(d + "/times.txt") << "1.5\n1.0\n";
  EXPECT_NE(OpenError(d).find("times.txt:2"), std::string::npos) << OpenError(d);
}

TEST_F(StereoFolderTest, BadFoldersNameTheFileAndFrame) {
  {
    const std::string d = MakeFolder(4, "gap");
    fs::remove(d + "/image_0/000002.png");
    fs::remove(d + "/image_1/000002.png");
    const std::string e = OpenError(d);
    EXPECT_NE(e.find("000002.png: frame 2 is missing"), std::string::npos) << e;
  }
  {
    const std::string d = MakeFolder(3, "size");
    cv::imwrite(d + "/image_1/000001.png", cv::Mat(100, 120, CV_8UC1, cv::Scalar(5)));
    const std::string e = OpenError(d);
    EXPECT_NE(e.find("image_1/000001.png: frame 1: size 120x100, expected 512x384"), std::string::npos) << e;
  }
  {
    const std::string d = MakeFolder(3, "corrupt");
    fs::resize_file(d + "/image_0/000002.png", 60);  // truncated
    const std::string e = OpenError(d);
    EXPECT_NE(e.find("image_0/000002.png: frame 2: not a readable PNG"), std::string::npos) << e;
  }
  {
    const std::string d = MakeFolder(2, "colour");
    cv::imwrite(d + "/image_0/000001.png", cv::Mat(384, 512, CV_8UC3, cv::Scalar(1, 2, 3)));
    const std::string e = OpenError(d);
    EXPECT_NE(e.find("frame 1: expected 8-bit grayscale"), std::string::npos) << e;
  }
  {
    const std::string d = MakeFolder(2, "calib");
    std::ofstream(d + "/calib.txt") << "P0: 1 2 3\n";
    const std::string e = OpenError(d);
    EXPECT_NE(e.find("calib.txt:1: P0: expected 12 numbers"), std::string::npos) << e;
  }
  {
    const std::string d = MakeFolder(2, "unequal");
    fs::remove(d + "/image_1/000001.png");
    EXPECT_NE(OpenError(d).find("2 left frames but 1 right frames"), std::string::npos) << OpenError(d);
  }
  EXPECT_NE(OpenError(Path("nowhere")).find("not a folder"), std::string::npos);
  {  // a run's folder instead of its DATASET: the message names the DATASET
    const std::string run = Path("run");
    fs::create_directories(run + "/dataset/stereo");
    EXPECT_NE(OpenError(run).find("its DATASET is " + run + "/dataset"), std::string::npos) << OpenError(run);
    fs::create_directories(Path("empty"));
    EXPECT_EQ(OpenError(Path("empty")).find("its DATASET is"), std::string::npos) << OpenError(Path("empty"));
  }
}

TEST_F(StereoFolderTest, CliExitsTwoWithoutPartialOutput) {
  const std::string d = MakeFolder(4, "bad");
  fs::resize_file(d + "/image_1/000003.png", 60);
  const std::string out = Path("out");
  const auto r = testing::RunGvo("estimate --stereo " + d + " --method vo --out " + out + " --quiet");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("frame 3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // and a good folder runs
  const std::string good = MakeFolder(4, "good");
  const auto ok = testing::RunGvo("estimate --stereo " + good + " --method vo --out " + out + " --quiet");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_TRUE(fs::exists(out + "/trajectory.tum"));
  EXPECT_TRUE(fs::exists(out + "/vo_frames.csv"));
  // a method that takes no images
  const auto wrong = testing::RunGvo("estimate --stereo " + good + " --method tdcp --out " + Path("o2"));
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(wrong.output.find("expected vo"), std::string::npos) << wrong.output;
}

TEST_F(StereoFolderTest, KittiPosesReader) {
  const std::string p = Path("poses.txt");
  std::ofstream(p) << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.5 0 1 0 0 0 0 1 2\n";
  const auto poses = ReadKittiPoses(p);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[1](2, 3), 2.0);
  std::ofstream(p) << "1 0 0 0 0 1 0 0 0 0 1\n";
  try {
    ReadKittiPoses(p);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("poses.txt:1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gvo::tools
