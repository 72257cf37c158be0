#include "tools/eval/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/png_io.h"

namespace gvo::tools::plot {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.45;
constexpr double kLabelScale = 0.55;
constexpr double kTitleScale = 0.7;
constexpr double kLegendScale = 0.5;
constexpr int kShift = 4;  // sub-pixel bits of the polyline coordinates
constexpr double kSub = 1 << kShift;

cv::Scalar Bgr(const Color& c) { return cv::Scalar(c.b, c.g, c.r); }
const cv::Scalar kBlack(0, 0, 0), kGrid(228, 228, 228), kFrame(90, 90, 90), kWhite(255, 255, 255);

// Hershey fonts have ASCII glyphs only.
std::string Ascii(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return out;
}

cv::Size TextSize(const std::string& s, double scale, int thickness, int* baseline = nullptr) {
  int b = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, thickness, &b);
  if (baseline) *baseline = b;
  return sz;
}

// Draws text with its bounding box anchored: ax, ay in {0 = left/top, 1 = centre, 2 = right/bottom}.
void Text(cv::Mat& img, const std::string& s, cv::Point at, int ax, int ay, double scale, int thickness,
          const cv::Scalar& color) {
  const std::string a = Ascii(s);
  const cv::Size sz = TextSize(a, scale, thickness);
  int x = at.x, y = at.y;  // putText takes the bottom-left of the glyphs (above the baseline)
  if (ax == 1) x -= sz.width / 2;
  if (ax == 2) x -= sz.width;
  if (ay == 0) y += sz.height;
  if (ay == 1) y += sz.height / 2;
  cv::putText(img, a, cv::Point(x, y), kFont, scale, color, thickness, cv::LINE_AA);
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool Empty() const { return !(lo <= hi); }
};

// Pads a data range so the extreme points do not sit on the frame.
Range Padded(Range r, bool from_zero) {
  if (r.Empty()) r.lo = 0.0, r.hi = 1.0;
  if (from_zero) r.Add(0.0);
  double span = r.hi - r.lo;
  if (!(span > 1e-12 * std::max(1.0, std::fabs(r.lo)))) {
    const double half = std::max(1.0, 0.05 * std::fabs(r.lo));
    r.lo -= half;
    r.hi += half;
    return r;
  }
  const double pad = 0.04 * span;
  const bool lo_zero = from_zero && r.lo == 0.0, hi_zero = from_zero && r.hi == 0.0;
  if (!lo_zero) r.lo -= pad;
  if (!hi_zero) r.hi += pad;
  return r;
}

// Data coordinates -> pixel coordinates inside the axes box.
struct Mapper {
  Range x, y;
  int w = 1, h = 1;
  double Px(double v) const { return (v - x.lo) / (x.hi - x.lo) * w; }
  double Py(double v) const { return h - (v - y.lo) / (y.hi - y.lo) * h; }
  // Fixed-point pixel, clamped so wild values cannot overflow an int.
  cv::Point Fixed(double vx, double vy) const {
    const double lim = 1e5;
    return cv::Point(static_cast<int>(std::lround(std::clamp(Px(vx), -lim, lim) * kSub)),
                     static_cast<int>(std::lround(std::clamp(Py(vy), -lim, lim) * kSub)));
  }
  cv::Point Pixel(double vx, double vy) const {
    const double lim = 1e5;
    return cv::Point(static_cast<int>(std::lround(std::clamp(Px(vx), -lim, lim))),
                     static_cast<int>(std::lround(std::clamp(Py(vy), -lim, lim))));
  }
};

void DrawMarker(cv::Mat& img, cv::Point p, Marker m, const cv::Scalar& color) {
  const int r = 4;
  switch (m) {
    case Marker::kNone:
      break;
    case Marker::kCircle:
      cv::circle(img, p, r, color, cv::FILLED, cv::LINE_AA);
      break;
    case Marker::kSquare:
      cv::rectangle(img, cv::Point(p.x - r, p.y - r), cv::Point(p.x + r, p.y + r), color, cv::FILLED);
      break;
    case Marker::kTriangle: {
      const cv::Point pts[3] = {{p.x, p.y - r - 1}, {p.x - r - 1, p.y + r}, {p.x + r + 1, p.y + r}};
      cv::fillConvexPoly(img, pts, 3, color, cv::LINE_AA);
      break;
    }
    case Marker::kCross:
      cv::line(img, {p.x - r, p.y - r}, {p.x + r, p.y + r}, color, 2, cv::LINE_AA);
      cv::line(img, {p.x - r, p.y + r}, {p.x + r, p.y - r}, color, 2, cv::LINE_AA);
      break;
  }
}

