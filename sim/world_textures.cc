#include "sim/world_textures.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sensors/common/png_io.h"
#include "sensors/common/rng.h"

namespace gvo::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Value noise: a grid of uniform values in [-1, 1] upsampled (bicubic) to n x n.
cv::Mat Octave(int n, int grid, Rng* rng) {
  cv::Mat g(grid, grid, CV_32F);
  for (int r = 0; r < grid; ++r)
    for (int c = 0; c < grid; ++c) g.at<float>(r, c) = static_cast<float>(rng->Uniform(-1.0, 1.0));
  cv::Mat out;
  cv::resize(g, out, cv::Size(n, n), 0, 0, cv::INTER_CUBIC);
  return out;
}

// Sum of octaves (grid sizes and amplitudes) added to `img` (CV_32F, one channel).
void AddNoise(cv::Mat* img, const std::vector<std::pair<int, double>>& octaves, Rng* rng) {
  for (const auto& [grid, amp] : octaves) *img += amp * Octave(img->rows, grid, rng);
}

cv::Point2f RandomPoint(int n, Rng* rng) {
  return cv::Point2f(static_cast<float>(rng->Uniform(0.0, n)), static_cast<float>(rng->Uniform(0.0, n)));
}

// A grey level in [0, 1] as a drawing colour of a one-channel float image.
cv::Scalar Grey(double v) { return cv::Scalar(v); }

// Drawing with a sub-pixel shift: coordinates x 16.
constexpr int kShift = 4;
cv::Point P(const cv::Point2f& p) { return cv::Point(cvRound(p.x * 16.0f), cvRound(p.y * 16.0f)); }
int R(double r) { return std::max(1, cvRound(r * 16.0)); }

std::string EncodeRgb(const cv::Mat& bgr_float) {
  cv::Mat u8;
  bgr_float.convertTo(u8, CV_8U, 255.0);
  const std::vector<uint8_t> buf = EncodePng(u8.data, u8.cols, u8.rows, u8.channels(), u8.step, 6);
  return std::string(buf.begin(), buf.end());
}

// A tinted colour image from a grey one: channel = grey x tint (B, G, R).
cv::Mat Tint(const cv::Mat& grey, const cv::Scalar& bgr) {
  std::vector<cv::Mat> ch = {grey * bgr[0], grey * bgr[1], grey * bgr[2]};
  cv::Mat out;
  cv::merge(ch, out);
  return out;
}

cv::Mat Pavement(int n, double tile_m, Rng* rng) {
  const double px_per_m = n / tile_m;
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.42));
  AddNoise(&g, {{4, 0.05}, {16, 0.05}, {64, 0.04}, {256, 0.05}, {n / 2, 0.05}}, rng);
  // patches of newer and older asphalt (0.5 - 3 m), softened
  cv::Mat patches(n, n, CV_32F, cv::Scalar(0.0));
  for (int i = 0; i < 14; ++i) {
    const cv::Point2f c = RandomPoint(n, rng);
    const cv::Size2f s(static_cast<float>(rng->Uniform(0.5, 3.0) * px_per_m), static_cast<float>(rng->Uniform(0.3, 2.0) * px_per_m));
    cv::ellipse(patches, cv::RotatedRect(c, s, static_cast<float>(rng->Uniform(0.0, 180.0))), Grey(rng->Uniform(-0.12, 0.1)), -1, cv::LINE_AA);
  }
  cv::GaussianBlur(patches, patches, cv::Size(0, 0), 2.0);
  g += patches;
  // aggregate: light and dark stones of 1 - 4 cm
  for (int i = 0; i < n * n / 90; ++i) {
    const cv::Point2f c = RandomPoint(n, rng);
    const double r = rng->Uniform(0.005, 0.02) * px_per_m;
    const double v = rng->Uniform() < 0.55 ? rng->Uniform(0.55, 0.85) : rng->Uniform(0.12, 0.28);
    cv::circle(g, P(c), R(r), Grey(v), -1, cv::LINE_AA, kShift);
  }
  // cracks: random walks of 0.5 - 3 m, 0.5 - 1.5 cm wide
  for (int i = 0; i < 22; ++i) {
    cv::Point2f p = RandomPoint(n, rng);
    double a = rng->Uniform(0.0, 2.0 * kPi);
    const int steps = static_cast<int>(rng->Uniform(10, 60));
    const int w = std::max(1, cvRound(rng->Uniform(0.005, 0.015) * px_per_m));
    for (int k = 0; k < steps; ++k) {
      a += rng->Normal(0.0, 0.5);
      const cv::Point2f q = p + cv::Point2f(static_cast<float>(std::cos(a) * 0.05 * px_per_m), static_cast<float>(std::sin(a) * 0.05 * px_per_m));
      cv::line(g, P(p), P(q), Grey(0.13), w, cv::LINE_AA, kShift);
      p = q;
    }
  }
  // oil stains
  for (int i = 0; i < 10; ++i) {
    const cv::Point2f c = RandomPoint(n, rng);
    cv::circle(g, P(c), R(rng->Uniform(0.1, 0.4) * px_per_m), Grey(rng->Uniform(0.18, 0.3)), -1, cv::LINE_AA, kShift);
  }
  cv::min(cv::max(g, 0.0), 1.0, g);
  return Tint(g, cv::Scalar(1.0, 1.0, 0.98));
}

