#include "tools/batch/sweep.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/output_lock.h"
#include "tools/io/csv.h"
#include "tools/pipeline/estimate.h"
#include "tools/batch/mc_stats.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

std::string F(double v, int decimals) { return FormatFixedOrNa(v, decimals); }

bool ParseSeed(const std::string& t, uint64_t* v) {
  if (t.empty() || t.size() > 19 || t.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  *v = std::strtoull(t.c_str(), nullptr, 10);
  return errno == 0;
}

// The file, or a folder's *.yaml files, of a scenario entry (relative to base_dir).
std::vector<std::string> Expand(const std::string& entry, const std::string& base_dir) {
  const fs::path p = fs::path(entry).is_absolute() || base_dir.empty() ? fs::path(entry) : fs::path(base_dir) / entry;
  std::vector<std::string> out;
  for (const auto& f : ScenarioFiles(p.lexically_normal().string())) out.push_back(fs::absolute(f).lexically_normal().string());
  return out;
}

}  // namespace

bool SweepSpec::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (scenarios.empty()) return fail("scenarios: expected at least one scenario");
  if (seeds.empty()) return fail("seeds: expected at least one seed");
  if (seeds.size() > 100000) return fail("seeds: at most 100000");
  std::set<uint64_t> s(seeds.begin(), seeds.end());
  if (s.size() != seeds.size()) return fail("seeds: a seed is given twice");
  return true;
}

std::vector<uint64_t> SeedsUpTo(const std::string& n_text, const std::string& option) {
  uint64_t n = 0;
  if (!ParseSeed(n_text, &n) || n < 1 || n > 100000)
    throw InputError(option + ": expected a number of seeds from 1 to 100000, got '" + n_text + "'");
  std::vector<uint64_t> seeds;
  for (uint64_t k = 1; k <= n; ++k) seeds.push_back(k);
  return seeds;
}

std::vector<uint64_t> ParseSeedList(const std::string& text, const std::string& option) {
  std::vector<uint64_t> seeds;
  std::stringstream ss(text);
  std::string t;
  while (std::getline(ss, t, ',')) {
    uint64_t v = 0;
    if (!ParseSeed(t, &v)) throw InputError(option + ": expected whole numbers separated by commas, got '" + t + "'");
    seeds.push_back(v);
  }
  SweepSpec check;
  check.scenarios = {"x"};
  check.seeds = seeds;
  std::string why;
  if (!check.IsValid(&why)) throw InputError(option + ": " + why);
  return seeds;
}