void DrawSeries(cv::Mat& area, const Mapper& map, const Series& s) {
  const cv::Scalar color = Bgr(s.color);
  const int width = std::clamp(s.line_width, 1, 10);
  if (s.line) {
    // one polyline per run of finite points
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (run.size() >= 2) cv::polylines(area, run, false, color, width, cv::LINE_AA, kShift);
      run.clear();
    };
    for (size_t i = 0; i < s.xs.size(); ++i) {
      if (!std::isfinite(s.xs[i]) || !std::isfinite(s.ys[i])) {
        flush();
        continue;
      }
      run.push_back(map.Fixed(s.xs[i], s.ys[i]));
    }
    flush();
  }
  if (s.marker != Marker::kNone) {
    for (size_t i = 0; i < s.xs.size(); ++i)
      if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i])) DrawMarker(area, map.Pixel(s.xs[i], s.ys[i]), s.marker, color);
  }
}

// Draws the legend in the corner of the axes box that hides the fewest data
// pixels (`data` is non-zero where data was drawn).
void DrawLegend(cv::Mat& area, const cv::Mat& data, const std::vector<Series>& series) {
  std::vector<const Series*> shown;
  for (const auto& s : series)
    if (!s.name.empty()) shown.push_back(&s);
  if (shown.empty()) return;
  int text_w = 0;
  for (const auto* s : shown) text_w = std::max(text_w, TextSize(Ascii(s->name), kLegendScale, 1).width);
  const int row = 22, sample = 34, pad = 8;
  const int w = pad + sample + 8 + text_w + pad, h = pad + row * static_cast<int>(shown.size()) + pad / 2;
  const int x_right = std::max(0, area.cols - w - 10), y_bottom = std::max(0, area.rows - h - 10);
  const cv::Point corners[4] = {{x_right, 10}, {10, 10}, {x_right, y_bottom}, {10, y_bottom}};
  cv::Point tl = corners[0];
  int best = -1;
  for (const cv::Point& c : corners) {
    const cv::Rect r = cv::Rect(c, cv::Size(w + 1, h + 1)) & cv::Rect(0, 0, data.cols, data.rows);
    const int hidden = cv::countNonZero(data(r));
    if (best < 0 || hidden < best) best = hidden, tl = c;
  }
  cv::rectangle(area, tl, tl + cv::Point(w, h), kWhite, cv::FILLED);
  cv::rectangle(area, tl, tl + cv::Point(w, h), kFrame, 1);
  for (size_t k = 0; k < shown.size(); ++k) {
    const Series& s = *shown[k];
    const int cy = tl.y + pad + row * static_cast<int>(k) + row / 2;
    const cv::Scalar color = Bgr(s.color);
    const cv::Point a(tl.x + pad, cy), b(tl.x + pad + sample, cy);
    if (s.line) cv::line(area, a, b, color, std::clamp(s.line_width, 1, 10), cv::LINE_AA);
    DrawMarker(area, (a + b) / 2, s.marker, color);
    Text(area, s.name, cv::Point(b.x + 8, cy), 0, 1, kLegendScale, 1, kBlack);
  }
}

}  // namespace

Color PaletteColor(int i) {
  static const Color kPalette[] = {
      {0, 114, 178},    // blue
      {213, 94, 0},     // vermillion
      {0, 158, 115},    // bluish green
      {204, 121, 167},  // reddish purple
      {230, 159, 0},    // orange
      {86, 180, 233},   // sky blue
      {120, 120, 120},  // gray
  };
  constexpr int n = sizeof(kPalette) / sizeof(kPalette[0]);
  return kPalette[((i % n) + n) % n];
}