cv::Mat Grass(int n, double tile_m, Rng* rng) {
  const double px_per_m = n / tile_m;
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.5));
  AddNoise(&g, {{4, 0.08}, {16, 0.08}, {64, 0.06}, {256, 0.05}}, rng);
  // bare, trodden spots
  for (int i = 0; i < 12; ++i)
    cv::ellipse(g, cv::RotatedRect(RandomPoint(n, rng), cv::Size2f(static_cast<float>(rng->Uniform(0.3, 1.5) * px_per_m), static_cast<float>(rng->Uniform(0.2, 0.8) * px_per_m)), static_cast<float>(rng->Uniform(0.0, 180.0))), Grey(rng->Uniform(0.62, 0.75)), -1, cv::LINE_AA);
  cv::GaussianBlur(g, g, cv::Size(0, 0), 1.5);
  // blades: short strokes of 2 - 6 cm
  for (int i = 0; i < 20000; ++i) {
    const cv::Point2f c = RandomPoint(n, rng);
    const double a = rng->Uniform(0.0, 2.0 * kPi), l = rng->Uniform(0.02, 0.06) * px_per_m;
    const cv::Point2f d(static_cast<float>(std::cos(a) * l), static_cast<float>(std::sin(a) * l));
    cv::line(g, P(c), P(c + d), Grey(rng->Uniform() < 0.5 ? rng->Uniform(0.25, 0.4) : rng->Uniform(0.6, 0.8)), 1, cv::LINE_AA, kShift);
  }
  cv::Mat bgr = Tint(g, cv::Scalar(0.35, 0.85, 0.55));
  // clover leaves (dark blobs) and daisies (white blobs with a yellow eye)
  for (int i = 0; i < 400; ++i)
    cv::circle(bgr, P(RandomPoint(n, rng)), R(rng->Uniform(0.015, 0.04) * px_per_m), cv::Scalar(0.12, 0.3, 0.15), -1, cv::LINE_AA, kShift);
  for (int i = 0; i < 250; ++i) {
    const cv::Point2f c = RandomPoint(n, rng);
    const double r = rng->Uniform(0.01, 0.025) * px_per_m;
    cv::circle(bgr, P(c), R(r), cv::Scalar(0.92, 0.95, 0.95), -1, cv::LINE_AA, kShift);
    cv::circle(bgr, P(c), R(0.4 * r), cv::Scalar(0.1, 0.8, 0.95), -1, cv::LINE_AA, kShift);
  }
  cv::min(cv::max(bgr, 0.0), 1.0, bgr);
  return bgr;
}

