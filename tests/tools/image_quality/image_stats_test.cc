// gvo image-stats: the noise estimator against its published property, the ring means on an
// image with a known radial profile, every figure family on a synthetic KITTI folder whose
// motion and disparity are known by construction, the real KITTI clip (skipped without
// ../shared/data/real), and the command's exit statuses with no partial output.
#include "tools/image_quality/image_stats.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "sensors/common/error.h"
#include "sensors/common/png_io.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

// Immerkaer (1996), "Fast Noise Variance Estimation", CVIU 64(2): the estimator is unbiased
// for white Gaussian noise on a smooth image; a flat image has none.
TEST(ImageStats, ImmerkaerNoiseOfAFlatImageWithGaussianNoise) {
  cv::Mat flat(300, 400, CV_8UC1, cv::Scalar(128));
  EXPECT_DOUBLE_EQ(ImmerkaerNoiseSigma(flat), 0.0);
  cv::Mat noise(300, 400, CV_64FC1);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 6.0);
  cv::Mat noisy;
  cv::Mat(flat.size(), CV_64FC1, cv::Scalar(128.0)).copyTo(noisy);
  noisy += noise;
  noisy.convertTo(noisy, CV_8UC1);  // rounds: adds 1/12 grey^2 of variance
  const double expected = std::sqrt(36.0 + 1.0 / 12.0);
  EXPECT_NEAR(ImmerkaerNoiseSigma(noisy), expected, 0.03 * expected);
}

TEST(ImageStats, RingMeansOfARadialStep) {
  // 200 inside half the normalised radius, 100 outside: rings 0-4 and 5-9 exactly
  cv::Mat img(201, 301, CV_8UC1);
  const double cx = 150.0, cy = 100.0, r_max = std::hypot(cx, cy);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<uint8_t>(y, x) = std::hypot(x - cx, y - cy) / r_max < 0.5 ? 200 : 100;
  const std::vector<double> rings = RingMeans(img, 10);
  ASSERT_EQ(rings.size(), 10u);
  for (int k = 0; k < 10; ++k) EXPECT_DOUBLE_EQ(rings[k], k < 5 ? 200.0 : 100.0) << k;
}

// A KITTI folder of n frames cut from one texture: the left image moves 2 px per frame to the
// left, the right image is the left one with a disparity of 8 px everywhere.
class ImageStatsFolder : public testing::ScratchDirTest {
 protected:
  static constexpr int kW = 320, kH = 240, kShiftPx = 2, kDisparityPx = 8;
  // flat_lower_half_odd: the lower half of every odd frame a flat grey (nothing for KLT to hold)
  void WriteFolder(int n, bool flat_lower_half_odd = false) {
    cv::Mat blocks(kH / 2 + 8, (kW + kShiftPx * n + kDisparityPx) / 2 + 8, CV_8UC1);
    cv::RNG rng(3);
    rng.fill(blocks, cv::RNG::UNIFORM, 30, 220);
    cv::Mat texture;
    cv::resize(blocks, texture, cv::Size(blocks.cols * 2, blocks.rows * 2), 0, 0, cv::INTER_NEAREST);
    cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.5);
    for (int k = 0; k < n; ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", k);
      for (int cam = 0; cam < 2; ++cam) {
        const cv::Mat crop = texture(cv::Rect(kShiftPx * k + (cam ? kDisparityPx : 0), 4, kW, kH)).clone();
        if (flat_lower_half_odd && k % 2 == 1) crop(cv::Rect(0, kH / 2, kW, kH / 2)).setTo(128);
        const auto png = EncodePng(crop.data, crop.cols, crop.rows, 1, crop.step);
        Write(std::string(cam ? "image_1/" : "image_0/") + name, std::string(png.begin(), png.end()));
      }
    }
    // the camera 0.1 m forward per frame: 1 m/s at 10 Hz, 2 px of flow per 0.1 m
    std::string poses;
    for (int k = 0; k < n; ++k) poses += "1 0 0 0 0 1 0 0 0 0 1 " + std::to_string(0.1 * k) + "\n";
    Write("poses.txt", poses);
    Write("calib.txt",
          "P0: 400 0 160 0 0 400 120 0 0 0 1 0\n"
          "P1: 400 0 160 -200 0 400 120 0 0 0 1 0\n");
  }
};

