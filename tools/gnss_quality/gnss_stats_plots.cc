#include "tools/gnss_quality/gnss_stats_plots.h"

#include <algorithm>
#include <cmath>

#include "tools/eval/plot.h"
#include "tools/gnss_quality/gnss_stats_internal.h"

namespace gvo::tools {

namespace {

using gnss_stats_internal::kNaN;
using gnss_stats_internal::SysKey;

// Bars of a histogram as closed outlines (NaN between bars).
plot::Series Bars(const std::vector<double>& values, double lo, double hi, double width, size_t* outside) {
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
  plot::Series s;
  s.color = plot::PaletteColor(0);
  for (size_t i = 0; i < n; ++i) {
    if (count[i] == 0) continue;
    const double x0 = lo + width * static_cast<double>(i), x1 = x0 + width;
    for (auto [x, y] : {std::pair{x0, 0.0}, {x0, count[i]}, {x1, count[i]}, {x1, 0.0}}) {
      s.xs.push_back(x);
      s.ys.push_back(y);
    }
    s.xs.push_back(kNaN);
    s.ys.push_back(kNaN);
  }
  if (s.xs.empty()) {  // an empty histogram still gets axes
    s.xs = {lo, hi};
    s.ys = {0.0, 0.0};
  }
  return s;
}

std::string Histogram(const std::string& title, const std::string& xlabel, const std::vector<double>& values, double lo,
                      double hi, double width) {
  size_t outside = 0;
  plot::Series s = Bars(values, lo, hi, width, &outside);
  std::string t = title + " (" + std::to_string(values.size()) + " values";
  if (outside) t += ", " + std::to_string(outside) + " outside the axis";
  t += ")";
  plot::PlotOptions po;
  po.width = 900;
  po.height = 550;
  po.y_from_zero = true;
  return plot::RenderLinePlotPng(t, xlabel, "count", {s}, po);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> RenderGnssStatsPlots(const GnssStats& s) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& st : s.systems) {
    if (st.sat_epochs == 0) continue;
    const std::string k = SysKey(st.system), name = SystemName(st.system);
    out.emplace_back("cn0_" + k + ".png", Histogram(name + " C/N0", "C/N0 (dB-Hz)", st.cn0_dbhz, 10.0, 60.0, 1.0));
    std::vector<double> log_len;
    for (int n : st.arc_lengths) log_len.push_back(std::log10(static_cast<double>(n)));
    out.emplace_back("arcs_" + k + ".png", Histogram(name + " phase arc lengths", "arc length, log10(epochs)",
                                                     log_len, 0.0, 4.0, 0.1));
    std::vector<double> dd_mm;
    for (double x : st.dd_values_m) dd_mm.push_back(1000.0 * x);
    out.emplace_back("dd_" + k + ".png", Histogram(name + " 1 s DD phase residual (" + st.dd_mode + ")",
                                                   "residual (mm)", dd_mm, -100.0, 100.0, 2.0));
    std::vector<double> cmc_cm;
    for (double x : st.cmc_diff_values_m) cmc_cm.push_back(100.0 * x);
    out.emplace_back("cmc_" + k + ".png", Histogram(name + " code minus carrier, first difference / sqrt 2",
                                                    "CMC (cm)", cmc_cm, -300.0, 300.0, 5.0));
  }
  return out;
}

}  // namespace gvo::tools