cv::Mat Snow(int n, double tile_m, Rng* rng) {
  const double px_per_m = n / tile_m;
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.86));
  AddNoise(&g, {{3, 0.04}, {12, 0.035}, {48, 0.02}, {256, 0.012}}, rng);
  // tyre ruts: pairs of soft grey bands across the tile
  for (int i = 0; i < 2; ++i) {
    const cv::Point2f a = RandomPoint(n, rng), b = RandomPoint(n, rng);
    const cv::Point2f d = b - a, nrm(-d.y / std::hypot(d.x, d.y), d.x / std::hypot(d.x, d.y));
    for (float s : {-0.7f, 0.7f}) {
      const cv::Point2f o = nrm * static_cast<float>(s * px_per_m);
      cv::line(g, P(a + o - 4.0f * d), P(b + o + 4.0f * d), Grey(0.72), std::max(1, cvRound(0.25 * px_per_m)), cv::LINE_AA, kShift);
    }
  }
  cv::GaussianBlur(g, g, cv::Size(0, 0), 3.0);
  // footprints along a few walks: dark ellipses of 28 x 10 cm
  for (int w = 0; w < 6; ++w) {
    cv::Point2f p = RandomPoint(n, rng);
    double a = rng->Uniform(0.0, 2.0 * kPi);
    for (int k = 0; k < 30; ++k) {
      a += rng->Normal(0.0, 0.08);
      const cv::Point2f step(static_cast<float>(std::cos(a) * 0.35 * px_per_m), static_cast<float>(std::sin(a) * 0.35 * px_per_m));
      const cv::Point2f side(static_cast<float>(-std::sin(a) * 0.1 * px_per_m * (k % 2 ? 1 : -1)), static_cast<float>(std::cos(a) * 0.1 * px_per_m * (k % 2 ? 1 : -1)));
      cv::ellipse(g, cv::RotatedRect(p + side, cv::Size2f(static_cast<float>(0.28 * px_per_m), static_cast<float>(0.1 * px_per_m)), static_cast<float>(a * 180.0 / kPi)), Grey(rng->Uniform(0.62, 0.72)), -1, cv::LINE_AA);
      p += step;
    }
  }
  cv::Mat bgr = Tint(g, cv::Scalar(1.0, 0.99, 0.97));
  // grass tufts poking through, in clusters
  for (int c = 0; c < 60; ++c) {
    const cv::Point2f centre = RandomPoint(n, rng);
    for (int i = 0; i < 25; ++i) {
      const cv::Point2f p = centre + cv::Point2f(static_cast<float>(rng->Normal(0.0, 0.25 * px_per_m)), static_cast<float>(rng->Normal(0.0, 0.25 * px_per_m)));
      const double a = rng->Uniform(0.0, 2.0 * kPi), l = rng->Uniform(0.02, 0.05) * px_per_m;
      cv::line(bgr, P(p), P(p + cv::Point2f(static_cast<float>(std::cos(a) * l), static_cast<float>(std::sin(a) * l))), cv::Scalar(0.2, 0.35, 0.3), 1, cv::LINE_AA, kShift);
    }
  }
  cv::min(cv::max(bgr, 0.0), 1.0, bgr);
  return bgr;
}

cv::Mat Asphalt(int n, double tile_m, Rng* rng) {
  const double px_per_m = n / tile_m;
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.5));
  AddNoise(&g, {{2, 0.017}, {8, 0.017}, {32, 0.012}}, rng);
  // the binder's grain: a value a texel, softened to about 2 texels
  cv::Mat grain(n, n, CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) grain.at<float>(r, c) = static_cast<float>(rng->Uniform(-0.07, 0.07));
  cv::GaussianBlur(grain, grain, cv::Size(0, 0), 0.7);
  g += grain;
  // patches of a slightly different surface (repairs), soft-edged
  cv::Mat patches(n, n, CV_32F, cv::Scalar(0.0));
  for (int i = 0; i < 4; ++i) {
    const cv::Size2f s(static_cast<float>(rng->Uniform(0.5, 2.0) * px_per_m), static_cast<float>(rng->Uniform(0.3, 1.0) * px_per_m));
    cv::ellipse(patches, cv::RotatedRect(RandomPoint(n, rng), s, static_cast<float>(rng->Uniform(0.0, 180.0))),
                Grey(rng->Uniform(-0.03, 0.03)), -1, cv::LINE_AA);
  }
  cv::GaussianBlur(patches, patches, cv::Size(0, 0), 0.05 * px_per_m);
  g += patches;
  // exposed aggregate: stones of 2 - 8 mm across, 1500 a square metre, most lighter than the binder
  const int stones = static_cast<int>(1500.0 * tile_m * tile_m);
  for (int i = 0; i < stones; ++i) {
    const double r = rng->Uniform(0.001, 0.004) * px_per_m;
    const double v = rng->Uniform() < 0.7 ? rng->Uniform(0.55, 0.68) : rng->Uniform(0.36, 0.43);
    cv::circle(g, P(RandomPoint(n, rng)), R(r), Grey(v), -1, cv::LINE_AA, kShift);
  }
  cv::min(cv::max(g, 0.0), 1.0, g);
  return Tint(g, cv::Scalar(1.0, 1.0, 0.98));
}