TEST_F(ImageStatsFolder, KnownMotionDisparityAndPhotometry) {
  WriteFolder(12);
  const ImageStats s = ComputeImageStats(OpenStereoFolder(dir_.string()), ImageStatsOptions{});
  EXPECT_EQ(s.frames_scored, 12u);
  EXPECT_EQ(s.width_px, kW);
  EXPECT_NEAR(s.frame_interval_s, 0.1, 1e-9);  // KITTI without times.txt: 10 Hz
  // the texture lies in [30, 220]: nothing saturates
  EXPECT_DOUBLE_EQ(s.dark_share.max, 0.0);
  EXPECT_DOUBLE_EQ(s.bright_share.max, 0.0);
  // one texture: the same photometry in every frame, no exposure change
  EXPECT_NEAR(s.exposure_change.max, 0.0, 0.01);
  // every one-frame track moves by the shift
  EXPECT_NEAR(s.flow_px.median, kShiftPx, 0.05);
  EXPECT_LT(s.fb_error_px.median, 0.05);
  EXPECT_EQ(s.motion_source, "poses.txt");
  EXPECT_NEAR(s.speed_mps.median, 1.0, 1e-9);
  EXPECT_NEAR(s.flow_per_m.median, kShiftPx / 0.1, 0.5);
  EXPECT_GT(s.survival[0], 0.9);
  EXPECT_GT(s.survival[3], 0.7);  // 10 frames: 20 px, a few corners leave the image
  // cohorts start at frames 0 and 10: both reach one frame, only the first two or more
  EXPECT_GT(s.survival_started[0], s.survival_started[1]);
  EXPECT_EQ(s.survival_started[1], s.survival_started[3]);
  // the stereo front end finds the disparity
  EXPECT_GT(s.stereo_match_rate.median, 0.8);
  EXPECT_NEAR(s.disparity_px.median, kDisparityPx, 0.2);
  // the right image is the left one shifted by whole pixels: the patches match exactly
  EXPECT_GT(s.stereo_ncc.median, 0.999);
  EXPECT_GT(s.gftt_count.median, 100.0);
  EXPECT_GT(s.cell_coverage.median, 0.9);
  // the VO tracks the rigid scene: every frame after the first, most tracked features inliers
  EXPECT_DOUBLE_EQ(s.vo_ok_share, 1.0);
  EXPECT_GT(s.vo_inlier_ratio.median, 0.5);
  // its scale by construction: the images shift as a plane at Z = fx b / d = 400 x 0.5 / 8
  // = 25 m seen from a camera moving sideways by shift x Z / fx = 0.125 m per frame, against
  // poses.txt's 0.1 m: the VO's path is 1.25 times the reference's
  EXPECT_NEAR(s.vo_scale, 1.25, 0.02);
  // a rigid plane: the pose fits its inliers to well under the 0.7 px observation sigma
  EXPECT_LT(s.vo_reprojection_px.median, 0.2);
  std::printf("synthetic folder: VO inlier ratio %.3f, keyframes %.2f, scale %.4f, reprojection %.3f px, NCC %.4f\n",
              s.vo_inlier_ratio.median, s.vo_keyframe_share, s.vo_scale, s.vo_reprojection_px.median, s.stereo_ncc.median);
}

