// `gvo tune`: a search over estimator parameters, scored by the segment drift
// on simulated scenarios, with held-out seeds for cross-validation.
//
// The sweep file (SPACE.yaml, docs/tune.md) names
//   scenarios      scenario files or folders (relative to the sweep file)
//   train_seeds    the seeds the search scores candidates on
//   heldout_seeds  seeds it never sees, scored only for the report
//   method         the estimator (spp, doppler, tdcp, tdcp_batch; vo, tdcp+vo, tdcp+vo_tight on the
//                  scenario's rendered stereo images)
//   estimator      or, in its place, the label of an own estimator of every scenario
//                  (docs/own_estimator.md): its parameters are keys external.<label>.KEY, scored
//                  as `gvo job`s (a local pool unless --runner says otherwise)
//   base_params    an optional params file the candidates override (default: the in-code defaults)
//   objective      mean drift over length_m segments in % of L, plus worst_weight times the worst one
//   search         methods (grid, random, coordinate), budget (evaluations), seed, threads
//   parameters     dotted params keys (tdcp.robust_k, tdcp.qc[0], vo.frontend.max_features, ...; `keys:` ties several to
//                  one value) with `grid: [..]` or `range: [lo, hi]` (+ `log: true`, `integer: true`)
//
// Each (scenario, seed) is simulated once into a cache folder (a DATASET; camera off, or for
// the stereo methods the scenario's camera with the PNGs on disk). A
// candidate is a set of key = value overrides of the base params; its params are built by
// writing those overrides into the base params YAML and parsing the result with the params
// parser of `gvo estimate` (tools/pipeline/estimate.h), so an unknown key or a value out of range is an
// error. Candidates are scored by an Evaluator: a function from a list of candidates and a list
// of datasets to their per-dataset segment drifts (ScoreInProcess: estimate + evaluate in this
// process, one thread per core; another evaluator may route the same work through a job runner).
//
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sensors/common/validation.h"
#include "tools/config/method.h"
#include "tools/pipeline/estimate.h"

namespace gvo::tools {

// The objective of a failed candidate, and the start of every search for a minimum.
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// One searched dimension: one value given to one or more params keys.
struct TuneParameter {
  std::string name;               // for plots and tables (the key by default)
  std::vector<std::string> keys;  // dotted params keys, "section.key" or "section.key[i]"
  std::vector<std::string> grid;  // the listed values (YAML scalars), or empty for a range
  double lo = 0.0, hi = 0.0;      // the range
  bool log = false;               // range sampled in log space (lo > 0)
  bool integer = false;           // range values rounded to whole numbers
  std::string where;              // "FILE:LINE" for messages
  bool is_range() const { return grid.empty(); }
};

struct TuneObjective {
  double length_m = 50.0;     // segment length L
  double worst_weight = 0.0;  // objective = mean % + worst_weight * max %
  void Check(Checker c) const;  // the ranges, each key by name
  bool IsValid(std::string* why) const;
};

struct TuneSearch {
  std::vector<std::string> methods = {"coordinate"};  // the first one's best is written
  int budget = 30;          // distinct candidates per search
  uint64_t seed = 1;        // random search
  int threads = 0;          // 0: one per core
  int sensitivity_points = 7;  // per range parameter; 0: no sensitivity curves
  void Check(Checker c) const;  // the ranges, each key by name
  bool IsValid(std::string* why) const;
};

struct TuneSpace {
  std::string file;
  std::vector<std::string> scenario_files;  // resolved, in order
  std::vector<uint64_t> train_seeds, heldout_seeds;
  Method method = Method::kTdcp;
  std::string estimator;         // an own estimator's label (method kExternal), or empty
  std::string base_params_file;  // resolved, or empty
  std::string base_params_yaml;  // its text (or "")
  TuneObjective objective;
  TuneSearch search;
  std::vector<TuneParameter> parameters;
};

// Reads and checks a sweep file: every key known, every value of the
// parameters accepted by the params parser. Throws InputError naming
// FILE:LINE, the key and what was expected.
TuneSpace ParseTuneSpace(const std::string& text, const std::string& file, const std::string& base_dir);
TuneSpace LoadTuneSpace(const std::string& path);

// A candidate: one value per parameter (in TuneSpace::parameters order), as YAML scalars.
using TunePoint = std::vector<std::string>;

// The params YAML of a candidate: the base params with the point's overrides.
std::string CandidateParamsYaml(const TuneSpace& space, const TunePoint& point);
// Builds the params through the params parser. Throws InputError.
EstimatorParams CandidateParams(const TuneSpace& space, const TunePoint& point);
// The base params' own values of the parameters (the first key of each).
TunePoint BasePoint(const TuneSpace& space);

// A number as the candidates' YAML and the reports write it: rounded to a whole number when
// `integer`, else %.5g.
std::string FormatNumber(double x, bool integer);
// The range parameter's value at z in [0, 1] (log-spaced with p.log, rounded with p.integer,
// clamped to the range), and the coordinate of a value (its inverse).
double RangeValue(const TuneParameter& p, double z);
double RangeCoordinate(const TuneParameter& p, double x);

}  // namespace gvo::tools
