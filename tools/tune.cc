#include "tools/tune.h"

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
#include "tools/csv.h"
#include "tools/dataset.h"
#include "tools/estimate_vo.h"
#include "tools/plot.h"
#include "tools/run.h"
#include "tools/scenario.h"
#include "tools/simulate.h"
#include "tools/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The methods that run VO on the dataset's stereo images (as tools/run.cc and tools/jobs.cc name them).
bool IsStereoMethod(const std::string& method) {
  return method == "vo" || method == "tdcp+vo" || method == "tdcp+vo_tight";
}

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

std::string FormatNumber(double x, bool integer) {
  char buf[64];
  if (integer) std::snprintf(buf, sizeof(buf), "%lld", static_cast<long long>(std::llround(x)));
  else std::snprintf(buf, sizeof(buf), "%.5g", x);
  return buf;
}

bool ToDouble(const std::string& s, double* x) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *x = v;
  return true;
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

bool TuneObjective::IsValid(std::string* why) const {
  if (!(length_m >= 1.0 && length_m <= 1e5)) return *why = "objective.length_m must be in [1, 1e5]", false;
  if (!(worst_weight >= 0.0 && worst_weight <= 100.0)) return *why = "objective.worst_weight must be in [0, 100]", false;
  return true;
}

bool TuneSearch::IsValid(std::string* why) const {
  if (methods.empty()) return *why = "search.methods is empty", false;
  for (const auto& m : methods)
    if (m != "grid" && m != "random" && m != "coordinate")
      return *why = "search.methods: '" + m + "' is not one of: grid, random, coordinate", false;
  if (budget < 1 || budget > 100000) return *why = "search.budget must be in [1, 100000]", false;
  if (threads < 0 || threads > 256) return *why = "search.threads must be in [0, 256]", false;
  if (sensitivity_points != 0 && (sensitivity_points < 2 || sensitivity_points > 100))
    return *why = "search.sensitivity_points must be 0 (no sensitivity curves) or in [2, 100]", false;
  return true;
}

TuneSpace ParseTuneSpace(const std::string& text, const std::string& file, const std::string& base_dir) {
  TuneSpace sp;
  sp.file = file;
  StrictMap root(ParseYaml(text, file), file, "");
  auto resolve = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (fs::path(base_dir) / p).lexically_normal().string();
  };
  {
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
      const std::string p = resolve(e.Scalar());
      std::error_code ec;
      if (!fs::exists(p, ec))
        throw InputError(root.ErrorAt(e, "scenarios", "'" + e.Scalar() + "': no such scenario file or folder"));
      try {
        for (const auto& f : ScenarioFiles(p)) sp.scenario_files.push_back(f);
      } catch (const InputError& err) {
        throw InputError(root.ErrorAt(e, "scenarios", err.what()));
      }
    }
  }
  sp.train_seeds = ReadSeeds(&root, "train_seeds");
  if (sp.train_seeds.empty())
    throw InputError(file + ": train_seeds: expected a list of at least one seed (the seeds the search scores on)");
  sp.heldout_seeds = ReadSeeds(&root, "heldout_seeds");
  for (uint64_t s : sp.heldout_seeds)
    if (std::find(sp.train_seeds.begin(), sp.train_seeds.end(), s) != sp.train_seeds.end())
      throw InputError(root.Error("heldout_seeds", "seed " + std::to_string(s) +
                                                        " is also a train seed; held-out seeds must be unseen"));
  root.ReadEnum("method", &sp.method, {"spp", "doppler", "tdcp", "tdcp_batch", "vo", "tdcp+vo", "tdcp+vo_tight"});
  if (IsStereoMethod(sp.method))
    // the stereo methods score on rendered images: the scenario's camera, as `gvo run` renders it
    for (const auto& f : sp.scenario_files)
      if (!LoadScenario(f).camera.enabled)
        throw InputError(root.Error("method", "method " + sp.method + " needs stereo images, but the scenario " + f +
                                                  " has no camera; expected camera: {enabled: true} in it"));
  {
    std::string base;
    root.Read("base_params", &base);
    if (!base.empty()) {
      sp.base_params_file = resolve(base);
      sp.base_params_yaml = ReadFileOrThrow(sp.base_params_file);
      ParseEstimatorParams(sp.base_params_yaml, sp.base_params_file);  // its own errors, with its lines
    }
  }
  {
    StrictMap o = root.Map("objective");
    o.Read("length_m", &sp.objective.length_m, 1.0, 1e5);
    o.Read("worst_weight", &sp.objective.worst_weight, 0.0, 100.0);
    o.Finish();
  }
  {
    StrictMap s = root.Map("search");
    if (s.Has("methods")) {
      sp.search.methods = ReadWords(&s, "methods", "a search (grid, random or coordinate)");
      std::set<std::string> seen;
      for (const auto& m : sp.search.methods) {
        if (m != "grid" && m != "random" && m != "coordinate")
          throw InputError(s.Error("methods", "'" + m + "' is not one of: grid, random, coordinate"));
        if (!seen.insert(m).second) throw InputError(s.Error("methods", "'" + m + "' is listed twice"));
      }
      if (sp.search.methods.empty()) throw InputError(s.Error("methods", "expected at least one search"));
    }
    s.Read("budget", &sp.search.budget, 1, 100000);
    s.Read("seed", &sp.search.seed);
    s.Read("threads", &sp.search.threads, 0, 256);
    s.Read("sensitivity_points", &sp.search.sensitivity_points, 0, 100);
    if (sp.search.sensitivity_points == 1)
      throw InputError(s.Error("sensitivity_points", "expected 0 (no sensitivity curves) or 2..100 levels, got 1"));
    s.Finish();
  }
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
        if (!keys.insert(k).second)
          throw InputError(p.where + ": " + path + ": key '" + k + "' is searched by another parameter too");
      }
      p.name = p.keys.front();
      m.Read("name", &p.name);
      if (!names.insert(p.name).second)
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
      sp.parameters.push_back(p);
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
  std::string why;
  if (!sp.objective.IsValid(&why) || !sp.search.IsValid(&why)) throw InputError(file + ": " + why);
  return sp;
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