SweepSpec ParseSweep(const std::string& text, const std::string& file, const std::string& base_dir) {
  const YAML::Node root = ParseYaml(text, file);
  StrictMap m(root, file, "");
  SweepSpec spec;
  auto list = [&](const std::string& key) {
    std::vector<std::pair<std::string, YAML::Node>> out;
    if (!m.Has(key)) return out;
    const YAML::Node n = m.Node(key);
    if (n.IsScalar()) {
      out.push_back({n.Scalar(), n});
      return out;
    }
    if (!n.IsSequence() || n.size() == 0) throw InputError(m.ErrorAt(n, key, "expected a non-empty list of words"));
    for (size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsScalar() || n[i].Scalar().empty())
        throw InputError(m.ErrorAt(n[i], key + "[" + std::to_string(i) + "]", "expected a word"));
      out.push_back({n[i].Scalar(), n[i]});
    }
    return out;
  };
  if (!m.Has("scenarios")) throw InputError(Where(file, 0, "scenarios: missing; expected a list of scenario files or folders"));
  for (const auto& [entry, node] : list("scenarios")) {
    try {
      for (const auto& f : Expand(entry, base_dir)) spec.scenarios.push_back(f);
    } catch (const InputError& e) {
      throw InputError(m.ErrorAt(node, "scenarios", e.what()));
    }
  }
  if (m.Has("seeds") && m.Has("seed_list"))
    throw InputError(m.Error("seed_list", "give seeds (a count) or seed_list, not both"));
  if (m.Has("seeds")) {
    int n = 1;
    m.Read("seeds", &n, 1, 100000);
    spec.seeds.clear();
    for (int k = 1; k <= n; ++k) spec.seeds.push_back(static_cast<uint64_t>(k));
  }
  if (m.Has("seed_list")) {
    const YAML::Node n = m.Node("seed_list");
    if (!n.IsSequence() || n.size() == 0) throw InputError(m.ErrorAt(n, "seed_list", "expected a non-empty list of seeds"));
    spec.seeds.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      uint64_t v = 0;
      if (!n[i].IsScalar() || !ParseSeed(n[i].Scalar(), &v))
        throw InputError(m.ErrorAt(n[i], "seed_list[" + std::to_string(i) + "]", "expected a whole number >= 0"));
      if (std::find(spec.seeds.begin(), spec.seeds.end(), v) != spec.seeds.end())
        throw InputError(m.ErrorAt(n[i], "seed_list[" + std::to_string(i) + "]", "seed " + n[i].Scalar() + " is given twice"));
      spec.seeds.push_back(v);
    }
  }
  if (m.Has("params")) {
    std::string p;
    m.Read("params", &p);
    const fs::path pp = fs::path(p).is_absolute() || base_dir.empty() ? fs::path(p) : fs::path(base_dir) / p;
    std::error_code ec;
    if (!fs::is_regular_file(pp, ec)) throw InputError(m.Error("params", "no such parameters file: " + pp.string()));
    spec.params = fs::absolute(pp).lexically_normal().string();
  }
  for (const auto& [w, node] : list("methods")) {
    if (w.find(',') != std::string::npos) throw InputError(m.ErrorAt(node, "methods", "expected one label per entry"));
    spec.methods.push_back(w);
  }
  m.Finish();
  std::string why;
  if (!spec.IsValid(&why)) throw InputError(file + ": " + why);
  return spec;
}

SweepSpec LoadSweep(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": no such sweep file");
  return ParseSweep(ReadFileOrThrow(path), path, fs::path(path).parent_path().string());
}

std::vector<Job> PlanJobs(const SweepSpec& spec, const std::string& jobs_root) {
  std::string why;
  if (!spec.IsValid(&why)) throw InputError(why);
  if (!spec.params.empty()) LoadEstimatorParams(spec.params);  // a bad parameter fails before any job
  std::vector<Job> jobs;
  std::set<std::string> names;
  const std::string root = fs::absolute(jobs_root).lexically_normal().string();
  for (const auto& f : spec.scenarios) {
    const Scenario s = LoadScenario(f);  // a bad scenario fails before anything runs
    if (!names.insert(s.name).second)
      throw InputError(f + ": name '" + s.name + "' is used by another scenario of this sweep; each needs its own folder");
    if (!spec.methods.empty()) {
      Job probe;
      probe.scenario = f;
      probe.methods = spec.methods;
      probe.out = root;
      JobScenario(probe);  // an unknown method fails here, not in every job
    }
    for (uint64_t seed : spec.seeds) {
      Job j;
      j.scenario = f;
      j.seed = seed;
      j.params = spec.params;
      j.methods = spec.methods;
      j.out = root + "/" + s.name + "/seed_" + std::to_string(seed);
      jobs.push_back(j);
    }
  }
  return jobs;
}

void CheckSweepOutput(const std::string& dir, const std::string& marker) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": exists and is not a folder");
  if (fs::is_empty(dir, ec) || fs::exists(fs::path(dir) / marker, ec)) return;
  throw InputError(dir + ": exists and is not an earlier output of this command (no " + marker +
                   "); choose another --out or remove it");
}

