#include "tools/config/method.h"
#include "tools/tune/space.h"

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
#include "tools/pipeline/external.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

std::string Where(const std::string& file, const YAML::Node& n) {
  return file + ":" + std::to_string(n.Mark().line + 1);
}

// "section.key", "section.sub.key" (vo.frontend.max_features) or "section.key[i]"
struct KeyPath {
  std::vector<std::string> sections;  // the maps, outermost first
  std::string key;
  int index = -1;
};
bool IsIdentifier(const std::string& w) {
  return !w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
}
bool SplitKey(const std::string& dotted, KeyPath* k) {
  std::vector<std::string> parts;
  size_t from = 0;
  while (true) {
    const size_t dot = dotted.find('.', from);
    parts.push_back(dotted.substr(from, dot == std::string::npos ? std::string::npos : dot - from));
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  if (parts.size() < 2 || parts.size() > 4) return false;
  std::string rest = parts.back();
  parts.pop_back();
  for (const auto& p : parts)
    if (!IsIdentifier(p)) return false;
  k->sections = parts;
  k->index = -1;
  const size_t br = rest.find('[');
  if (br != std::string::npos) {
    if (rest.back() != ']' || br == 0 || br + 2 >= rest.size()) return false;
    const std::string idx = rest.substr(br + 1, rest.size() - br - 2);
    if (idx.size() > 3 || idx.find_first_not_of("0123456789") != std::string::npos) return false;
    k->index = std::stoi(idx);
    rest = rest.substr(0, br);
  }
  if (!IsIdentifier(rest)) return false;
  k->key = rest;
  return true;
}
std::string KeyName(const KeyPath& k) {
  std::string s;
  for (const auto& p : k.sections) s += p + ".";
  return s + k.key;
}

YAML::Node LoadBase(const TuneSpace& space) {
  YAML::Node base = space.base_params_yaml.empty() ? YAML::Node(YAML::NodeType::Map)
                                                   : ParseYaml(space.base_params_yaml, space.base_params_file);
  if (!base.IsMap()) base = YAML::Node(YAML::NodeType::Map);
  return base;
}

// Every parameter of the params file as JSON: the systems, spp and tdcp sections of
// solution.json (ParamsJson) and the vo section (VoParamsJson).
nlohmann::ordered_json AllParamsJson(const EstimatorParams& base) {
  nlohmann::ordered_json j = ParamsJson(base);
  j["vo"] = VoParamsJson(base.vo);
  return j;
}

// The base params' value of a key, as JSON (null when the key is not listed).
nlohmann::ordered_json BaseValueJson(const EstimatorParams& base, const KeyPath& k) {
  const nlohmann::ordered_json all = AllParamsJson(base);
  const nlohmann::ordered_json* j = &all;
  for (const auto& sec : k.sections) {
    if (!j->is_object() || !j->contains(sec)) return nullptr;
    j = &(*j)[sec];
  }
  if (!j->is_object() || !j->contains(k.key)) return nullptr;
  const auto& v = (*j)[k.key];
  if (k.index >= 0) {
    if (!v.is_array() || k.index >= static_cast<int>(v.size())) return nullptr;
    return v[static_cast<size_t>(k.index)];
  }
  return v;
}

// Writes one override into the params YAML tree.
void SetKey(YAML::Node* root, const EstimatorParams& base, const KeyPath& k, const std::string& value) {
  // Node::reset rebinds a handle; operator= would overwrite the node it refers to
  YAML::Node sec;
  sec.reset(*root);
  for (const auto& name : k.sections) {
    if (!sec[name].IsMap()) sec[name] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next;
    next.reset(sec[name]);
    sec.reset(next);
  }
  if (k.index < 0) {
    sec[k.key] = value;
    return;
  }
  YAML::Node vec = sec[k.key];
  if (!vec.IsSequence()) {
    KeyPath whole = k;
    whole.index = -1;
    const nlohmann::ordered_json v = BaseValueJson(base, whole);
    YAML::Node fresh(YAML::NodeType::Sequence);
    if (v.is_array())
      for (const auto& x : v) fresh.push_back(x.dump());
    sec[k.key] = fresh;
    vec.reset(sec[k.key]);
  }
  if (k.index >= static_cast<int>(vec.size()))
    throw InputError(KeyName(k) + "[" + std::to_string(k.index) + "]: the list has " + std::to_string(vec.size()) +
                     " entries");
  vec[k.index] = value;
}

std::string EmitYaml(const YAML::Node& n) {
  YAML::Emitter out;
  out << n;
  std::string s = out.c_str();
  if (s == "{}" || s.empty()) return "{}\n";
  return s + "\n";
}

std::string OverridesYaml(const TuneSpace& space, const EstimatorParams& base, const TunePoint& point) {
  YAML::Node root = LoadBase(space);
  for (size_t i = 0; i < space.parameters.size() && i < point.size(); ++i)
    for (const auto& key : space.parameters[i].keys) {
      KeyPath k;
      SplitKey(key, &k);
      SetKey(&root, base, k, point[i]);
    }
  return EmitYaml(root);
}

EstimatorParams BaseParams(const TuneSpace& space) {
  return space.base_params_yaml.empty() ? EstimatorParams{}
                                        : ParseEstimatorParams(space.base_params_yaml, space.base_params_file);
}

std::vector<uint64_t> ReadSeeds(StrictMap* m, const std::string& key) {
  std::vector<uint64_t> out;
  YAML::Node n = m->Node(key);
  if (!n) return out;
  if (!n.IsSequence()) throw InputError(m->Error(key, "expected a list of seeds (whole numbers >= 0)"));
  for (const auto& e : n) {
    const std::string s = e.IsScalar() ? e.Scalar() : "";
    if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(m->ErrorAt(e, m->Path(key), "expected a seed (a whole number >= 0), got '" + s + "'"));
    const uint64_t v = std::stoull(s);
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw InputError(m->ErrorAt(e, m->Path(key), "seed " + s + " is listed twice"));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> ReadWords(StrictMap* m, const std::string& key, const std::string& what) {
  std::vector<std::string> out;
  YAML::Node n = m->Node(key);
  if (!n) return out;
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) throw InputError(m->Error(key, "expected " + what + " or a list of them"));
  for (const auto& e : n) {
    if (!e.IsScalar() || e.Scalar().empty())
      throw InputError(m->ErrorAt(e, m->Path(key), "expected " + what));
    out.push_back(e.Scalar());
  }
  return out;
}

}  // namespace

std::string FormatNumber(double x, bool integer) {
  char buf[64];
  if (integer) std::snprintf(buf, sizeof(buf), "%lld", static_cast<long long>(std::llround(x)));
  else std::snprintf(buf, sizeof(buf), "%.5g", x);
  return buf;
}

// The value at z in [0, 1] of a range parameter.
double RangeValue(const TuneParameter& p, double z) {
  z = std::clamp(z, 0.0, 1.0);
  double x = p.log ? std::exp(std::log(p.lo) + z * (std::log(p.hi) - std::log(p.lo))) : p.lo + z * (p.hi - p.lo);
  if (p.integer) x = std::round(x);
  return std::clamp(x, p.lo, p.hi);
}

double RangeCoordinate(const TuneParameter& p, double x) {
  x = std::clamp(x, p.lo, p.hi);
  return p.log ? (std::log(x) - std::log(p.lo)) / (std::log(p.hi) - std::log(p.lo)) : (x - p.lo) / (p.hi - p.lo);
}

void TuneObjective::Check(Checker c) const {
  c.Range("length_m", length_m, "[1, 1e5]");
  c.Range("worst_weight", worst_weight, "[0, 100]");
}

bool TuneObjective::IsValid(std::string* why) const { return IsValidBy(*this, "objective", why); }

void TuneSearch::Check(Checker c) const {
  c.Require("methods", !methods.empty(), "expected at least one search");
  std::set<std::string> seen;
  for (const auto& m : methods) {
    c.Require("methods", m == "grid" || m == "random" || m == "coordinate",
              "'" + m + "' is not one of: grid, random, coordinate");
    c.Require("methods", seen.insert(m).second, "'" + m + "' is listed twice");
  }
  c.Range("budget", budget, "[1, 100000]");
  c.Range("threads", threads, "[0, 256]");
  c.Range("sensitivity_points", sensitivity_points, "[0, 100]");
  c.Require("sensitivity_points", sensitivity_points != 1, "expected 0 (no sensitivity curves) or 2..100 levels, got 1");
}

bool TuneSearch::IsValid(std::string* why) const { return IsValidBy(*this, "search", why); }

namespace {

// A path of the sweep file, relative to its folder.
std::string Resolve(const std::string& base_dir, const std::string& p) {
  return fs::path(p).is_absolute() ? p : (fs::path(base_dir) / p).lexically_normal().string();
}

// scenarios: files or folders, resolved against the sweep file's folder.
void ReadScenarioList(StrictMap& root, const std::string& file, const std::string& base_dir, TuneSpace* sp) {
  YAML::Node n = root.Node("scenarios");
  if (!n) throw InputError(file + ": scenarios: expected a list of scenario files or folders (the key is missing)");
  std::vector<YAML::Node> entries;
  if (n.IsScalar()) entries.push_back(n);
  else if (n.IsSequence()) for (const auto& e : n) entries.push_back(e);
  else throw InputError(root.Error("scenarios", "expected a list of scenario files or folders"));
  if (entries.empty()) throw InputError(root.Error("scenarios", "expected at least one scenario file or folder"));
  for (const auto& e : entries) {
    if (!e.IsScalar() || e.Scalar().empty())
      throw InputError(root.ErrorAt(e, "scenarios", "expected a scenario file or folder name"));
    const std::string p = Resolve(base_dir, e.Scalar());
    std::error_code ec;
    if (!fs::exists(p, ec))
      throw InputError(root.ErrorAt(e, "scenarios", "'" + e.Scalar() + "': no such scenario file or folder"));
    try {
      for (const auto& f : ScenarioFiles(p)) sp->scenario_files.push_back(f);
    } catch (const InputError& err) {
      throw InputError(root.ErrorAt(e, "scenarios", err.what()));
    }
  }
}

// search: the searches, the budget, the random seed, threads and the sensitivity levels.
void ReadSearch(StrictMap& root, TuneSpace* sp) {
  StrictMap s = root.Map("search");
  if (s.Has("methods")) sp->search.methods = ReadWords(&s, "methods", "a search (grid, random or coordinate)");
  s.Read("budget", &sp->search.budget);
  s.Read("seed", &sp->search.seed);
  s.Read("threads", &sp->search.threads);
  s.Read("sensitivity_points", &sp->search.sensitivity_points);
  s.Finish();
  Checker check;
  sp->search.Check(check);
  if (!check.ok()) s.Throw(check.first());
}

// One entry of parameters: its keys, name, grid or range; every value it can take must pass
// the params parser. names and keys collect those of the entries before it.
TuneParameter ReadParameter(const YAML::Node& pn, const std::string& file, const std::string& path, const TuneSpace& sp,
                            const EstimatorParams& base, std::set<std::string>* names, std::set<std::string>* keys) {
  StrictMap m(pn, file, path);
  TuneParameter p;
  p.where = Where(file, pn);
  std::string key;
  m.Read("key", &key);
  std::vector<std::string> many = ReadWords(&m, "keys", "a dotted params key such as tdcp.robust_k");
  if (key.empty() == many.empty())
    throw InputError(p.where + ": " + path + ": expected exactly one of key (one params key) or keys (a list)");
  p.keys = key.empty() ? many : std::vector<std::string>{key};
  for (const auto& k : p.keys) {
    KeyPath kp;
    if (!SplitKey(k, &kp))
      throw InputError(p.where + ": " + path + ": '" + k +
                       "' is not a dotted params key; expected section.key or section.key[i], e.g. tdcp.robust_k, "
                       "tdcp.qc[0], vo.frontend.max_features");
    if (!keys->insert(k).second)
      throw InputError(p.where + ": " + path + ": key '" + k + "' is searched by another parameter too");
  }
  p.name = p.keys.front();
  m.Read("name", &p.name);
  if (!names->insert(p.name).second)
    throw InputError(p.where + ": " + path + ".name: '" + p.name + "' names another parameter too");
  const bool has_grid = m.Has("grid"), has_range = m.Has("range");
  if (has_grid == has_range)
    throw InputError(p.where + ": " + path + ": expected exactly one of grid: [values] or range: [lo, hi]");
  if (has_grid) {
    YAML::Node g = m.Node("grid");
    if (!g.IsSequence() || g.size() == 0)
      throw InputError(m.Error("grid", "expected a non-empty list of values, e.g. [1, 2, 4]"));
    for (const auto& e : g) {
      if (!e.IsScalar() || e.Scalar().empty())
        throw InputError(m.ErrorAt(e, m.Path("grid"), "expected a value (a number or a word)"));
      if (std::find(p.grid.begin(), p.grid.end(), e.Scalar()) != p.grid.end())
        throw InputError(m.ErrorAt(e, m.Path("grid"), "value '" + e.Scalar() + "' is listed twice"));
      p.grid.push_back(e.Scalar());
    }
  } else {
    std::vector<double> r;
    m.ReadVector("range", &r, 2, -1e9, 1e9);
    p.lo = r[0];
    p.hi = r[1];
    if (!(p.lo < p.hi)) throw InputError(m.Error("range", "expected [lo, hi] with lo < hi"));
  }
  m.Read("log", &p.log);
  m.Read("integer", &p.integer);
  if (has_grid && (p.log || p.integer))
    throw InputError(m.Error(p.log ? "log" : "integer", "applies to a range, not to a grid"));
  if (p.log && !(p.lo > 0.0)) throw InputError(m.Error("log", "a log range needs lo > 0"));
  if (p.integer && (std::round(p.lo) != p.lo || std::round(p.hi) != p.hi))
    throw InputError(m.Error("integer", "an integer range needs whole-number ends"));
  m.Finish();
  // every value the search may give must pass the params parser
  std::vector<std::string> values = p.grid;
  if (p.is_range()) values = {FormatNumber(p.lo, p.integer), FormatNumber(p.hi, p.integer)};
  TuneSpace one = sp;
  one.parameters = {p};
  for (const auto& v : values) {
    try {
      ParseEstimatorParams(OverridesYaml(one, base, {v}), "params");
    } catch (const InputError& err) {
      throw InputError(p.where + ": " + path + ": value " + v + " for " + p.keys.front() +
                       " is rejected by the params parser: " + err.what());
    }
  }
  for (const auto& k : p.keys) {
    KeyPath kp;
    SplitKey(k, &kp);
    if (kp.index >= 0 && BaseValueJson(base, kp).is_null())
      throw InputError(p.where + ": " + path + ": '" + k + "': an indexed key needs a list parameter such as tdcp.qc");
  }
  return p;
}

}  // namespace

TuneSpace ParseTuneSpace(const std::string& text, const std::string& file, const std::string& base_dir) {
  TuneSpace sp;
  sp.file = file;
  StrictMap root(ParseYaml(text, file), file, "");
  ReadScenarioList(root, file, base_dir, &sp);
  sp.train_seeds = ReadSeeds(&root, "train_seeds");
  if (sp.train_seeds.empty())
    throw InputError(file + ": train_seeds: expected a list of at least one seed (the seeds the search scores on)");
  sp.heldout_seeds = ReadSeeds(&root, "heldout_seeds");
  for (uint64_t s : sp.heldout_seeds)
    if (std::find(sp.train_seeds.begin(), sp.train_seeds.end(), s) != sp.train_seeds.end())
      throw InputError(root.Error("heldout_seeds", "seed " + std::to_string(s) +
                                                        " is also a train seed; held-out seeds must be unseen"));
  if (root.Has("estimator")) {
    if (root.Has("method"))
      throw InputError(root.Error("estimator", "give method (ours) or estimator (your own), not both"));
    root.Read("estimator", &sp.estimator);
    sp.method = Method::kExternal;
    for (const auto& f : sp.scenario_files) {
      bool found = false;
      for (const auto& e : LoadScenario(f).estimators) found = found || (e.method == Method::kExternal && e.label == sp.estimator);
      if (!found)
        throw InputError(root.Error("estimator", "the scenario " + f + " has no own estimator labelled '" + sp.estimator +
                                                     "'; expected an estimators entry with that label and a command"));
    }
  }
  root.ReadEnum("method", &sp.method, MethodNames());
  if (NeedsStereo(sp.method))
    // the stereo methods score on rendered images: the scenario's camera, as `gvo run` renders it
    for (const auto& f : sp.scenario_files)
      if (!LoadScenario(f).camera.enabled)
        throw InputError(root.Error("method", "method " + MethodName(sp.method) + " needs stereo images, but the scenario " + f +
                                                  " has no camera; expected camera: {enabled: true} in it"));
  {
    std::string base;
    root.Read("base_params", &base);
    if (!base.empty()) {
      sp.base_params_file = Resolve(base_dir, base);
      sp.base_params_yaml = ReadFileOrThrow(sp.base_params_file);
      ParseEstimatorParams(sp.base_params_yaml, sp.base_params_file);  // its own errors, with its lines
    }
  }
  {
    StrictMap o = root.Map("objective");
    o.Read("length_m", &sp.objective.length_m);
    o.Read("worst_weight", &sp.objective.worst_weight);
    o.Finish();
    Checker check;
    sp.objective.Check(check);
    if (!check.ok()) o.Throw(check.first());
  }
  ReadSearch(root, &sp);
  const EstimatorParams base = BaseParams(sp);
  {
    YAML::Node list = root.Node("parameters");
    if (!list || !list.IsSequence() || list.size() == 0)
      throw InputError(list ? root.Error("parameters", "expected a list of parameters ({key, grid} or {key, range})")
                            : file + ": parameters: expected a list of parameters (the key is missing)");
    std::set<std::string> names, keys;
    int i = 0;
    for (const auto& pn : list) {
      const std::string path = "parameters[" + std::to_string(i++) + "]";
      sp.parameters.push_back(ReadParameter(pn, file, path, sp, base, &names, &keys));
      // an own estimator reads only its section: any other key would change nothing it scores
      for (const auto& key : sp.parameters.back().keys)
        if (!sp.estimator.empty() && key.rfind("external." + sp.estimator + ".", 0) != 0)
          throw InputError(sp.parameters.back().where + ": " + path + ".key: '" + key + "': expected external." +
                           sp.estimator + ".KEY (the params of the estimator being tuned)");
    }
  }
  root.Finish();
  if (std::find(sp.search.methods.begin(), sp.search.methods.end(), "grid") != sp.search.methods.end()) {
    double lists = 1.0;
    for (const auto& p : sp.parameters)
      if (!p.is_range()) lists *= static_cast<double>(p.grid.size());
    if (lists > sp.search.budget)
      throw InputError(file + ": search.budget: the grid lists alone have " + FormatNumber(lists, true) +
                       " points, more than the budget of " + std::to_string(sp.search.budget) +
                       "; expected a larger budget or shorter lists");
  }
  return sp;  // the objective's and the search's ranges were checked where they were read
}

TuneSpace LoadTuneSpace(const std::string& path) {
  return ParseTuneSpace(ReadFileOrThrow(path), path, fs::path(path).parent_path().string());
}

std::string CandidateParamsYaml(const TuneSpace& space, const TunePoint& point) {
  return OverridesYaml(space, BaseParams(space), point);
}

EstimatorParams CandidateParams(const TuneSpace& space, const TunePoint& point) {
  return ParseEstimatorParams(CandidateParamsYaml(space, point), "candidate params");
}

namespace {

// external.<label>.KEY's value: the base params' own, else the first scenario's estimator's params.
std::string OwnEstimatorValue(const TuneSpace& space, const std::string& key) {
  const std::string prefix = "external." + space.estimator + ".";
  if (key.rfind(prefix, 0) != 0 || space.scenario_files.empty()) return "";
  const std::string rest = key.substr(prefix.size());
  if (!space.base_params_yaml.empty()) {
    YAML::Node n = ParseYaml(space.base_params_yaml, space.base_params_file)["external"][space.estimator];
    const auto v = ParamsScalars(n ? YAML::Dump(n) : "", space.base_params_file);
    if (v.count(rest)) return v.at(rest);
  }
  for (const auto& e : LoadScenario(space.scenario_files.front()).estimators)
    if (e.method == Method::kExternal && e.label == space.estimator) {
      const std::string own = !e.params_file.empty() ? ReadFileOrThrow(e.params_file) : e.params_yaml;
      const auto v = ParamsScalars(own, e.where + ".params");
      if (v.count(rest)) return v.at(rest);
    }
  return "";
}

}  // namespace

TunePoint BasePoint(const TuneSpace& space) {
  const EstimatorParams base = BaseParams(space);
  TunePoint pt;
  for (const auto& p : space.parameters) {
    KeyPath k;
    SplitKey(p.keys.front(), &k);
    const nlohmann::ordered_json v = BaseValueJson(base, k);
    std::string s;
    if (!space.estimator.empty() && v.is_null()) s = OwnEstimatorValue(space, p.keys.front());
    if (v.is_string()) s = v.get<std::string>();
    else if (v.is_boolean()) s = v.get<bool>() ? "true" : "false";
    else if (v.is_number()) s = FormatNumber(v.get<double>(), v.is_number_integer());
    if (p.is_range()) {
      double x;
      // a base value outside the range (or unknown, as vo keys) starts from the nearest end / the middle
      s = FormatNumber(ParseFinite(s, &x) ? std::clamp(x, p.lo, p.hi) : RangeValue(p, 0.5), p.integer);
    } else if (std::find(p.grid.begin(), p.grid.end(), s) == p.grid.end()) {
      // the numerically nearest list entry, else the first
      double x, best = kInf;
      std::string pick = p.grid.front();
      if (ParseFinite(s, &x))
        for (const auto& g : p.grid) {
          double y;
          if (ParseFinite(g, &y) && std::abs(y - x) < best) best = std::abs(y - x), pick = g;
        }
      s = pick;
    }
    pt.push_back(s);
  }
  return pt;
}

}  // namespace gvo::tools