// Survival by half, by construction: the odd frames' lower half is flat, so every one-frame
// track that starts in the lower half of an even frame (cohorts start at frames 0 and 10) has
// nothing to follow, while the upper half moves rigidly as before.
TEST_F(ImageStatsFolder, SurvivalByHalfOfTheImage) {
  WriteFolder(12, true);
  const ImageStats s = ComputeImageStats(OpenStereoFolder(dir_.string()), ImageStatsOptions{});
  std::printf("alive after one frame: upper half %.3f, lower half %.3f\n", s.survival_by_half[0], s.survival_by_half[1]);
  EXPECT_GT(s.survival_by_half[0], 0.9);
  EXPECT_LT(s.survival_by_half[1], 0.1);
  // the rigid folder keeps both halves
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  WriteFolder(12);
  const ImageStats r = ComputeImageStats(OpenStereoFolder(dir_.string()), ImageStatsOptions{});
  EXPECT_GT(r.survival_by_half[0], 0.9);
  EXPECT_GT(r.survival_by_half[1], 0.9);
}

TEST_F(ImageStatsFolder, ShortFoldersSayWhatIsMissing) {
  WriteFolder(4);
  const ImageStats s = ComputeImageStats(OpenStereoFolder(dir_.string()), ImageStatsOptions{});
  EXPECT_TRUE(std::isnan(s.survival[3]));
  EXPECT_FALSE(s.notes.empty());
  ImageStatsOptions bad;
  bad.stride = 0;
  EXPECT_THROW(ComputeImageStats(OpenStereoFolder(dir_.string()), bad), InputError);
}

TEST_F(ImageStatsFolder, CommandExitsTwoNamingTheFrameAndWritesNothing) {
  WriteFolder(6);
  const std::string out = Path("out");
  auto r = testing::RunGvo("image-stats --stereo " + dir_.string() + " --out " + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(testing::Slurp(out + "/stats.json"));
  EXPECT_EQ(j["frames"]["scored"], 6);
  EXPECT_TRUE(fs::exists(out + "/grey.png"));
  // a truncated frame: exit 2, the file named, no output folder
  fs::resize_file(Path("image_1/000003.png"), 40);
  const std::string out2 = Path("out2");
  r = testing::RunGvo("image-stats --stereo " + dir_.string() + " --out " + out2);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("000003.png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out2));
  // a missing frame
  fs::remove(Path("image_1/000003.png"));
  r = testing::RunGvo("image-stats --stereo " + dir_.string() + " --out " + out2);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("image_1"), std::string::npos) << r.output;
  // bad options
  r = testing::RunGvo("image-stats --stereo " + dir_.string() + " --stride 0 --out " + out2);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--stride"), std::string::npos) << r.output;
  r = testing::RunGvo("image-stats --out " + out2);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_FALSE(fs::exists(out2));
}

TEST(ImageStatsReal, KittiClip) {
  const fs::path clip = fs::path(testing::RealDataDir()) / "kitti_clip2_stereo";
  if (!fs::exists(clip)) GTEST_SKIP() << "real data not found at " << clip << " (set GVO_REAL_DATA)";
  const ImageStats s = ComputeImageStats(OpenStereoFolder(clip.string()), ImageStatsOptions{});
  EXPECT_EQ(s.frames_scored, 51u);
  EXPECT_EQ(s.width_px, 1241);
  // a car at about 10 m/s and 10 Hz: tens of pixels of flow, a fraction of the corners survives
  // 10 frames; a real sensor has noise and saturated sky
  EXPECT_GT(s.flow_px.median, 5.0);
  EXPECT_LT(s.survival[3], s.survival[0]);
  EXPECT_GT(s.noise_sigma.median, 0.5);
  EXPECT_GT(s.stereo_match_rate.median, 0.3);
  std::printf("KITTI clip: noise %.2f, sharpness %.0f, GFTT %.0f, ORB %.0f, flow %.1f px, survival 1/10: %.3f/%.3f, "
              "stereo %.3f, bright %.4f\n",
              s.noise_sigma.median, s.sharpness.median, s.gftt_count.median, s.orb_count.median, s.flow_px.median,
              s.survival[0], s.survival[3], s.stereo_match_rate.median, s.bright_share.median);
}

}  // namespace
}  // namespace gvo::tools
