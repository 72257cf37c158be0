#include "tools/tune/search.h"

#include <algorithm>
#include <cctype>
#include <random>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "tools/io/csv.h"
#include "tools/dataset/dataset.h"
#include "tools/pipeline/estimate_vo.h"
#include "tools/eval/plot.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

std::string PointKey(const TunePoint& p) {
  std::string k;
  for (const auto& v : p) k += v + "\x1f";
  return k;
}

namespace {

// A search's view of the scorer: distinct points only, at most `budget` of them.
class BudgetedScorer {
 public:
  BudgetedScorer(const std::string& method, int budget, const PointScorer& score, SearchResult* out)
      : method_(method), budget_(budget), score_(score), out_(out) {}
  int left() const { return budget_ - static_cast<int>(out_->trace.size()); }
  bool Known(const TunePoint& p) const { return seen_.count(PointKey(p)) > 0; }
  double Objective(const TunePoint& p) const {
    auto it = seen_.find(PointKey(p));
    return it == seen_.end() ? kInf : out_->trace[it->second].figures.objective;
  }
  // Scores the new points among `pts` (as many as the budget allows).
  void Score(const std::vector<TunePoint>& pts) {
    std::vector<TunePoint> fresh;
    std::set<std::string> batch;
    for (const auto& p : pts)
      if (!Known(p) && batch.insert(PointKey(p)).second && static_cast<int>(fresh.size()) < left()) fresh.push_back(p);
    if (fresh.empty()) return;
    const std::vector<TuneFigures> figs = score_(fresh);
    for (size_t i = 0; i < fresh.size(); ++i) {
      TuneEvaluation e;
      e.search = method_;
      e.index = static_cast<int>(out_->trace.size());
      e.point = fresh[i];
      e.figures = figs[i];
      seen_[PointKey(fresh[i])] = out_->trace.size();
      out_->trace.push_back(e);
      if (figs[i].objective < out_->trace[out_->best].figures.objective) out_->best = out_->trace.size() - 1;
    }
  }

 private:
  std::string method_;
  int budget_;
  const PointScorer& score_;
  SearchResult* out_;
  std::map<std::string, size_t> seen_;
};

// Uniform in [0, 1) from 53 bits (the same on every platform).
double Uniform(std::mt19937_64* g) { return static_cast<double>((*g)() >> 11) * 0x1.0p-53; }

}  // namespace

SearchResult RunSearch(const TuneSpace& space, const std::string& method, const PointScorer& score) {
  SearchResult r;
  r.method = method;
  BudgetedScorer bs(method, space.search.budget, score, &r);
  const auto& P = space.parameters;
  const size_t d = P.size();
  if (method == "grid") {
    double lists = 1.0;
    size_t ranges = 0;
    for (const auto& p : P) {
      if (p.is_range()) ++ranges;
      else lists *= static_cast<double>(p.grid.size());
    }
    int levels = 1;
    if (ranges > 0)
      while (std::pow(levels + 1, static_cast<double>(ranges)) * lists <= space.search.budget + 1e-9) ++levels;
    std::vector<std::vector<std::string>> axes;
    for (const auto& p : P) {
      if (!p.is_range()) {
        axes.push_back(p.grid);
        continue;
      }
      std::vector<std::string> ax;
      for (int i = 0; i < levels; ++i) {
        const std::string v = FormatNumber(RangeValue(p, levels == 1 ? 0.5 : i / (levels - 1.0)), p.integer);
        if (std::find(ax.begin(), ax.end(), v) == ax.end()) ax.push_back(v);
      }
      axes.push_back(ax);
    }
    std::vector<TunePoint> all;
    std::vector<size_t> idx(d, 0);
    while (true) {
      TunePoint pt;
      for (size_t i = 0; i < d; ++i) pt.push_back(axes[i][idx[i]]);
      all.push_back(pt);
      size_t i = 0;
      while (i < d && ++idx[i] == axes[i].size()) idx[i++] = 0;
      if (i == d) break;
    }
    bs.Score(all);
  } else if (method == "random") {
    std::mt19937_64 gen(space.search.seed);
    bs.Score({BasePoint(space)});
    for (int guard = 0; bs.left() > 0 && guard < 100 * space.search.budget; ++guard) {
      std::vector<TunePoint> batch;
      for (int k = 0; k < bs.left(); ++k) {
        TunePoint pt;
        for (const auto& p : P) {
          const double u = Uniform(&gen);
          pt.push_back(p.is_range() ? FormatNumber(RangeValue(p, u), p.integer)
                                    : p.grid[std::min(p.grid.size() - 1, static_cast<size_t>(u * p.grid.size()))]);
        }
        batch.push_back(pt);
      }
      bs.Score(batch);
    }
  } else if (method == "coordinate") {
    // state: z in [0, 1] for a range, the list index for a grid
    TunePoint cur = BasePoint(space);
    std::vector<double> z(d, 0.0), step(d, 0.25);
    for (size_t i = 0; i < d; ++i) {
      if (P[i].is_range()) {
        double x = 0.0;
        ParseFinite(cur[i], &x);
        z[i] = RangeCoordinate(P[i], x);
      } else {
        z[i] = static_cast<double>(std::find(P[i].grid.begin(), P[i].grid.end(), cur[i]) - P[i].grid.begin());
      }
    }
    auto point_of = [&](const std::vector<double>& zz) {
      TunePoint pt;
      for (size_t i = 0; i < d; ++i)
        pt.push_back(P[i].is_range() ? FormatNumber(RangeValue(P[i], zz[i]), P[i].integer)
                                     : P[i].grid[static_cast<size_t>(zz[i])]);
      return pt;
    };
    cur = point_of(z);
    bs.Score({cur});
    constexpr double kMinStep = 1.0 / 128.0;
    while (bs.left() > 0) {
      std::vector<std::vector<double>> nz;
      for (size_t i = 0; i < d; ++i)
        for (double sgn : {+1.0, -1.0}) {
          std::vector<double> t = z;
          if (P[i].is_range()) {
            t[i] = std::clamp(z[i] + sgn * step[i], 0.0, 1.0);
          } else {
            t[i] = z[i] + sgn;
            if (t[i] < 0 || t[i] >= static_cast<double>(P[i].grid.size())) continue;
          }
          if (point_of(t) != cur) nz.push_back(t);
        }
      std::vector<TunePoint> pts;
      for (const auto& t : nz) pts.push_back(point_of(t));
      bs.Score(pts);
      const double f0 = bs.Objective(cur);
      double best = f0;
      int pick = -1;
      for (size_t j = 0; j < pts.size(); ++j)
        if (bs.Objective(pts[j]) < best) best = bs.Objective(pts[j]), pick = static_cast<int>(j);
      if (pick >= 0) {
        z = nz[static_cast<size_t>(pick)];
        cur = pts[static_cast<size_t>(pick)];
        continue;
      }
      bool any = false;
      for (size_t i = 0; i < d; ++i)
        if (P[i].is_range() && step[i] > kMinStep) step[i] *= 0.5, any = true;
      if (!any) break;  // converged: every step at its smallest and no neighbour better
    }
  } else {
    throw InputError("search: '" + method + "' is not one of: grid, random, coordinate");
  }
  return r;
}

// ---------------------------------------------------------------------------
// The command.

}  // namespace gvo::tools
