// A statistic of a real log or image folder set beside the same statistic of simulated runs,
// with a verdict at a relative tolerance: the rows that `gvo gnss-compare` and
// `gvo image-compare` share (their statistics, their tables and their JSON).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gvo::tools {

struct CompareRow {
  std::string name;          // e.g. "phase present"
  std::string unit;          // e.g. "%", "mm", "" (the values are scaled to it)
  double real = 0.0;         // NaN if the real side lacks it
  std::vector<double> sims;  // the runs that have it
  std::vector<double> per_run;  // every run in order, NaN where it lacks it
  double sim_mean = 0.0, sim_min = 0.0, sim_max = 0.0;  // NaN without runs
  double rel_diff = 0.0;     // (sim_mean - real) / |real|; NaN when real is 0 or missing
  bool compared = false;     // both sides have it and real != 0
  bool within = false;       // compared and |rel_diff| <= tolerance
};

// The number at a dotted path of object keys and array indices ("dd.residual_m.rms",
// "cn0_change.0.rms_db"); NaN if a step is missing or the leaf is not a number.
double JsonNumberAt(const nlohmann::json& j, std::string path);

// The row of a statistic from its real value and its value in each run (NaN where a run lacks
// it): the runs' mean, least and largest, the relative difference and the verdict (inclusive
// of the tolerance).
CompareRow MakeCompareRow(const std::string& name, const std::string& unit, double real,
                          const std::vector<double>& per_run, double tolerance);

// "**W of C statistics within +-T %.** Outside: ...", then the table of the rows.
std::string CompareRowsMarkdown(const std::vector<CompareRow>& rows, double tolerance);
// The rows as a JSON array (each run's value, null where it lacks it).
nlohmann::json CompareRowsJson(const std::vector<CompareRow>& rows);

// Three significant digits below 1000, whole numbers above (no exponents), or the printf
// format f; "n/a" for a NaN; no "-0".
std::string FormatCompareNumber(double x, const char* f = nullptr);

}  // namespace gvo::tools
