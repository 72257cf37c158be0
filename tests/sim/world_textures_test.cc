#include "sim/world_textures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sensors/camera/stereo_renderer.h"
#include "sim/mjcf_world.h"

namespace gvo::sim {
namespace {

TEST(WorldTextures, DeterministicFromTheSeed) {
  WorldTextureOptions o;
  o.ground_px = 256;
  o.facade_px = 256;
  const auto a = MakeWorldTextures(7, o), b = MakeWorldTextures(7, o), c = MakeWorldTextures(8, o);
  ASSERT_EQ(a.size(), 5u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].png, b[i].png) << a[i].name;
    EXPECT_NE(a[i].png, c[i].png) << a[i].name;
    const cv::Mat img = cv::imdecode(std::vector<unsigned char>(a[i].png.begin(), a[i].png.end()), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(img.type(), CV_8UC3) << a[i].name;
    EXPECT_EQ(img.cols, 256);
  }
}

// No period inside a texture: the autocorrelation of the pavement's fine
// detail (high-passed) away from zero shift stays far below its peak, where a
// checker or a tiled pattern would repeat it.
TEST(WorldTextures, PavementDoesNotRepeat) {
  const auto t = MakeWorldTextures(3);
  cv::Mat g = cv::imdecode(std::vector<unsigned char>(t[0].png.begin(), t[0].png.end()), cv::IMREAD_GRAYSCALE);
  cv::Mat f, blur;
  g.convertTo(f, CV_32F);
  cv::GaussianBlur(f, blur, cv::Size(0, 0), 4.0);
  f -= blur;
  const cv::Mat patch = f(cv::Rect(300, 300, 64, 64));
  cv::Mat score;
  cv::matchTemplate(f, patch, score, cv::TM_CCOEFF_NORMED);
  double best_elsewhere = 0.0;
  for (int r = 0; r < score.rows; ++r)
    for (int c = 0; c < score.cols; ++c)
      if (std::abs(r - 300) > 8 || std::abs(c - 300) > 8) best_elsewhere = std::max(best_elsewhere, static_cast<double>(score.at<float>(r, c)));
  std::printf("pavement: best normalised correlation away from the patch %.3f\n", best_elsewhere);
  EXPECT_LT(best_elsewhere, 0.5);
}

cv::Mat DecodeGrey(const std::string& png) {
  cv::Mat g = cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_GRAYSCALE), f;
  g.convertTo(f, CV_64F);
  return f;
}
double Variance(const cv::Mat& f) {
  cv::Scalar mean, sd;
  cv::meanStdDev(f, mean, sd);
  return sd[0] * sd[0];
}

// The asphalt's variance by scale: the share finer than 1 cm (the texture less its Gaussian
// blur of 1 cm) and the share coarser than 5 cm (its blur of 5 cm), against the pavement's
// coarse share as the campus lays it (1024 px over 16 m). The country road's surface is a fine
// grain with little decimetre-to-metre structure (a real asphalt seen at 5 m by KITTI's
// camera, 7 mm a pixel); the campus pavement carries its patches, cracks and stains there.
TEST(WorldTextures, AsphaltIsFineGrained) {
  const auto shares = [](const cv::Mat& f, double px_per_m, double* fine, double* coarse) {
    cv::Mat b1, b5;
    cv::GaussianBlur(f, b1, cv::Size(0, 0), 0.01 * px_per_m);
    cv::GaussianBlur(f, b5, cv::Size(0, 0), 0.05 * px_per_m);
    *fine = Variance(f - b1) / Variance(f);
    *coarse = Variance(b5) / Variance(f);
  };
  double af, ac, pf, pc;
  shares(DecodeGrey(MakeAsphaltTexture(3, 1024, 4.0).png), 1024 / 4.0, &af, &ac);
  const WorldTextureOptions o;
  shares(DecodeGrey(MakeWorldTextures(3, o)[0].png), o.ground_px / o.ground_tile_m, &pf, &pc);
  std::printf("variance finer than 1 cm / coarser than 5 cm: asphalt %.2f / %.2f; pavement coarser than 5 cm %.2f\n", af,
              ac, pc);
  EXPECT_GT(af, 0.5);
  EXPECT_LT(ac, 0.25);
  EXPECT_GT(pc, 1.5 * ac);
  // deterministic from the seed, and a size out of range is refused
  EXPECT_EQ(MakeAsphaltTexture(3, 128, 1.0).png, MakeAsphaltTexture(3, 128, 1.0).png);
  EXPECT_NE(MakeAsphaltTexture(3, 128, 1.0).png, MakeAsphaltTexture(4, 128, 1.0).png);
  EXPECT_THROW(MakeAsphaltTexture(3, 32, 1.0), std::invalid_argument);
  EXPECT_THROW(MakeAsphaltTexture(3, 128, 0.5), std::invalid_argument);
}