TunePoint BasePoint(const TuneSpace& space) {
  const EstimatorParams base = BaseParams(space);
  TunePoint pt;
  for (const auto& p : space.parameters) {
    KeyPath k;
    SplitKey(p.keys.front(), &k);
    const nlohmann::ordered_json v = BaseValueJson(base, k);
    std::string s;
    if (v.is_string()) s = v.get<std::string>();
    else if (v.is_boolean()) s = v.get<bool>() ? "true" : "false";
    else if (v.is_number()) s = FormatNumber(v.get<double>(), v.is_number_integer());
    if (p.is_range()) {
      double x;
      // a base value outside the range (or unknown, as vo keys) starts from the nearest end / the middle
      s = FormatNumber(ToDouble(s, &x) ? std::clamp(x, p.lo, p.hi) : RangeValue(p, 0.5), p.integer);
    } else if (std::find(p.grid.begin(), p.grid.end(), s) == p.grid.end()) {
      // the numerically nearest list entry, else the first
      double x, best = kInf;
      std::string pick = p.grid.front();
      if (ToDouble(s, &x))
        for (const auto& g : p.grid) {
          double y;
          if (ToDouble(g, &y) && std::abs(y - x) < best) best = std::abs(y - x), pick = g;
        }
      s = pick;
    }
    pt.push_back(s);
  }
  return pt;
}

