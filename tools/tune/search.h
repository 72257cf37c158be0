// The searches, each limited to `budget` distinct candidates:
//   grid        the full factorial: each grid list as given; each range at n levels (lo..hi,
//               log-spaced with log), n the largest with the product <= budget
//   random      the base point, then uniform (log-uniform) draws from the ranges and the lists
//   coordinate  compass search (Kolda, Lewis and Torczon, SIAM Review 45(3), 2003): from the
//               base point, all 2d coordinate steps at once; move to the best if it improves,
//               else halve the steps (a list parameter steps one entry)
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tools/tune/evaluators.h"

namespace gvo::tools {

struct TuneEvaluation {
  std::string search;  // which search asked for it ("grid", ..., "base", "sensitivity")
  int index = 0;       // within that search
  TunePoint point;
  TuneFigures figures;
  std::string error;
};
struct SearchResult {
  std::string method;
  std::vector<TuneEvaluation> trace;  // in evaluation order
  size_t best = 0;                    // index into trace
};
// Runs one search. score() is called with batches of points and returns
// their figures.
using PointScorer = std::function<std::vector<TuneFigures>(const std::vector<TunePoint>&)>;
SearchResult RunSearch(const TuneSpace& space, const std::string& method, const PointScorer& score);

// The memo key of a point (its values joined by a unit separator).
std::string PointKey(const TunePoint& p);

}  // namespace gvo::tools