// The verges' sward against the world's grass where it matters: what is left of each after the
// averaging that MuJoCo's isotropic mipmaps do on ground 6 m ahead of the KITTI camera. There a
// pixel spans Z^2 / (f h) = 36 / (718.856 x 1.65) = 3.0 cm along the view, and the mipmap
// averages over that in both directions. A sunlit verge in the shared KITTI clip (frames 25-50,
// x 850-1200, y 290-370) keeps a high-pass sd of 12.2 grey (docs/camera.md), where the road
// drive's verges of the world's grass showed 3.2, their sensor noise alone. The contrast must
// lie at the scale of tufts (4 to 12 cm): the band between the 3 cm average and the texture's
// own decimetre mottling (the 3 cm average less its Gaussian blur of 10 cm).
TEST(WorldTextures, SwardKeepsItsContrastUnderTheMipmap) {
  const auto band_sd = [](const cv::Mat& f, double px_per_m) {
    cv::Mat avg, coarse;
    const int k = std::max(1, static_cast<int>(std::lround(0.03 * px_per_m)));
    cv::blur(f, avg, cv::Size(k, k));
    cv::GaussianBlur(avg, coarse, cv::Size(0, 0), 0.1 * px_per_m);
    cv::Scalar m, sd;
    cv::meanStdDev(avg - coarse, m, sd);
    return sd[0];
  };
  const WorldTextureOptions o;
  const double sward = band_sd(DecodeGrey(MakeSwardTexture(3, 1024, 8.0).png), 1024 / 8.0);
  const double grass = band_sd(DecodeGrey(MakeWorldTextures(3, o)[1].png), o.ground_px / o.ground_tile_m);
  std::printf("grey sd between 3 and 10 cm: sward %.1f, grass %.1f\n", sward, grass);
  EXPECT_EQ(MakeWorldTextures(3, o)[1].name, "grass");
  EXPECT_GT(sward, 2.0 * grass);
  EXPECT_GT(sward, 15.0);
  // the same seed, the same bytes; another seed, others; sizes out of range are refused
  EXPECT_EQ(MakeSwardTexture(3, 128, 1.0).png, MakeSwardTexture(3, 128, 1.0).png);
  EXPECT_NE(MakeSwardTexture(3, 128, 1.0).png, MakeSwardTexture(4, 128, 1.0).png);
  EXPECT_THROW(MakeSwardTexture(3, 32, 1.0), std::invalid_argument);
  EXPECT_THROW(MakeSwardTexture(3, 128, 0.2), std::invalid_argument);
  EXPECT_THROW(MakeSwardTexture(3, 128, 80.0), std::invalid_argument);
}