std::vector<TuneDataset> PrepareDatasets(const TuneSpace& space, const std::vector<uint64_t>& seeds,
                                         const std::string& cache_dir, bool quiet) {
  std::vector<TuneDataset> out;
  MakeDirectories(cache_dir);
  for (const auto& file : space.scenario_files) {
    const Scenario base = LoadScenario(file);
    for (uint64_t seed : seeds) {
      Scenario s = base;
      // the seed the scenario's noise streams derive from (ParseScenario copied it into the emulator's)
      SetScenarioSeed(&s, seed);
      const bool camera = IsStereoMethod(space.method);
      if (camera) {
        // the scenario's camera, PNGs on disk (VO reads them as `gvo estimate --dataset D --method vo`);
        // the world's textures follow the seed, as ParseScenario and `gvo job` derive them
        if (!s.camera.enabled) throw InputError(file + ": method " + space.method + " needs camera: {enabled: true}");
        s.camera.in_memory = false;
      } else {
        s.camera.enabled = false;
      }
      TuneDataset d;
      d.scenario = fs::absolute(file).lexically_normal().string();
      d.name = fs::path(file).stem().string() + "_seed" + std::to_string(seed);
      d.dir = (fs::path(cache_dir) / d.name).string();
      d.seed = seed;
      d.r_rv_inv = s.vehicle.r_rv_inv;
      d.evaluation = s.evaluation;
      auto& L = d.evaluation.segment_lengths_m;
      if (std::find(L.begin(), L.end(), space.objective.length_m) == L.end()) L.push_back(space.objective.length_m);
      char key[128];
      std::snprintf(key, sizeof(key), "scenario_fnv1a64 %016llx seed %llu camera %s\n",
                    static_cast<unsigned long long>(s.hash), static_cast<unsigned long long>(seed),
                    camera ? "on" : "off");
      const std::string key_file = d.dir + "/tune_source.txt";
      std::error_code ec;
      const bool cached = fs::exists(d.dir + "/meta.yaml", ec) && fs::exists(key_file, ec) &&
                          ReadFileOrThrow(key_file) == std::string(key);
      if (!cached) {
        const auto t0 = std::chrono::steady_clock::now();
        const Simulation sim = RunSimulation(s);
        WriteDataset(d.dir, sim);
        WriteFileAtomically(key_file, key);
        if (!quiet)
          std::fprintf(stderr, "gvo tune: simulated %s (%.1f s)\n", d.name.c_str(),
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      out.push_back(d);
    }
  }
  return out;
}

TuneEvaluator InProcessEvaluator(const std::string& method, double length_m, int threads,
                                 const std::string& work_dir) {
  return [=](const std::vector<Candidate>& cands, const std::vector<TuneDataset>& data) {
    std::vector<std::vector<DatasetScore>> scores(cands.size(), std::vector<DatasetScore>(data.size()));
    std::vector<Truth> truths;
    for (const auto& d : data) truths.push_back(LoadTruth(d.dir));
    MakeDirectories(work_dir);
    const size_t n = cands.size() * data.size();
    std::atomic<size_t> next{0};
    auto worker = [&](int id) {
      const std::string dir = (fs::path(work_dir) / ("w" + std::to_string(id))).string();
      for (size_t task = next++; task < n; task = next++) {
        const size_t c = task / data.size(), k = task % data.size();
        DatasetScore& sc = scores[c][k];
        try {
          const EstimatorParams& params = cands[c].params;
          std::error_code ec;
          if (method == "vo") {
            // as `gvo estimate --dataset D --method vo`: VO on the dataset's stereo/ PNGs
            const StereoFolder folder = OpenStereoFolder(data[k].dir);
            const VoRun run = RunVo(folder, params.vo, false);
            fs::remove_all(dir, ec);
            WriteVoEstimate(dir, folder, run, params.vo, LeverArmOf(params, data[k].r_rv_inv));
          } else {
            const std::string obs = data[k].dir + "/gnss/obs.rnx", nav = data[k].dir + "/gnss/nav.rnx";
            // the fusions: VO over the images first, as `gvo estimate --dataset D --method tdcp+vo`
            VoRun vo_run;
            est::VoFusion fusion;
            const bool fused = IsStereoMethod(method);
            if (fused) {
              const StereoFolder folder = OpenStereoFolder(data[k].dir);
              est::VoOptions vo = params.vo;
              vo.keep_observations = method == "tdcp+vo_tight";
              vo_run = RunVo(folder, vo, false);
              fusion.frames = &vo_run.frames;
              fusion.rig = folder.rig;
            }
            EstimateTiming timing;
            est::TdcpStats stats;
            const est::Trajectory traj =
                Estimate(method, obs, nav, data[k].r_rv_inv, params, &timing, &stats, fused ? &fusion : nullptr);
            fs::remove_all(dir, ec);
            WriteEstimate(dir, traj, params, timing, stats, obs, nav);
          }
          const Evaluation ev = Evaluate(truths[k], {ReadEstimateFolder(dir)}, data[k].evaluation);
          for (const auto& s : ev.methods.front().segments)
            if (s.length_m == length_m) {
              sc.drift_m.push_back(s.error_m);
              sc.drift_pct.push_back(s.error_pct);
            }
          sc.ok = !sc.drift_m.empty();
          if (!sc.ok) sc.error = "no segment of " + FormatNumber(length_m, false) + " m";
        } catch (const std::exception& e) {
          sc.ok = false;
          sc.error = e.what();
        }
      }
      std::error_code ec;
      fs::remove_all(dir, ec);
    };
    int nt = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    nt = static_cast<int>(std::min<size_t>(static_cast<size_t>(nt), std::max<size_t>(n, 1)));
    std::vector<std::thread> pool;
    for (int i = 1; i < nt; ++i) pool.emplace_back(worker, i);
    worker(0);
    for (auto& t : pool) t.join();
    return scores;
  };
}

TuneEvaluator JobRunnerEvaluator(const std::string& method, double length_m, const RunnerOptions& runner,
                                 const std::string& work_dir) {
  auto batch = std::make_shared<int>(0);
  return [=](const std::vector<Candidate>& cands, const std::vector<TuneDataset>& data) {
    const std::string dir = (fs::path(work_dir) / ("batch_" + std::to_string((*batch)++))).string();
    MakeDirectories(dir + "/params");
    std::vector<Job> jobs;
    for (size_t c = 0; c < cands.size(); ++c) {
      const std::string params = dir + "/params/c" + std::to_string(c) + ".yaml";
      WriteFileAtomically(params, cands[c].params_yaml);
      for (const auto& d : data) {
        Job j;
        j.scenario = d.scenario;
        j.seed = d.seed;
        j.params = params;
        j.methods = {method};
        j.out = dir + "/jobs/c" + std::to_string(c) + "/" + d.name;
        jobs.push_back(j);
      }
    }
    RunJobs(jobs, dir, runner);
    const std::vector<JobOutcome> outcomes = GatherResults(jobs);
    char key[64];
    std::snprintf(key, sizeof(key), "drift_%gm", length_m);
    std::vector<std::vector<DatasetScore>> scores(cands.size(), std::vector<DatasetScore>(data.size()));
    for (size_t i = 0; i < outcomes.size(); ++i) {
      DatasetScore& sc = scores[i / data.size()][i % data.size()];
      const JobOutcome& o = outcomes[i];
      if (!o.ok) {
        sc.error = o.failure;
        continue;
      }
      for (const auto& m : o.result.methods) {
        if (m.label != method && m.method != method) continue;
        auto it = m.segments_m.find(key);
        if (it == m.segments_m.end()) break;
        for (double e : it->second) {
          sc.drift_m.push_back(e);
          sc.drift_pct.push_back(100.0 * e / length_m);
        }
        break;
      }
      sc.ok = !sc.drift_m.empty();
      if (!sc.ok) sc.error = o.job.out + "/result.json: no segment of " + FormatNumber(length_m, false) + " m for " + method;
    }
    return scores;
  };
}

TuneFigures Summarise(const std::vector<DatasetScore>& per_dataset, const TuneObjective& objective) {
  TuneFigures f;
  f.ok = !per_dataset.empty();
  double sum_m = 0.0, sum_pct = 0.0;
  for (const auto& d : per_dataset) {
    if (!d.ok) f.ok = false;
    for (size_t i = 0; i < d.drift_m.size(); ++i) {
      sum_m += d.drift_m[i];
      sum_pct += d.drift_pct[i];
      f.max_m = std::max(f.max_m, d.drift_m[i]);
      f.max_pct = std::max(f.max_pct, d.drift_pct[i]);
      ++f.segments;
    }
  }
  if (f.segments > 0) {
    f.mean_m = sum_m / static_cast<double>(f.segments);
    f.mean_pct = sum_pct / static_cast<double>(f.segments);
  }
  f.ok = f.ok && f.segments > 0;
  f.objective = f.ok ? f.mean_pct + objective.worst_weight * f.max_pct : kInf;
  return f;
}

namespace {

std::string PointKey(const TunePoint& p) {
  std::string k;
  for (const auto& v : p) k += v + "\x1f";
  return k;
}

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
        ToDouble(cur[i], &x);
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

const char* const kTuneUsage =
    "usage: gvo tune SPACE.yaml --out DIR [--cache DIR] [--quiet] [--runner pool|parallel|slurm ...]\n"
    "  Searches estimator parameters on simulated scenarios (docs/tune.md). SPACE.yaml names the\n"
    "  scenarios, train and held-out seeds, the objective, the parameters and the searches.\n"
    "  --out DIR    best_params.yaml, report.md, evaluations.csv, sensitivity_<name>.png\n"
    "  --cache DIR  the simulated datasets (default: DIR.cache beside --out); reused when the\n"
    "               scenario and seed are unchanged\n"
    "  --runner R   score the candidates as `gvo job`s through a runner (each search batch one job\n"
    "               list; a job simulates its own scenario) instead of in this process; runner\n"
    "               options below\n";

namespace {

std::string SafeName(const std::string& s) {
  std::string o;
  for (char c : s) o += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return o;
}

std::string Fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}

std::string FiguresRow(const std::string& label, const TuneFigures& f) {
  if (!f.ok) return "| " + label + " | failed | | | | | |\n";
  return "| " + label + " | " + std::to_string(f.segments) + " | " + Fmt("%.3f", f.mean_m) + " | " +
         Fmt("%.3f", f.mean_pct) + " | " + Fmt("%.3f", f.max_m) + " | " + Fmt("%.3f", f.max_pct) + " | " +
         Fmt("%.4f", f.objective) + " |\n";
}
const char* kFiguresHeader =
    "| candidate | segments | mean drift (m) | mean (%) | worst (m) | worst (%) | objective |\n"
    "|---|---|---|---|---|---|---|\n";

}  // namespace

int RunTuneCommand(const std::vector<std::string>& args) {
  std::string space_path, out, cache;
  bool quiet = false, runner_given = false;
  RunnerOptions runner;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string* v) {
      if (i + 1 >= args.size()) throw InputError(a + ": expected a value after " + a);
      *v = args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kTuneUsage << kRunnerUsage;
      return 0;
    } else if (ParseRunnerOption(args, &i, &runner)) {
      runner_given = true;
    } else if (a == "--out") {
      value(&out);
    } else if (a == "--cache") {
      value(&cache);
    } else if (a == "--quiet") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      throw InputError(a + ": unknown option of 'gvo tune'; expected --out DIR, --cache DIR or --quiet");
    } else if (space_path.empty()) {
      space_path = a;
    } else {
      throw InputError(a + ": unexpected argument; 'gvo tune' takes one sweep file");
    }
  }
  if (space_path.empty()) throw InputError("gvo tune: expected a sweep file SPACE.yaml (see --help)");
  if (out.empty()) throw InputError("gvo tune: expected --out DIR (see --help)");
  const TuneSpace space = LoadTuneSpace(space_path);
  {
    std::string o = out;
    while (o.size() > 1 && o.back() == '/') o.pop_back();
    if (cache.empty()) cache = o + ".cache";
  }
  if (runner_given) {
    std::string why;
    if (runner.emit_only)
      throw InputError("gvo tune: --emit-only: a search needs the scores of one batch before it plans the next; use "
                       "--runner parallel or slurm (which wait), or gvo sweep --emit-only for a fixed job list");
    runner.quiet = runner.quiet || quiet;
    if (!runner.IsValid(&why)) throw InputError("gvo tune: " + why);
  }
  if (runner_given && IsStereoMethod(space.method))
    // a job runs the scenario's estimators of that method (tools/jobs.h JobScenario)
    for (const auto& f : space.scenario_files) {
      bool listed = false;
      for (const auto& e : LoadScenario(f).estimators) listed = listed || e.method == space.method;
      if (!listed)
        throw InputError("gvo tune: --runner: a job runs the estimators its scenario lists, and " + f +
                         " lists no " + space.method + "; expected " + space.method +
                         " in its estimators (or no --runner: the in-process evaluator)");
    }
  DatasetStaging stage(out, {"report.md"});
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<TuneDataset> train = PrepareDatasets(space, space.train_seeds, cache, quiet);
  const std::vector<TuneDataset> held = PrepareDatasets(space, space.heldout_seeds, cache, quiet);
  const double simulate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string work = fs::path(stage.PathOf("work/.keep")).parent_path().string();
  const TuneEvaluator evaluator =
      runner_given ? JobRunnerEvaluator(space.method, space.objective.length_m, runner, work)
                   : InProcessEvaluator(space.method, space.objective.length_m, space.search.threads, work);

  // every point scored once on the train datasets (shared by the searches), and once on the
  // held-out ones: the scores of a (point, dataset set) are kept and never computed again
  std::map<std::string, TuneFigures> memo;
  std::map<std::string, std::vector<DatasetScore>> raw_memo;  // "train|" or "held|" + PointKey
  long estimates = 0;
  auto score_on = [&](const std::vector<TunePoint>& pts, const std::vector<TuneDataset>& data,
                      std::vector<std::vector<DatasetScore>>* raw) {
    const std::string set = &data == &train ? "train|" : "held|";
    std::vector<TunePoint> todo;
    std::set<std::string> queued;
    for (const auto& p : pts)
      if (!raw_memo.count(set + PointKey(p)) && queued.insert(PointKey(p)).second) todo.push_back(p);
    if (!todo.empty()) {
      std::vector<Candidate> cands;
      for (const auto& p : todo) cands.push_back({CandidateParamsYaml(space, p), CandidateParams(space, p)});
      const std::vector<std::vector<DatasetScore>> fresh = evaluator(cands, data);
      estimates += static_cast<long>(todo.size() * data.size());
      for (size_t i = 0; i < todo.size(); ++i) raw_memo[set + PointKey(todo[i])] = fresh[i];
    }
    raw->clear();
    for (const auto& p : pts) raw->push_back(raw_memo.at(set + PointKey(p)));
    std::vector<TuneFigures> figs;
    for (const auto& r : *raw) figs.push_back(Summarise(r, space.objective));
    return figs;
  };
  const PointScorer train_scorer = [&](const std::vector<TunePoint>& pts) {
    std::vector<TunePoint> todo;
    for (const auto& p : pts)
      if (!memo.count(PointKey(p))) todo.push_back(p);
    if (!todo.empty()) {
      std::vector<std::vector<DatasetScore>> raw;
      const auto figs = score_on(todo, train, &raw);
      for (size_t i = 0; i < todo.size(); ++i) memo[PointKey(todo[i])] = figs[i];
    }
    std::vector<TuneFigures> out_figs;
    for (const auto& p : pts) out_figs.push_back(memo[PointKey(p)]);
    return out_figs;
  };

  const TunePoint base_point = BasePoint(space);
  const TuneFigures base_train = train_scorer({base_point}).front();
  std::vector<SearchResult> results;
  std::vector<double> search_s;
  for (const auto& m : space.search.methods) {
    const auto ts = std::chrono::steady_clock::now();
    results.push_back(RunSearch(space, m, train_scorer));
    search_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count());
    if (!quiet) {
      const auto& r = results.back();
      std::fprintf(stderr, "gvo tune: %s: %zu evaluations, best objective %.4f (base %.4f)\n", m.c_str(),
                   r.trace.size(), r.trace.empty() ? kInf : r.trace[r.best].figures.objective, base_train.objective);
    }
  }
  const SearchResult& primary = results.front();
  if (primary.trace.empty()) throw InputError(space_path + ": the search scored no candidate");
  TunePoint best = primary.trace[primary.best].point;
  TuneFigures best_train = primary.trace[primary.best].figures;
  // the base is kept when no candidate beats it
  const bool kept_base = !(best_train.objective < base_train.objective);
  if (kept_base) best = base_point, best_train = base_train;

  // held-out seeds: the base, and each search's best
  std::vector<TunePoint> held_points = {base_point};
  for (const auto& r : results) held_points.push_back(r.trace[r.best].point);
  std::vector<TuneFigures> held_figs;
  std::vector<std::vector<DatasetScore>> held_raw;
  std::vector<std::vector<DatasetScore>> train_raw;
  if (!held.empty()) held_figs = score_on(held_points, held, &held_raw);
  score_on({base_point, best}, train, &train_raw);
  std::vector<std::vector<DatasetScore>> held_pair;
  if (!held.empty()) score_on({base_point, best}, held, &held_pair);

  // sensitivity: one parameter at a time through the optimum
  struct Curve {
    std::vector<double> xs, mean_pct, objective;
    std::vector<std::string> labels;
  };
  std::vector<Curve> curves(space.parameters.size());
  const bool sensitivity = space.search.sensitivity_points > 0;  // 0: none (each point costs a scoring)
  for (size_t i = 0; sensitivity && i < space.parameters.size(); ++i) {
    const auto& p = space.parameters[i];
    std::vector<std::string> vals = p.grid;
    if (p.is_range()) {
      for (int k = 0; k < space.search.sensitivity_points; ++k)
        vals.push_back(FormatNumber(RangeValue(p, k / (space.search.sensitivity_points - 1.0)), p.integer));
      vals.push_back(best[i]);
      std::sort(vals.begin(), vals.end(), [](const std::string& a, const std::string& b) {
        return std::stod(a) < std::stod(b);
      });
      vals.erase(std::unique(vals.begin(), vals.end()), vals.end());
    }
    std::vector<TunePoint> pts;
    for (const auto& v : vals) {
      TunePoint pt = best;
      pt[i] = v;
      pts.push_back(pt);
    }
    const auto figs = train_scorer(pts);
    bool numeric = true;
    double tmp;
    for (const auto& v : vals) numeric = numeric && ToDouble(v, &tmp);
    for (size_t k = 0; k < vals.size(); ++k) {
      double x = static_cast<double>(k);
      if (numeric) ToDouble(vals[k], &x);
      curves[i].xs.push_back(x);
      curves[i].labels.push_back(vals[k]);
      curves[i].mean_pct.push_back(figs[k].ok ? figs[k].mean_pct : std::nan(""));
      curves[i].objective.push_back(figs[k].ok ? figs[k].objective : std::nan(""));
    }
    std::string title = "Sensitivity of the " + FormatNumber(space.objective.length_m, false) + " m drift to " + p.name;
    std::string xl = p.name + (p.log ? " (log scale: log10)" : "");
    if (!numeric) {
      xl = p.name + ":";
      for (size_t k = 0; k < vals.size(); ++k) xl += " " + std::to_string(k) + "=" + vals[k];
    }
    std::vector<double> xs = curves[i].xs;
    if (p.log)
      for (double& x : xs) x = std::log10(x);
    plot::Series s1{"mean drift (%)", xs, curves[i].mean_pct, plot::PaletteColor(0), true, plot::Marker::kCircle, 2};
    plot::Series s2{"objective", xs, curves[i].objective, plot::PaletteColor(1), true, plot::Marker::kSquare, 2};
    double bx = 0.0;
    if (numeric) ToDouble(best[i], &bx);
    else bx = static_cast<double>(std::find(vals.begin(), vals.end(), best[i]) - vals.begin());
    if (p.log) bx = std::log10(bx);
    double ylo = kInf, yhi = -kInf;
    for (double y : curves[i].objective)
      if (std::isfinite(y)) ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    for (double y : curves[i].mean_pct)
      if (std::isfinite(y)) ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    std::vector<plot::Series> series = {s1, s2};
    if (std::isfinite(ylo)) series.push_back({"optimum", {bx, bx}, {ylo, yhi}, plot::PaletteColor(2), true,
                                              plot::Marker::kNone, 1});
    plot::LinePlot(stage.PathOf("sensitivity_" + SafeName(p.name) + ".png"), title, xl, "% (train seeds)", series,
                   false);
  }

  // search traces: best objective so far against the evaluation count
  {
    std::vector<plot::Series> series;
    for (size_t r = 0; r < results.size(); ++r) {
      plot::Series s{results[r].method, {}, {}, plot::PaletteColor(static_cast<int>(r)), true, plot::Marker::kNone, 2};
      double b = kInf;
      for (size_t k = 0; k < results[r].trace.size(); ++k) {
        b = std::min(b, results[r].trace[k].figures.objective);
        s.xs.push_back(static_cast<double>(k + 1));
        s.ys.push_back(std::isfinite(b) ? b : std::nan(""));
      }
      series.push_back(s);
    }
    plot::LinePlot(stage.PathOf("search_trace.png"), "Best objective so far (train seeds)", "evaluations",
                   "objective", series, false);
  }

  // evaluations.csv
  {
    std::ostringstream csv;
    csv << "search,index";
    for (const auto& p : space.parameters) csv << "," << SafeName(p.name);
    csv << ",ok,segments,mean_m,mean_pct,max_m,max_pct,objective\n";
    auto row = [&](const std::string& search, int index, const TunePoint& pt, const TuneFigures& f) {
      csv << search << "," << index;
      for (const auto& v : pt) csv << "," << v;
      csv << "," << (f.ok ? 1 : 0) << "," << f.segments << "," << Fmt("%.6f", f.mean_m) << ","
          << Fmt("%.6f", f.mean_pct) << "," << Fmt("%.6f", f.max_m) << "," << Fmt("%.6f", f.max_pct) << ","
          << Fmt("%.6f", f.objective) << "\n";
    };
    row("base", 0, base_point, base_train);
    for (const auto& r : results)
      for (const auto& e : r.trace) row(r.method, e.index, e.point, e.figures);
    WriteFileAtomically(stage.PathOf("evaluations.csv"), csv.str());
  }

  // best_params.yaml
  {
    std::string y = "# gvo tune: the best parameters of the " + primary.method + " search on " + space_path +
                    "\n# (train seeds";
    for (auto s : space.train_seeds) y += " " + std::to_string(s);
    y += "; objective " + Fmt("%.4f", best_train.objective) + ", base " + Fmt("%.4f", base_train.objective) +
         (kept_base ? "; no candidate beat the base, which is kept" : "") + ")\n";
    y += "# Read by: gvo estimate --params best_params.yaml\n";
    y += CandidateParamsYaml(space, best);
    ParseEstimatorParams(y, "best_params.yaml");  // it must load
    WriteFileAtomically(stage.PathOf("best_params.yaml"), y);
  }

  // report.md
  {
    std::ostringstream md;
    md << "# gvo tune: " << space_path << "\n\n";
    md << "Method `" << space.method << "`; objective = mean " << FormatNumber(space.objective.length_m, false)
       << " m drift (% of L, pooled over every segment of every dataset) + " << space.objective.worst_weight
       << " x worst segment (%).\n\n";
    md << "Scenarios (" << space.scenario_files.size() << "):";
    for (const auto& f : space.scenario_files) md << " `" << fs::path(f).filename().string() << "`";
    md << ". Train seeds:";
    for (auto s : space.train_seeds) md << " " << s;
    md << "; held-out seeds:";
    for (auto s : space.heldout_seeds) md << " " << s;
    if (space.heldout_seeds.empty()) md << " none (no cross-validation)";
    md << ". Base params: " << (space.base_params_file.empty() ? "the in-code defaults" : "`" + space.base_params_file + "`")
       << ". Budget " << space.search.budget << " distinct candidates per search.\n\n";
    md << "## Parameters\n\n| name | keys | searched over | base | best |\n|---|---|---|---|---|\n";
    for (size_t i = 0; i < space.parameters.size(); ++i) {
      const auto& p = space.parameters[i];
      std::string keys, over;
      for (const auto& k : p.keys) keys += (keys.empty() ? "" : ", ") + k;
      if (p.is_range()) {
        over = "[" + FormatNumber(p.lo, p.integer) + ", " + FormatNumber(p.hi, p.integer) + "]" + (p.log ? " log" : "");
      } else {
        for (const auto& g : p.grid) over += (over.empty() ? "" : ", ") + g;
        over = "{" + over + "}";
      }
      md << "| " << p.name << " | " << keys << " | " << over << " | " << base_point[i] << " | " << best[i] << " |\n";
    }
    md << "\n## Searches (train seeds, the same budget)\n\n"
       << "| search | evaluations | best objective | mean (%) | worst (%) | held-out objective | held-out mean (%) | "
          "held-out worst (%) | time (s) |\n|---|---|---|---|---|---|---|---|---|\n";
    md << "| base | 1 | " << Fmt("%.4f", base_train.objective) << " | " << Fmt("%.3f", base_train.mean_pct) << " | "
       << Fmt("%.3f", base_train.max_pct) << " | "
       << (held.empty() ? "-" : Fmt("%.4f", held_figs[0].objective)) << " | "
       << (held.empty() ? "-" : Fmt("%.3f", held_figs[0].mean_pct)) << " | "
       << (held.empty() ? "-" : Fmt("%.3f", held_figs[0].max_pct)) << " | |\n";
    for (size_t r = 0; r < results.size(); ++r) {
      const auto& b = results[r].trace[results[r].best].figures;
      md << "| " << results[r].method << " | " << results[r].trace.size() << " | " << Fmt("%.4f", b.objective)
         << " | " << Fmt("%.3f", b.mean_pct) << " | " << Fmt("%.3f", b.max_pct) << " | "
         << (held.empty() ? "-" : Fmt("%.4f", held_figs[r + 1].objective)) << " | "
         << (held.empty() ? "-" : Fmt("%.3f", held_figs[r + 1].mean_pct)) << " | "
         << (held.empty() ? "-" : Fmt("%.3f", held_figs[r + 1].max_pct)) << " | " << Fmt("%.1f", search_s[r])
         << " |\n";
    }
    md << "\n![search_trace.png](search_trace.png)\n\n";
    md << "## Best (" << primary.method << ") against the base\n\n";
    if (kept_base) md << "No candidate beat the base on the train seeds: best_params.yaml holds the base.\n\n";
    const std::vector<TuneFigures> tb = {Summarise(train_raw[0], space.objective),
                                         Summarise(train_raw[1], space.objective)};
    md << "Train seeds (" << train.size() << " datasets):\n\n" << kFiguresHeader << FiguresRow("base", tb[0])
       << FiguresRow("best", tb[1]) << "\n";
    if (!held.empty()) {
      md << "Held-out seeds (" << held.size() << " datasets, never seen by the search):\n\n" << kFiguresHeader
         << FiguresRow("base", Summarise(held_pair[0], space.objective))
         << FiguresRow("best", Summarise(held_pair[1], space.objective)) << "\n";
      md << "Per held-out dataset, mean drift (m):\n\n| dataset | base | best |\n|---|---|---|\n";
      for (size_t k = 0; k < held.size(); ++k) {
        const TuneFigures a = Summarise({held_pair[0][k]}, space.objective);
        const TuneFigures b = Summarise({held_pair[1][k]}, space.objective);
        md << "| " << held[k].name << " | " << (a.ok ? Fmt("%.3f", a.mean_m) : held_pair[0][k].error) << " | "
           << (b.ok ? Fmt("%.3f", b.mean_m) : held_pair[1][k].error) << " |\n";
      }
      md << "\n";
    }
    md << "## Sensitivity (train seeds; one parameter moved, the others at the best)\n\n";
    if (!sensitivity) md << "Not computed (search.sensitivity_points: 0).\n";
    for (size_t i = 0; sensitivity && i < space.parameters.size(); ++i) {
      const std::string f = "sensitivity_" + SafeName(space.parameters[i].name) + ".png";
      md << "- " << space.parameters[i].name << ":";
      for (size_t k = 0; k < curves[i].labels.size(); ++k)
        md << " " << curves[i].labels[k] << " -> " << Fmt("%.3f", curves[i].mean_pct[k]) << " %"
           << (curves[i].labels[k] == best[i] ? " (best)" : "") << (k + 1 < curves[i].labels.size() ? ";" : "");
      md << "\n\n  ![" << f << "](" << f << ")\n";
    }
    md << "\n## Cost\n\nSimulation " << Fmt("%.1f", simulate_s) << " s (cached in `" << cache << "`); " << estimates
       << " estimate+evaluate runs in all (searches, held-out, sensitivity); " << memo.size()
       << " distinct candidates on the train seeds.\n";
    WriteFileAtomically(stage.PathOf("report.md"), md.str());
  }
  {
    std::error_code ec;
    fs::remove_all(work, ec);
  }
  stage.Commit();
  if (!quiet)
    std::fprintf(stderr, "gvo tune: best objective %.4f (base %.4f); %s/best_params.yaml, %s/report.md\n",
                 best_train.objective, base_train.objective, out.c_str(), out.c_str());
  return 0;
}

}  // namespace gvo::tools