bool PlotOptions::IsValid(std::string* why) const {
  if (width < 300 || height < 200 || width > 8000 || height > 8000) {
    if (why) *why = "the canvas must be between 300 x 200 and 8000 x 8000 pixels";
    return false;
  }
  return true;
}

std::vector<double> NiceTicks(double lo, double hi, int target, double* step_out) {
  std::vector<double> ticks;
  if (!(std::isfinite(lo) && std::isfinite(hi) && hi > lo) || target < 1) {
    if (step_out) *step_out = 1.0;
    if (std::isfinite(lo)) ticks.push_back(lo);
    return ticks;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.5 ? 2.0 : norm < 7.5 ? 5.0 : 10.0) * mag;
  if (step_out) *step_out = step;
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1.0) {
    const double v = k * step;
    if (v > hi + 1e-9 * step || ticks.size() > 100) break;
    ticks.push_back(v);
  }
  return ticks;
}

std::string FormatTick(double v, double step) {
  int decimals = 0;
  if (step > 0 && std::isfinite(step)) decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 10);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string RenderLinePlotPng(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                              const std::vector<Series>& series, const PlotOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw std::invalid_argument("plot '" + title + "': " + why);
  for (const auto& s : series)
    if (s.xs.size() != s.ys.size())
      throw std::invalid_argument("plot '" + title + "': series '" + s.name + "' has " + std::to_string(s.xs.size()) +
                                  " x values but " + std::to_string(s.ys.size()) + " y values");

  // data ranges over the finite points
  Range xr, yr;
  for (const auto& s : series)
    for (size_t i = 0; i < s.xs.size(); ++i)
      if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i])) xr.Add(s.xs[i]), yr.Add(s.ys[i]);
  xr = Padded(xr, opt.x_from_zero);
  yr = Padded(yr, opt.y_from_zero);

  // layout: the left margin fits the widest y tick label; two passes because
  // equal aspect widens a range after the box size is known
  const int top = 48, right = 24, bottom = 62;
  int left = 90;
  Mapper map;
  std::vector<double> xt, yt;
  double xstep = 1.0, ystep = 1.0;
  for (int pass = 0; pass < 2; ++pass) {
    map.w = opt.width - left - right;
    map.h = opt.height - top - bottom;
    map.x = xr;
    map.y = yr;
    if (opt.equal_aspect) {
      const double u = std::max((xr.hi - xr.lo) / map.w, (yr.hi - yr.lo) / map.h);
      const double cx = 0.5 * (xr.lo + xr.hi), cy = 0.5 * (yr.lo + yr.hi);
      map.x.lo = cx - 0.5 * u * map.w, map.x.hi = cx + 0.5 * u * map.w;
      map.y.lo = cy - 0.5 * u * map.h, map.y.hi = cy + 0.5 * u * map.h;
    }
    xt = NiceTicks(map.x.lo, map.x.hi, std::clamp(map.w / 110, 3, 10), &xstep);
    yt = NiceTicks(map.y.lo, map.y.hi, std::clamp(map.h / 70, 3, 10), &ystep);
    int label_w = 0;
    for (double v : yt) label_w = std::max(label_w, TextSize(FormatTick(v, ystep), kTickScale, 1).width);
    left = std::max(70, 10 + 22 + 10 + label_w + 8);
  }

  cv::Mat img(opt.height, opt.width, CV_8UC3, kWhite);
  const cv::Rect box(left, top, map.w, map.h);
  cv::Mat area = img(cv::Rect(left, top, map.w + 1, map.h + 1));

  // grid, ticks and tick labels
  for (double v : xt) {
    const int px = static_cast<int>(std::lround(map.Px(v)));
    cv::line(area, {px, 0}, {px, map.h}, kGrid, 1);
    cv::line(img, {left + px, top + map.h}, {left + px, top + map.h + 5}, kFrame, 1);
    Text(img, FormatTick(v, xstep), {left + px, top + map.h + 9}, 1, 0, kTickScale, 1, kBlack);
  }
  for (double v : yt) {
    const int py = static_cast<int>(std::lround(map.Py(v)));
    cv::line(area, {0, py}, {map.w, py}, kGrid, 1);
    cv::line(img, {left - 5, top + py}, {left, top + py}, kFrame, 1);
    Text(img, FormatTick(v, ystep), {left - 8, top + py}, 2, 1, kTickScale, 1, kBlack);
  }

  // data, clipped to the axes box by drawing into its sub-image
  const cv::Mat before = area.clone();
  for (const auto& s : series) DrawSeries(area, map, s);
  cv::Mat diff, data;
  cv::absdiff(area, before, diff);
  cv::cvtColor(diff, data, cv::COLOR_BGR2GRAY);
  cv::rectangle(img, box, kFrame, 1);
  DrawLegend(area, data, series);

  // title and axis labels
  Text(img, title, {opt.width / 2, top / 2}, 1, 1, kTitleScale, 2, kBlack);
  Text(img, xlabel, {left + map.w / 2, opt.height - 14}, 1, 2, kLabelScale, 1, kBlack);
  if (!ylabel.empty()) {
    const std::string a = Ascii(ylabel);
    int base = 0;
    const cv::Size sz = TextSize(a, kLabelScale, 1, &base);
    cv::Mat t(sz.height + base + 4, sz.width + 4, CV_8UC3, kWhite);
    cv::putText(t, a, cv::Point(2, sz.height + 2), kFont, kLabelScale, kBlack, 1, cv::LINE_AA);
    cv::Mat r;
    cv::rotate(t, r, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = 8, y = std::clamp(top + map.h / 2 - r.rows / 2, 0, std::max(0, opt.height - r.rows));
    if (x + r.cols <= img.cols && y + r.rows <= img.rows) r.copyTo(img(cv::Rect(x, y, r.cols, r.rows)));
  }

  const std::vector<uint8_t> png = EncodePng(img.data, img.cols, img.rows, img.channels(), img.step, 6);
  return std::string(png.begin(), png.end());
}