cv::Mat Sward(int n, double tile_m, Rng* rng) {
  const double px_per_m = n / tile_m;
  // the shade between the tufts, mottled at the decimetre scale
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.3));
  AddNoise(&g, {{static_cast<int>(std::max(2.0, tile_m * 2.0)), 0.06}, {static_cast<int>(std::max(4.0, tile_m * 10.0)), 0.05}}, rng);
  // tufts of 4 - 12 cm, 150 a square metre, each a fan of blades in a grey of its own
  const int tufts = static_cast<int>(150.0 * tile_m * tile_m);
  for (int i = 0; i < tufts; ++i) {
    const cv::Point2f c = RandomPoint(n, rng);
    const double size = rng->Uniform(0.04, 0.12) * px_per_m, lit = rng->Uniform(0.45, 0.95);
    const double lean = rng->Uniform(0.0, 2.0 * kPi);
    const int blades = static_cast<int>(rng->UniformInt(4, 9));
    for (int k = 0; k < blades; ++k) {
      const double a = lean + rng->Uniform(-0.6, 0.6), l = size * rng->Uniform(0.5, 1.0);
      const cv::Point2f d(static_cast<float>(std::cos(a) * l), static_cast<float>(std::sin(a) * l));
      const double v = lit * rng->Uniform(0.8, 1.05);
      cv::line(g, P(c), P(c + d), Grey(v), std::max(1, cvRound(0.012 * px_per_m)), cv::LINE_AA, kShift);
    }
  }
  cv::min(cv::max(g, 0.0), 1.0, g);
  return Tint(g, cv::Scalar(0.55, 0.95, 0.75));
}

cv::Mat Facade(int n, Rng* rng) {
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.62));
  AddNoise(&g, {{6, 0.05}, {32, 0.03}, {128, 0.03}, {n / 2, 0.04}}, rng);
  cv::Mat bgr = Tint(g, cv::Scalar(0.82, 0.9, 1.0));
  // panel seams
  const int cols = 7, rows = 6;
  const double cw = static_cast<double>(n) / cols, rh = static_cast<double>(n) / rows;
  for (int r = 1; r < rows; ++r)
    cv::line(bgr, P(cv::Point2f(0.0f, static_cast<float>(r * rh))), P(cv::Point2f(static_cast<float>(n), static_cast<float>(r * rh))), cv::Scalar(0.35, 0.38, 0.4), 2, cv::LINE_AA, kShift);
  // windows: jittered sizes, frames, glass and blinds all drawn per window
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (rng->Uniform() < 0.1) continue;  // a blank panel
      const double w = cw * rng->Uniform(0.45, 0.7), h = rh * rng->Uniform(0.45, 0.65);
      const double x0 = c * cw + 0.5 * (cw - w) + rng->Uniform(-0.06, 0.06) * cw;
      const double y0 = r * rh + 0.5 * (rh - h) + rng->Uniform(-0.05, 0.05) * rh;
      const cv::Point2f a(static_cast<float>(x0), static_cast<float>(y0)), b(static_cast<float>(x0 + w), static_cast<float>(y0 + h));
      const double frame = rng->Uniform(0.1, 0.9);
      cv::rectangle(bgr, P(a - cv::Point2f(4, 4)), P(b + cv::Point2f(4, 4)), cv::Scalar(frame, frame, frame), -1, cv::LINE_AA, kShift);
      const double glass = rng->Uniform(0.05, 0.35);
      cv::rectangle(bgr, P(a), P(b), cv::Scalar(glass + 0.08, glass + 0.03, glass), -1, cv::LINE_AA, kShift);
      // a blind down to a random height, and a mullion
      const double blind = rng->Uniform(0.0, 0.8);
      if (blind > 0.15)
        cv::rectangle(bgr, P(a), P(cv::Point2f(b.x, static_cast<float>(y0 + blind * h))), cv::Scalar(0.7, 0.75, 0.78) * rng->Uniform(0.8, 1.1), -1, cv::LINE_AA, kShift);
      const float xm = static_cast<float>(x0 + w * rng->Uniform(0.35, 0.65));
      cv::line(bgr, P(cv::Point2f(xm, a.y)), P(cv::Point2f(xm, b.y)), cv::Scalar(frame, frame, frame), 3, cv::LINE_AA, kShift);
    }
  // stains and signs
  for (int i = 0; i < 12; ++i)
    cv::circle(bgr, P(RandomPoint(n, rng)), R(rng->Uniform(3.0, 14.0)), cv::Scalar::all(rng->Uniform(0.2, 0.9)), -1, cv::LINE_AA, kShift);
  cv::min(cv::max(bgr, 0.0), 1.0, bgr);
  return bgr;
}

