// gvo gnss-compare: the statistics of simulated logs against a real log's, side by side.
//
// The inputs are stats.json files written by `gvo gnss-stats` (tools/gnss_quality/gnss_stats.h): one of a
// real log, and one or more of simulated runs of a receiver profile (several seeds of one
// scenario, say). For one constellation, every statistic that both sides have is listed with
// the real value, the simulated runs' mean, least and largest, the relative difference of the
// mean and whether it is within a tolerance (30 % by default, issue 8's test of a profile). The
// DD bins (settled DDs by motion, by arc age, by the weakest C/N0, by the half-cycle bit)
// follow, with the runs pooled by their counts. This is how a user checks a profile against a
// log of their own receiver, or a new emulator model against the logs it was calibrated on.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/eval/side_by_side.h"

namespace gvo::tools {

struct CompareBin {
  std::string table;         // e.g. "settled DDs by motion"
  std::string bin;           // e.g. "standing", "2 epochs", "25-30 dB-Hz"
  double real_count = 0.0, real_share = 0.0, real_median_m = 0.0;
  double sim_count = 0.0, sim_share = 0.0;  // pooled by count; NaN if empty
  double sim_median_m = 0.0;                 // the runs' medians averaged by their counts (not a median)
};

struct GnssCompare {
  std::string system;        // "G", "E" or "C"
  double tolerance = 0.3;
  std::vector<CompareRow> rows;
  std::vector<CompareBin> bins;
  size_t compared = 0, within = 0;
};

// Throws InputError (naming `what`, e.g. a file) if a document is not a gnss-stats stats.json
// or lacks the system; runs without the system are an error too.
GnssCompare CompareGnssStats(const nlohmann::json& real, const std::vector<nlohmann::json>& sims,
                             const std::string& system, double tolerance, const std::string& real_what = "real",
                             const std::vector<std::string>& sim_what = {});

std::string GnssCompareMarkdown(const GnssCompare& c, const std::string& real_name,
                                const std::vector<std::string>& sim_names);
std::string GnssCompareJson(const GnssCompare& c, const std::string& real_name,
                            const std::vector<std::string>& sim_names);

extern const char* const kGnssCompareUsage;

}  // namespace gvo::tools