namespace {

struct Cell {
  std::string scenario, label, metric;
  std::vector<double> values;
};

// Completed jobs' values by scenario, method label and metric, in first-seen order.
std::vector<Cell> Cells(const std::vector<JobOutcome>& outcomes) {
  std::vector<Cell> cells;
  for (const auto& o : outcomes) {
    if (!o.ok) continue;
    for (const auto& m : o.result.methods)
      for (const auto& kv : m.metrics) {
        auto it = std::find_if(cells.begin(), cells.end(), [&](const Cell& c) {
          return c.scenario == o.result.scenario_name && c.label == m.label && c.metric == kv.first;
        });
        if (it == cells.end()) {
          cells.push_back({o.result.scenario_name, m.label, kv.first, {}});
          it = cells.end() - 1;
        }
        it->values.push_back(kv.second);
      }
  }
  return cells;
}

}  // namespace

std::string MonteCarloMarkdown(const std::vector<JobOutcome>& outcomes, const std::string& title) {
  std::ostringstream r;
  size_t failed = 0, own_failed_jobs = 0;
  for (const auto& o : outcomes) failed += !o.ok;
  for (const auto& o : outcomes) own_failed_jobs += o.ok && !o.result.estimator_failures.empty();
  r << "# " << title << "\n\n";
  r << outcomes.size() << " jobs, " << outcomes.size() - failed << " completed, " << failed << " failed";
  if (own_failed_jobs > 0) r << " (and " << own_failed_jobs << " completed without one of your own estimators, below)";
  r << ". "
    << "Each cell: mean over the completed seeds and its 95 % Student-t confidence interval (n seeds); "
       "metres; lower is better.\n\n";
  const std::vector<Cell> cells = Cells(outcomes);
  std::vector<std::string> scenarios;
  for (const auto& c : cells)
    if (std::find(scenarios.begin(), scenarios.end(), c.scenario) == scenarios.end()) scenarios.push_back(c.scenario);
  for (const auto& sc : scenarios) {
    std::vector<std::string> labels, metrics;
    for (const auto& c : cells) {
      if (c.scenario != sc) continue;
      if (std::find(labels.begin(), labels.end(), c.label) == labels.end()) labels.push_back(c.label);
      if (std::find(metrics.begin(), metrics.end(), c.metric) == metrics.end()) metrics.push_back(c.metric);
    }
    r << "## " << sc << "\n\n| metric |";
    for (const auto& l : labels) r << " " << l << " |";
    r << "\n|---|";
    for (size_t i = 0; i < labels.size(); ++i) r << "---|";
    r << "\n";
    for (const auto& met : metrics) {
      r << "| " << met << " |";
      for (const auto& l : labels) {
        std::string cell = " - |";
        for (const auto& c : cells)
          if (c.scenario == sc && c.label == l && c.metric == met) {
            const MeanCi ci = MeanConfidence(c.values);
            cell = " " + F(ci.mean, 3) + " [" + F(ci.lo, 3) + ", " + F(ci.hi, 3) + "] (n=" + std::to_string(ci.n) + ") |";
          }
        r << cell;
      }
      r << "\n";
    }
    r << "\n";
  }
  bool own_failed = false;
  for (const auto& o : outcomes) own_failed = own_failed || (o.ok && !o.result.estimator_failures.empty());
  if (own_failed) {
    r << "## Your own estimators that failed (left out of those jobs; the others are kept)\n\n"
         "| scenario | seed | estimator | why |\n|---|---|---|---|\n";
    for (const auto& o : outcomes)
      if (o.ok)
        for (auto [label, why] : o.result.estimator_failures) {
          std::replace(why.begin(), why.end(), '\n', ' ');
          std::replace(why.begin(), why.end(), '|', '/');
          r << "| " << fs::path(o.job.scenario).filename().string() << " | " << o.job.seed << " | " << label << " | "
            << why << " |\n";
        }
    r << "\n";
  }
  if (failed) {
    r << "## Failed jobs (left out of every figure)\n\n| scenario | seed | why |\n|---|---|---|\n";
    for (const auto& o : outcomes)
      if (!o.ok) {
        std::string why = o.failure;
        std::replace(why.begin(), why.end(), '\n', ' ');
        std::replace(why.begin(), why.end(), '|', '/');
        r << "| " << fs::path(o.job.scenario).filename().string() << " | " << o.job.seed << " | " << why << " |\n";
      }
    r << "\n";
  }
  return r.str();
}