// A distant edge of the world: hills and a tree line against a pale sky, for
// a box 1024 px wide (its length) and 1024 px high (its height, about
// horizon_aspect times less): crowns are drawn squashed by that aspect.
cv::Mat Horizon(int n, double aspect, Rng* rng) {
  cv::Mat bgr(n, n, CV_32FC3, cv::Scalar(0.95, 0.9, 0.85));
  // sky: a vertical gradient with faint cloud noise
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.0));
  AddNoise(&g, {{4, 0.04}, {16, 0.02}}, rng);
  for (int r = 0; r < n; ++r) {
    const float t = static_cast<float>(r) / n;
    for (int c = 0; c < n; ++c)
      bgr.at<cv::Vec3f>(r, c) = cv::Vec3f(0.97f - 0.12f * (1 - t), 0.95f - 0.12f * (1 - t), 0.9f - 0.15f * (1 - t)) + cv::Vec3f::all(g.at<float>(r, c));
  }
  // far hills: a smooth ridge line
  std::vector<cv::Point> ridge;
  const cv::Mat h = Octave(n, 9, rng);
  for (int c = 0; c < n; ++c) ridge.push_back(cv::Point(c, cvRound(n * (0.55 + 0.08 * h.at<float>(0, c)))));
  ridge.push_back(cv::Point(n - 1, n - 1));
  ridge.push_back(cv::Point(0, n - 1));
  cv::fillPoly(bgr, std::vector<std::vector<cv::Point>>{ridge}, cv::Scalar(0.62, 0.64, 0.6), cv::LINE_AA);
  // the tree line: crowns of 3-10 m, squashed by the aspect, in two depths
  for (int layer = 0; layer < 2; ++layer) {
    const double base = n * (layer == 0 ? 0.72 : 0.8);
    const double shade = layer == 0 ? 0.38 : 0.22;
    for (double x = 0.0; x < n;) {
      const double w = rng->Uniform(6.0, 22.0), hh = w * aspect * rng->Uniform(0.8, 1.6) * 0.5;
      const cv::Point2f c(static_cast<float>(x + 0.5 * w), static_cast<float>(base - hh * rng->Uniform(0.3, 1.0)));
      const double v = shade * rng->Uniform(0.7, 1.3);
      cv::ellipse(bgr, cv::RotatedRect(c, cv::Size2f(static_cast<float>(w), static_cast<float>(hh * 2.0)), 0.0f), cv::Scalar(v * 0.8, v, v * 0.85), -1, cv::LINE_AA);
      cv::rectangle(bgr, cv::Point(cvRound(c.x - 0.5 * w), cvRound(c.y)), cv::Point(cvRound(c.x + 0.5 * w), n - 1), cv::Scalar(v * 0.8, v, v * 0.85), -1);
      x += w * rng->Uniform(0.5, 1.1);
    }
  }
  // a few buildings' roofs and masts between the trees
  for (int i = 0; i < 6; ++i) {
    const double x0 = rng->Uniform(0.0, n - 40.0), w = rng->Uniform(8.0, 40.0), top = n * rng->Uniform(0.55, 0.68);
    cv::rectangle(bgr, cv::Point(cvRound(x0), cvRound(top)), cv::Point(cvRound(x0 + w), n - 1), cv::Scalar::all(rng->Uniform(0.3, 0.7)), -1);
  }
  cv::min(cv::max(bgr, 0.0), 1.0, bgr);
  return bgr;
}