void LinePlot(const std::string& path, const std::string& title, const std::string& xlabel,
              const std::string& ylabel, const std::vector<Series>& series, const PlotOptions& options) {
  WriteFileAtomically(path, RenderLinePlotPng(title, xlabel, ylabel, series, options));
}

void LinePlot(const std::string& path, const std::string& title, const std::string& xlabel,
              const std::string& ylabel, const std::vector<Series>& series, bool equal_aspect) {
  PlotOptions o;
  o.equal_aspect = equal_aspect;
  LinePlot(path, title, xlabel, ylabel, series, o);
}

// Bars of a histogram as closed outlines (NaN between bars).
static Series HistogramBars(const std::vector<double>& values, double lo, double hi, double width, size_t* outside) {
  const size_t n = static_cast<size_t>(std::ceil((hi - lo) / width - 1e-9));
  std::vector<double> count(n, 0.0);
  *outside = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (v < lo || v >= hi) {
      ++*outside;
      continue;
    }
    count[std::min(n - 1, static_cast<size_t>((v - lo) / width))] += 1.0;
  }
  Series s;
  s.color = PaletteColor(0);
  for (size_t i = 0; i < n; ++i) {
    if (count[i] == 0) continue;
    const double x0 = lo + width * static_cast<double>(i), x1 = x0 + width;
    for (auto [x, y] : {std::pair{x0, 0.0}, {x0, count[i]}, {x1, count[i]}, {x1, 0.0}}) {
      s.xs.push_back(x);
      s.ys.push_back(y);
    }
    s.xs.push_back(std::numeric_limits<double>::quiet_NaN());
    s.ys.push_back(std::numeric_limits<double>::quiet_NaN());
  }
  if (s.xs.empty()) {  // an empty histogram still gets axes
    s.xs = {lo, hi};
    s.ys = {0.0, 0.0};
  }
  return s;
}

std::string RenderHistogramPng(const std::string& title, const std::string& xlabel, const std::vector<double>& values, double lo,
                      double hi, double width) {
  size_t outside = 0;
  Series s = HistogramBars(values, lo, hi, width, &outside);
  std::string t = title + " (" + std::to_string(values.size()) + " values";
  if (outside) t += ", " + std::to_string(outside) + " outside the axis";
  t += ")";
  PlotOptions po;
  po.width = 900;
  po.height = 550;
  po.y_from_zero = true;
  return RenderLinePlotPng(t, xlabel, "count", {s}, po);
}

}  // namespace gvo::tools::plot