nlohmann::json MonteCarloJson(const std::vector<JobOutcome>& outcomes) {
  nlohmann::json j;
  j["format"] = "gvo-monte-carlo-1";
  j["jobs"] = outcomes.size();
  j["failed"] = nlohmann::json::array();
  for (const auto& o : outcomes)
    if (!o.ok) j["failed"].push_back({{"scenario", o.job.scenario}, {"seed", o.job.seed}, {"why", o.failure}});
  for (const auto& o : outcomes)
    if (o.ok)
      for (const auto& [label, why] : o.result.estimator_failures)
        j["estimator_failures"].push_back({{"scenario", o.job.scenario}, {"seed", o.job.seed}, {"label", label}, {"why", why}});
  j["cells"] = nlohmann::json::array();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  for (const auto& c : Cells(outcomes)) {
    const MeanCi ci = MeanConfidence(c.values);
    j["cells"].push_back({{"scenario", c.scenario},
                          {"label", c.label},
                          {"metric", c.metric},
                          {"n", ci.n},
                          {"mean", num(ci.mean)},
                          {"sd", num(ci.sd)},
                          {"ci95_lo", num(ci.lo)},
                          {"ci95_hi", num(ci.hi)}});
  }
  return j;
}

size_t SummariseJobs(const std::vector<Job>& jobs, const std::string& out_dir, bool quiet) {
  const std::vector<JobOutcome> outcomes = GatherResults(jobs);
  WriteFileAtomically(out_dir + "/summary.md", MonteCarloMarkdown(outcomes, "Monte Carlo summary"));
  WriteFileAtomically(out_dir + "/summary.json", MonteCarloJson(outcomes).dump(2) + "\n");
  size_t failed = 0;
  const size_t kListed = 20;  // on stderr; summary.md lists every one
  for (const auto& o : outcomes)
    if (!o.ok) {
      if (++failed <= kListed)
        std::fprintf(stderr, "gvo: FAILED job %s seed %llu: %s\n", o.job.scenario.c_str(),
                     static_cast<unsigned long long>(o.job.seed), o.failure.c_str());
      else if (failed == kListed + 1)
        std::fprintf(stderr, "gvo: FAILED: more jobs; %s/summary.md lists them all\n", out_dir.c_str());
    } else if (!o.result.estimator_failures.empty()) {
      ++failed;  // the job's own estimators that failed count: the others' figures are kept
      for (const auto& [label, why] : o.result.estimator_failures)
        std::fprintf(stderr, "gvo: FAILED estimator %s in job %s seed %llu: %s (left out; the others are kept)\n",
                     label.c_str(), o.job.scenario.c_str(), static_cast<unsigned long long>(o.job.seed), why.c_str());
    }
  if (!quiet)
    std::fprintf(stderr, "gvo: %zu jobs, %zu failed; summary %s/summary.md\n", outcomes.size(), failed, out_dir.c_str());
  return failed;
}

size_t RunSweep(const SweepSpec& spec, const std::string& out_dir, const RunnerOptions& opt) {
  const OutputLock lock(out_dir);  // a second sweep on this output is refused, not mixed in
  CheckSweepOutput(out_dir);
  const std::vector<Job> jobs = PlanJobs(spec, out_dir + "/jobs");
  std::error_code ec;
  fs::remove(out_dir + "/summary.md", ec);
  fs::remove(out_dir + "/summary.json", ec);
  const RunnerReport rep = RunJobs(jobs, out_dir, opt);
  if (opt.emit_only) {
    if (!opt.quiet) std::fprintf(stderr, "gvo: %zu jobs: %s\n", jobs.size(), rep.note.c_str());
    return 0;
  }
  if (!opt.quiet)
    std::fprintf(stderr, "gvo: %zu jobs through %s in %.1f s (%zu reused, %zu started)\n", jobs.size(),
                 opt.runner.c_str(), rep.wall_s, rep.reused, rep.launched);
  return SummariseJobs(jobs, out_dir, opt.quiet);
}

}  // namespace gvo::tools