// Foliage (a cube texture on forest boxes and tree crowns): dark shade with
// leaf clusters of 2-8 px lit from above at random (a crown's sunlit and shaded leaves).
cv::Mat Foliage(int n, Rng* rng) {
  cv::Mat g(n, n, CV_32F, cv::Scalar(0.16));
  AddNoise(&g, {{4, 0.05}, {16, 0.05}, {64, 0.04}}, rng);
  for (int i = 0; i < n * n / 12; ++i) {
    const cv::Point2f c = RandomPoint(n, rng);
    const double r = rng->Uniform(1.0, 4.0), lift = 1.0 - c.y / n;  // brighter towards the top
    const double v = rng->Uniform() < 0.3 + 0.3 * lift ? rng->Uniform(0.3, 0.62) : rng->Uniform(0.04, 0.2);
    cv::ellipse(g, cv::RotatedRect(c, cv::Size2f(static_cast<float>(2.0 * r), static_cast<float>(r)), static_cast<float>(rng->Uniform(0.0, 180.0))), Grey(v), -1, cv::LINE_AA);
  }
  // gaps through the canopy: sky-coloured specks
  for (int i = 0; i < n / 2; ++i)
    cv::circle(g, P(RandomPoint(n, rng)), R(rng->Uniform(0.8, 2.5)), Grey(rng->Uniform(0.7, 0.9)), -1, cv::LINE_AA, kShift);
  cv::min(cv::max(g, 0.0), 1.0, g);
  return Tint(g, cv::Scalar(0.55, 0.95, 0.7));
}

}  // namespace

bool WorldTextureOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(ground_px >= 64 && ground_px <= 4096 && facade_px >= 64 && facade_px <= 4096))
    return fail("texture sizes must be in [64, 4096] px");
  if (!(ground_tile_m >= 1.0 && ground_tile_m <= 200.0)) return fail("ground_tile_m must be in [1, 200] m");
  return true;
}

std::vector<WorldTexture> MakeWorldTextures(uint64_t seed, const WorldTextureOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("world textures: " + why);
  std::vector<WorldTexture> out;
  auto add = [&](const std::string& name, const cv::Mat& img) {
    out.push_back({name, "tex_" + name + ".png", EncodeRgb(img)});
  };
  Rng pavement(DeriveSeed(seed, "texture_pavement")), grass(DeriveSeed(seed, "texture_grass")),
      snow(DeriveSeed(seed, "texture_snow_grass")), facade(DeriveSeed(seed, "texture_facade")),
      horizon(DeriveSeed(seed, "texture_horizon"));
  add("pavement", Pavement(o.ground_px, o.ground_tile_m, &pavement));
  add("grass", Grass(o.ground_px, o.ground_tile_m, &grass));
  add("snow_grass", Snow(o.ground_px, o.ground_tile_m, &snow));
  add("facade", Facade(o.facade_px, &facade));
  add("horizon", Horizon(o.facade_px, 8.0, &horizon));
  return out;
}

WorldTexture MakeAsphaltTexture(uint64_t seed, int px, double tile_m) {
  if (!(px >= 64 && px <= 4096)) throw std::invalid_argument("asphalt texture: size must be in [64, 4096] px");
  if (!(tile_m >= 1.0 && tile_m <= 200.0)) throw std::invalid_argument("asphalt texture: tile must be in [1, 200] m");
  Rng rng(DeriveSeed(seed, "texture_asphalt"));
  return {"asphalt", "tex_asphalt.png", EncodeRgb(Asphalt(px, tile_m, &rng))};
}

WorldTexture MakeSwardTexture(uint64_t seed, int px, double tile_m) {
  if (!(px >= 64 && px <= 4096)) throw std::invalid_argument("sward texture: size must be in [64, 4096] px");
  if (!(tile_m >= 0.5 && tile_m <= 50.0)) throw std::invalid_argument("sward texture: tile must be in [0.5, 50] m");
  Rng rng(DeriveSeed(seed, "texture_sward"));
  return {"sward", "tex_sward.png", EncodeRgb(Sward(px, tile_m, &rng))};
}

WorldTexture MakeFoliageTexture(uint64_t seed, int px) {
  if (!(px >= 64 && px <= 4096)) throw std::invalid_argument("foliage texture: size must be in [64, 4096] px");
  Rng rng(DeriveSeed(seed, "texture_foliage"));
  return {"foliage", "tex_foliage.png", EncodeRgb(Foliage(px, &rng))};
}

}  // namespace gvo::sim
