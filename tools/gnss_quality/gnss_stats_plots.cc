#include "tools/gnss_quality/gnss_stats_plots.h"

#include <algorithm>
#include <cmath>

#include "tools/eval/plot.h"
#include "tools/gnss_quality/gnss_stats_internal.h"

namespace gvo::tools {

namespace {

using gnss_stats_internal::kNaN;
using gnss_stats_internal::SysKey;

std::string Histogram(const std::string& title, const std::string& xlabel, const std::vector<double>& values, double lo,
                      double hi, double width) {
  return plot::RenderHistogramPng(title, xlabel, values, lo, hi, width);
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