// Features a VO can use: the stereo camera on an open flat world of each
// surface (the lower half of the image is ground from 3 to 30 m), and on
// pavement facing a building 12 m ahead (its facade fills the upper half).
// ORB (1000) and GFTT (quality 0.01, 7 px apart) per half image.
TEST(WorldTextures, FeaturesPerSurface) {
  struct Case {
    std::string surface;
    bool building;
    int min_gftt;
  };
  const std::vector<Case> cases = {{"grass", false, 150}, {"snow_grass", false, 25}, {"pavement", true, 50}};
  for (const Case& cs : cases) {
    WorldOptions w;
    w.layout = "open";
    w.min_ing = {-20.0, -40.0};
    w.max_ing = {80.0, 40.0};
    w.terrain_amplitude_m = 0.0;
    w.default_surface = cs.surface;
    w.procedural_textures = true;
    w.texture_seed = 11;
    if (cs.building) {
      w.buildings = {Building{{20.0, 0.0}, {16.0, 30.0, 14.0}, 0.0}};
      w.buildings_given = true;
    }
    const VehicleOptions v;
    const ModelPtr m = CompileMjcf(BuildMjcf(w, v, {0.0, 0.0}, 0.0, 0.002), "test");
    std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m.get()), mj_deleteData);
    mj_forward(m.get(), d.get());
    std::unique_ptr<camera::StereoRenderer> r;
    try {
      camera::StereoRendererOptions ro;
      std::copy(std::begin(kCameraGeomGroups), std::end(kCameraGeomGroups), ro.geom_groups.begin());
      r = std::make_unique<camera::StereoRenderer>(m.get(), ro);
    } catch (const camera::GlUnavailableError& e) {
      GTEST_SKIP() << "no offscreen GL context: " << e.what();
    }
    camera::StereoImages img;
    r->Render(d.get(), false, &img);
    if (const char* dump = std::getenv("GVO_TEXTURE_DUMP"))
      cv::imwrite(std::string(dump) + "/" + cs.surface + (cs.building ? "_building" : "") + ".png", img.left);
    for (bool upper : {false, true}) {
      if (upper && !cs.building) continue;
      cv::Mat mask = cv::Mat::zeros(img.left.size(), CV_8U);
      // the ground from 3 m to 35 m (rows 208 and below; the horizon walls stand at the world's edge)
      mask(upper ? cv::Rect(0, 0, 512, 192) : cv::Rect(0, 208, 512, 176)).setTo(255);
      std::vector<cv::KeyPoint> orb;
      cv::ORB::create(1000)->detect(img.left, orb, mask);
      std::vector<cv::Point2f> gftt;
      cv::goodFeaturesToTrack(img.left, gftt, 1000, 0.01, 7, mask);
      const std::string what = upper ? "facade" : cs.surface;
      std::printf("%-10s ORB %4zu GFTT %4zu (%s of a 512x384 image)\n", what.c_str(), orb.size(), gftt.size(),
                  upper ? "upper half" : "rows 208-383");
      EXPECT_GE(static_cast<int>(gftt.size()), upper ? cs.min_gftt : (cs.surface == "pavement" ? 200 : cs.min_gftt)) << what;
    }
  }
}

}  // namespace
}  // namespace gvo::sim

namespace gvo::sim {
namespace {

// The horizon walls: from the middle of an open world, every heading sees
// structure along the horizon (the band of rows around the image's centre).
TEST(WorldTextures, HorizonAllAround) {
  WorldOptions w;
  w.layout = "open";
  w.min_ing = {-60.0, -60.0};
  w.max_ing = {60.0, 60.0};
  w.terrain_amplitude_m = 0.0;
  w.procedural_textures = true;
  w.texture_seed = 5;
  const VehicleOptions v;
  const ModelPtr m = CompileMjcf(BuildMjcf(w, v, {0.0, 0.0}, 0.0, 0.002), "test");
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m.get()), mj_deleteData);
  std::unique_ptr<camera::StereoRenderer> r;
  try {
    camera::StereoRendererOptions ro;
    std::copy(std::begin(kCameraGeomGroups), std::end(kCameraGeomGroups), ro.geom_groups.begin());
    r = std::make_unique<camera::StereoRenderer>(m.get(), ro);
  } catch (const camera::GlUnavailableError& e) {
    GTEST_SKIP() << "no offscreen GL context: " << e.what();
  }
  const int qadr = m->jnt_qposadr[m->body_jntadr[mj_name2id(m.get(), mjOBJ_BODY, kVehicleBody)]];
  for (int k = 0; k < 4; ++k) {
    // turned about z in the free joint's quaternion (w, x, y, z)
    const double yaw = k * 0.5 * 3.14159265358979323846 + 0.3;
    d->qpos[qadr + 3] = std::cos(0.5 * yaw);
    d->qpos[qadr + 6] = std::sin(0.5 * yaw);
    mj_forward(m.get(), d.get());
    camera::StereoImages img;
    r->Render(d.get(), false, &img);
    if (const char* dump = std::getenv("GVO_TEXTURE_DUMP"))
      cv::imwrite(std::string(dump) + "/horizon_" + std::to_string(k) + ".png", img.left);
    cv::Mat mask = cv::Mat::zeros(img.left.size(), CV_8U);
    mask(cv::Rect(0, 140, 512, 60)).setTo(255);
    std::vector<cv::Point2f> gftt;
    cv::goodFeaturesToTrack(img.left, gftt, 1000, 0.01, 7, mask);
    std::printf("horizon heading %d: GFTT %zu in rows 140-200\n", k, gftt.size());
    EXPECT_GE(gftt.size(), 15u) << "heading " << k;
  }
}

}  // namespace
}  // namespace gvo::sim
