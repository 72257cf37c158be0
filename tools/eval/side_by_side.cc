#include "tools/eval/side_by_side.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace gvo::tools {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json Num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

double JsonNumberAt(const nlohmann::json& j, std::string path) {
  std::replace(path.begin(), path.end(), '.', '/');
  const nlohmann::json::json_pointer ptr("/" + path);
  if (!j.contains(ptr)) return kNaN;
  const nlohmann::json& x = j.at(ptr);
  return x.is_number() ? x.get<double>() : kNaN;
}

CompareRow MakeCompareRow(const std::string& name, const std::string& unit, double real,
                          const std::vector<double>& per_run, double tolerance) {
  CompareRow r;
  r.name = name;
  r.unit = unit;
  r.real = real;
  r.per_run = per_run;
  for (double v : per_run)
    if (std::isfinite(v)) r.sims.push_back(v);
  r.sim_mean = r.sim_min = r.sim_max = kNaN;
  if (!r.sims.empty()) {
    double sum = 0.0;
    for (double v : r.sims) sum += v;
    r.sim_mean = sum / static_cast<double>(r.sims.size());
    r.sim_min = *std::min_element(r.sims.begin(), r.sims.end());
    r.sim_max = *std::max_element(r.sims.begin(), r.sims.end());
  }
  r.compared = std::isfinite(r.real) && r.real != 0.0 && std::isfinite(r.sim_mean);
  r.rel_diff = r.compared ? (r.sim_mean - r.real) / std::fabs(r.real) : kNaN;
  // the tolerance is inclusive, with a little room for the rounding of the inputs
  r.within = r.compared && std::fabs(r.rel_diff) <= tolerance + 1e-12;
  return r;
}

std::string FormatCompareNumber(double x, const char* f) {
  if (!std::isfinite(x)) return "n/a";
  char b[64];
  if (f)
    std::snprintf(b, sizeof(b), f, x);
  else
    std::snprintf(b, sizeof(b), std::fabs(x) >= 1000.0 ? "%.0f" : "%.3g", x);
  std::string r = b;
  if (r.size() > 1 && r[0] == '-' && r.find_first_not_of("-+0.") == std::string::npos) r.erase(0, 1);
  if (r.size() > 2 && r[0] == '+' && r.find_first_not_of("-+0.") == std::string::npos) r.erase(0, 1);
  return r;
}

std::string CompareRowsMarkdown(const std::vector<CompareRow>& rows, double tolerance) {
  const auto Fmt = [](double x, const char* f = nullptr) { return FormatCompareNumber(x, f); };
  std::ostringstream md;
  const std::string tol = Fmt(100.0 * tolerance, "%.0f");
  size_t compared = 0, within = 0, off = 0;
  for (const auto& r : rows) compared += r.compared, within += r.within, off += r.compared && !r.within;
  md << "**" << within << " of " << compared << " statistics within +-" << tol << " %.**";
  if (off) {
    md << " Outside:";
    bool first = true;
    for (const auto& r : rows)
      if (r.compared && !r.within) {
        md << (first ? " " : "; ") << r.name << " (" << Fmt(100.0 * r.rel_diff, "%+.0f") << " %)";
        first = false;
      }
    md << ".";
  }
  md << "\n\n| statistic | unit | real | simulated | difference | within +-" << tol << " % |\n";
  md << "|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    md << "| " << r.name << " | " << r.unit << " | " << Fmt(r.real) << " | " << Fmt(r.sim_mean);
    if (r.sims.size() > 1) md << " (" << Fmt(r.sim_min) << "-" << Fmt(r.sim_max) << ")";
    md << " | " << (r.compared ? Fmt(100.0 * r.rel_diff, "%+.0f") + " %" : "n/a") << " | "
       << (r.compared ? (r.within ? "yes" : "**no**") : "n/a") << " |\n";
  }
  return md.str();
}

nlohmann::json CompareRowsJson(const std::vector<CompareRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json sims = nlohmann::json::array();
    for (double v : r.per_run) sims.push_back(Num(v));  // one per run, null where it lacks it
    out.push_back({{"name", r.name},
                   {"unit", r.unit},
                   {"real", Num(r.real)},
                   {"sims", sims},
                   {"sim_mean", Num(r.sim_mean)},
                   {"sim_min", Num(r.sim_min)},
                   {"sim_max", Num(r.sim_max)},
                   {"rel_diff", Num(r.rel_diff)},
                   {"compared", r.compared},
                   {"within", r.within}});
  }
  return out;
}

}  // namespace gvo::tools
