#include "tools/config/method.h"
#include "tools/batch/jobs.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sensors/common/atomic_file.h"
#include "sensors/common/cleanup.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"
#include "tools/io/csv.h"
#include "tools/io/yaml_util.h"
#include "tools/pipeline/estimate.h"

extern char** environ;

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// The metrics of one method's figures (see jobs.h).
MethodMetrics MetricsOf(const MethodFigures& m) {
  MethodMetrics r;
  r.label = m.label;
  r.method = m.method;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& d : m.drift) {
    char key[64];
    std::snprintf(key, sizeof(key), "drift_%gm", d.length_m);
    r.metrics[std::string(key) + "_mean_m"] = d.count ? d.mean_m : nan;
    r.metrics[std::string(key) + "_max_m"] = d.count ? d.max_m : nan;
    r.segments_m[key] = d.errors_m;
  }
  for (const auto& d : m.vehicle_drift) {
    char key[64];
    std::snprintf(key, sizeof(key), "vehicle_drift_%gm_mean_m", d.length_m);
    r.metrics[key] = d.count ? d.mean_m : nan;
  }
  r.metrics["ape_rmse_m"] = m.ape_rmse_m;
  r.metrics["final_drift_m"] = m.final_drift_m;
  r.metrics["drift_from_start_max_m"] = m.drift_from_start_max_m;
  return r;
}

}  // namespace

Scenario JobScenario(const Job& job) {
  Scenario s = LoadScenario(job.scenario);
  SetScenarioSeed(&s, job.seed);
  std::vector<EstimatorRun> kept;
  if (job.methods.empty()) {
    for (const auto& e : s.estimators)
      if (!NeedsStereo(e.method)) kept.push_back(e);
  } else {
    for (const auto& want : job.methods) {
      // a label first, then a method
      const EstimatorRun* hit = nullptr;
      for (const auto& e : s.estimators)
        if (!hit && e.label == want) hit = &e;
      for (const auto& e : s.estimators)
        if (!hit && MethodName(e.method) == want) hit = &e;
      if (!hit) {
        std::vector<std::string> labels;
        for (const auto& e : s.estimators) labels.push_back(e.label);
        throw InputError(job.scenario + ": estimators: no estimator '" + want + "' (--methods); the scenario lists " +
                         Join(labels, ", "));
      }
      for (const auto& k : kept)
        if (k.label == hit->label) throw InputError("--methods: '" + want + "' names estimator " + k.label + " twice");
      kept.push_back(*hit);
    }
  }
  if (kept.empty()) throw InputError(job.scenario + ": estimators: the job has no GNSS estimator to run");
  bool stereo = false;
  for (auto& e : kept) {
    // an own estimator sees the dataset `gvo run` would write: the scenario's camera stays on
    stereo = stereo || NeedsStereo(e.method) || e.method == Method::kExternal;
    // an own estimator: the job params' external.<label> section over its own params
    if (!job.params.empty() && e.method == Method::kExternal) {
      LoadEstimatorParams(job.params);  // its shape, with its own lines
      const YAML::Node section = ParseYaml(ReadFileOrThrow(job.params), job.params)["external"][e.label];
      if (section && !section.IsNull()) {
        YAML::Emitter out;
        out << section;
        const std::string own = !e.params_file.empty() ? ReadFileOrThrow(e.params_file) : e.params_yaml;
        const std::string own_name = e.params_file.empty() ? e.where + ".params" : e.params_file;
        e.params_yaml = Trim(own).empty() ? std::string(out.c_str())
                                          : OverlayYaml(own, own_name, out.c_str(), job.params + ": external." + e.label);
        e.params_file.clear();
      }
      continue;
    }
    if (!job.params.empty()) {
      // the job's params over the estimator's own (a labelled variant keeps what sets it apart)
      const std::string own = !e.params_file.empty() ? ReadFileOrThrow(e.params_file) : e.params_yaml;
      if (own.empty()) {
        e.params_file = job.params;
      } else {
        // each side's own errors first, with its own lines
        const std::string own_name = e.params_file.empty() ? e.where + ".params" : e.params_file;
        ParseEstimatorParams(own, own_name);
        LoadEstimatorParams(job.params);
        e.params_yaml = OverlayYaml(own, own_name, ReadFileOrThrow(job.params), job.params);
        e.params_file.clear();
      }
    }
  }
  if (!stereo) s.camera.enabled = false;  // no images to render
  s.estimators = kept;
  return s;
}

namespace {

bool SeedIs(const char* var, const Job& job) {
  const char* c = std::getenv(var);
  return c && *c && std::strtoull(c, nullptr, 10) == job.seed;
}

// Fault injection for the runner tests (docs/scale_out.md), after the run and before result.json:
//   GVO_JOB_SLEEP_S=X          every job waits X s (a runner can then be killed mid-sweep)
//   GVO_JOB_CRASH_SEED=N       the job of seed N aborts, every time
//   GVO_JOB_CRASH_ONCE_SEED=N  the job of seed N aborts the first time (a marker in its folder)
void InjectFaults(const Job& job) {
  if (const char* s = std::getenv("GVO_JOB_SLEEP_S"))
    std::this_thread::sleep_for(std::chrono::duration<double>(std::strtod(s, nullptr)));
  if (SeedIs("GVO_JOB_CRASH_SEED", job)) std::abort();
  if (SeedIs("GVO_JOB_CRASH_ONCE_SEED", job)) {
    const std::string marker = job.out + "/fault_crashed_once";
    std::error_code ec;
    if (!fs::exists(marker, ec)) {
      WriteFileAtomically(marker, "");
      std::abort();
    }
  }
}

}  // namespace

std::string BuildHash(const std::string& exe) {
  try {
    return Fnv1a64Hex(ReadFileOrThrow(exe));
  } catch (const std::exception&) {
    return "";
  }
}

std::string SelfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot resolve /proc/self/exe: " + ec.message());
  return p.string();
}

std::string FindProgram(const std::string& name) {
  if (name.find('/') != std::string::npos) return name;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string d; std::getline(ss, d, ':');)
    if (!d.empty() && access((d + "/" + name).c_str(), X_OK) == 0) return d + "/" + name;
  return "";
}

void AppendHashField(std::string* text, const std::string& field) {
  *text += "\n" + std::to_string(field.size()) + ":" + field;
}

std::string SelfBuildHash() {
  static const std::string h = [] {
    try {
      return BuildHash(SelfExecutable());
    } catch (const std::exception&) {
      return std::string();
    }
  }();
  return h;
}

namespace {

void AddFile(std::string* text, const std::string& path) {
  AppendHashField(text, path);
  try {
    AppendHashField(text, ReadFileOrThrow(path));
  } catch (const std::exception&) {
    AppendHashField(text, "<unreadable>");
  }
}

// The program an own estimator's command starts, as a file: {scenario_dir} expanded, a bare name
// looked up in PATH; "" when it cannot be told before the run ({params.KEY}, not found).
std::string ProgramFile(const std::vector<std::string>& command, const std::string& scenario) {
  if (command.empty()) return "";
  std::string p = command[0];
  const std::string key = "{scenario_dir}";
  const std::string dir = fs::absolute(scenario).parent_path().string();
  for (size_t at = p.find(key); at != std::string::npos; at = p.find(key, at + dir.size())) p.replace(at, key.size(), dir);
  return p.find('{') != std::string::npos ? "" : FindProgram(p);
}

// The scenario file and every file it names (an own estimator's program too).
std::string ScenarioPart(const std::string& scenario) {
  std::string text;
  AddFile(&text, scenario);
  try {
    const Scenario s = LoadScenario(scenario);
    for (const auto& e : s.estimators) {
      if (!e.params_file.empty()) AddFile(&text, e.params_file);
      if (e.method == Method::kExternal) {
        const std::string program = ProgramFile(e.external.command, scenario);
        if (!program.empty()) AddFile(&text, program);
      }
    }
    if (!s.nav_file.empty()) AddFile(&text, s.nav_file);
    else AddFile(&text, s.tle_file.empty() ? DefaultDataDir() + "/gnss_tle_20201201.txt" : s.tle_file);
    if (!s.path.poses_file.empty()) AddFile(&text, s.path.poses_file);
  } catch (const std::exception&) {
    AppendHashField(&text, "<unreadable scenario>");
  }
  return text;
}

}  // namespace

std::string JobHasher::Hash(const Job& job) {
  auto sit = scenario_part_.find(job.scenario);
  if (sit == scenario_part_.end()) sit = scenario_part_.emplace(job.scenario, ScenarioPart(job.scenario)).first;
  std::string params;
  if (!job.params.empty()) {
    auto pit = params_part_.find(job.params);
    if (pit == params_part_.end()) {
      std::string t;
      AddFile(&t, job.params);
      pit = params_part_.emplace(job.params, t).first;
    }
    params = pit->second;
  }
  std::string text = "gvo-job-hash-1";
  AppendHashField(&text, build_hash_);
  AppendHashField(&text, std::to_string(job.seed));
  AppendHashField(&text, Join(job.methods, ","));
  AppendHashField(&text, sit->second);
  AppendHashField(&text, params);
  return Fnv1a64Hex(text);
}

std::string JobHash(const Job& job, const std::string& build_hash) { return JobHasher(build_hash).Hash(job); }

bool Job::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (scenario.empty()) return fail("job: no scenario file");
  if (out.empty()) return fail("job: no output folder");
  for (const auto& m : methods)
    if (m.empty() || m.find(',') != std::string::npos) return fail("job: a method name is empty or holds a comma");
  return true;
}

std::string ShellQuote(const std::string& w) {
  bool plain = !w.empty();
  for (char c : w)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || std::strchr("/._-+=,:@%", c) != nullptr);
  if (plain) return w;
  std::string q = "'";
  for (char c : w) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

std::vector<std::string> JobArgs(const Job& job) {
  std::vector<std::string> a = {"job", "--scenario", job.scenario, "--seed", std::to_string(job.seed)};
  if (!job.params.empty()) {
    a.push_back("--params");
    a.push_back(job.params);
  }
  if (!job.methods.empty()) {
    a.push_back("--methods");
    a.push_back(Join(job.methods, ","));
  }
  a.push_back("--out");
  a.push_back(job.out);
  return a;
}

std::string JobCommandLine(const std::string& gvo_exe, const Job& job) {
  std::string line = ShellQuote(gvo_exe);
  for (const auto& a : JobArgs(job)) line += " " + ShellQuote(a);
  return line + " > " + ShellQuote(job.out + "/job.log") + " 2>&1";
}

nlohmann::json JobResultJson(const JobResult& r) {
  nlohmann::json j;
  j["format"] = "gvo-job-result-1";
  j["scenario"] = r.scenario;
  j["scenario_name"] = r.scenario_name;
  j["scenario_hash"] = r.scenario_hash;
  j["seed"] = r.seed;
  j["params"] = r.params;
  j["params_hash"] = r.params_hash;
  if (!r.build_hash.empty()) j["build_hash"] = r.build_hash;
  if (!r.job_hash.empty()) j["job_hash"] = r.job_hash;
  j["status"] = r.status;
  j["error"] = r.error;
  j["methods"] = nlohmann::json::array();
  for (const auto& m : r.methods) {
    nlohmann::json mj = {{"label", m.label}, {"method", m.method}};
    mj["metrics"] = nlohmann::json::object();
    for (const auto& kv : m.metrics) {
      if (std::isfinite(kv.second)) mj["metrics"][kv.first] = kv.second;
      else mj["metrics"][kv.first] = nullptr;
    }
    if (!m.segments_m.empty()) {
      mj["segments_m"] = nlohmann::json::object();
      for (const auto& kv : m.segments_m) mj["segments_m"][kv.first] = kv.second;
    }
    j["methods"].push_back(mj);
  }
  if (!r.estimator_failures.empty()) j["estimator_failures"] = r.estimator_failures;
  return j;
}

JobResult ParseJobResult(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not JSON (" + e.what() + ")");
  }
  auto need = [&](const nlohmann::json& o, const char* key, nlohmann::json::value_t type, const std::string& where) {
    if (!o.is_object() || !o.contains(key)) throw InputError(file + ": " + where + key + ": missing");
    const auto& v = o[key];
    const bool ok = type == nlohmann::json::value_t::number_unsigned ? v.is_number_unsigned()
                    : type == nlohmann::json::value_t::number_integer ? v.is_number_integer()
                                                                      : v.type() == type;
    if (!ok) throw InputError(file + ": " + where + key + ": wrong type");
    return v;
  };
  using T = nlohmann::json::value_t;
  if (!j.is_object() || need(j, "format", T::string, "").get<std::string>() != "gvo-job-result-1")
    throw InputError(file + ": format: expected \"gvo-job-result-1\"");
  JobResult r;
  r.scenario = need(j, "scenario", T::string, "").get<std::string>();
  r.scenario_name = need(j, "scenario_name", T::string, "").get<std::string>();
  r.scenario_hash = need(j, "scenario_hash", T::string, "").get<std::string>();
  r.seed = need(j, "seed", T::number_unsigned, "").get<uint64_t>();
  r.params = need(j, "params", T::string, "").get<std::string>();
  r.params_hash = need(j, "params_hash", T::string, "").get<std::string>();
  if (j.contains("build_hash")) r.build_hash = need(j, "build_hash", T::string, "").get<std::string>();
  if (j.contains("job_hash")) r.job_hash = need(j, "job_hash", T::string, "").get<std::string>();
  const int64_t st = need(j, "status", T::number_integer, "").get<int64_t>();
  if (st < 0 || st > 255) throw InputError(file + ": status: expected 0 to 255");
  r.status = static_cast<int>(st);
  r.error = need(j, "error", T::string, "").get<std::string>();
  const auto methods = need(j, "methods", T::array, "");
  for (size_t i = 0; i < methods.size(); ++i) {
    const std::string where = "methods[" + std::to_string(i) + "].";
    MethodMetrics m;
    m.label = need(methods[i], "label", T::string, where).get<std::string>();
    m.method = need(methods[i], "method", T::string, where).get<std::string>();
    const auto metrics = need(methods[i], "metrics", T::object, where);
    for (auto it = metrics.begin(); it != metrics.end(); ++it) {
      if (it.value().is_null()) m.metrics[it.key()] = std::numeric_limits<double>::quiet_NaN();
      else if (it.value().is_number()) m.metrics[it.key()] = it.value().get<double>();
      else throw InputError(file + ": " + where + "metrics." + it.key() + ": expected a number or null");
    }
    if (methods[i].contains("segments_m")) {
      const auto seg = need(methods[i], "segments_m", T::object, where);
      for (auto it = seg.begin(); it != seg.end(); ++it) {
        if (!it.value().is_array())
          throw InputError(file + ": " + where + "segments_m." + it.key() + ": expected a list of numbers");
        std::vector<double>& v = m.segments_m[it.key()];
        for (const auto& x : it.value()) {
          if (!x.is_number() || !std::isfinite(x.get<double>()))
            throw InputError(file + ": " + where + "segments_m." + it.key() + ": expected a list of numbers");
          v.push_back(x.get<double>());
        }
      }
    }
    for (const auto& other : r.methods)
      if (other.label == m.label) throw InputError(file + ": " + where + "label: '" + m.label + "' twice");
    r.methods.push_back(m);
  }
  if (j.contains("estimator_failures")) {
    const auto fails = need(j, "estimator_failures", T::object, "");
    for (auto it = fails.begin(); it != fails.end(); ++it) {
      if (!it.value().is_string()) throw InputError(file + ": estimator_failures." + it.key() + ": expected a string");
      r.estimator_failures[it.key()] = it.value().get<std::string>();
    }
  }
  return r;
}

JobResult RunJob(const Job& job, bool keep_run) {
  std::string why;
  if (!job.IsValid(&why)) throw InputError(why);
  const auto t0 = Clock::now();
  JobResult r;
  r.scenario = job.scenario;
  r.seed = job.seed;
  r.params = job.params;
  MakeDirectories(job.out);
  const std::string run_dir = job.out + "/run";
  try {
    r.build_hash = SelfBuildHash();
    r.job_hash = JobHash(job, r.build_hash);
    r.scenario_hash = Fnv1a64Hex(ReadFileOrThrow(job.scenario));
    if (!job.params.empty()) r.params_hash = Fnv1a64Hex(ReadFileOrThrow(job.params));
    const Scenario s = JobScenario(job);
    r.scenario_name = s.name;
    RunOptions ro;
    ro.quiet = true;
    const RunFigures f = RunScenario(s, run_dir, ro);
    InjectFaults(job);
    for (const auto& m : f.methods) r.methods.push_back(MetricsOf(m));
    for (const auto& x : f.externals)
      if (!x.ok) r.estimator_failures[x.label] = x.failure;
  } catch (const InputError& e) {
    r.status = 2;
    r.error = e.what();
  } catch (const std::exception& e) {
    r.status = 1;
    r.error = std::string("internal error: ") + e.what();
  }
  if (!keep_run) {
    std::error_code ec;
    fs::remove_all(run_dir, ec);
  }
  WriteFileAtomically(job.out + "/timing.json", nlohmann::json{{"wall_s", Since(t0)}}.dump() + "\n");
  WriteFileAtomically(job.out + "/result.json", JobResultJson(r).dump(2) + "\n");
  return r;
}

nlohmann::json JobManifestJson(const std::vector<Job>& jobs) {
  nlohmann::json j;
  j["format"] = "gvo-jobs-1";
  j["jobs"] = nlohmann::json::array();
  for (const auto& job : jobs)
    j["jobs"].push_back(
        {{"scenario", job.scenario}, {"seed", job.seed}, {"params", job.params}, {"methods", job.methods}, {"out", job.out}});
  return j;
}

std::vector<Job> ParseJobManifest(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != "gvo-jobs-1")
    throw InputError(file + ": format: expected \"gvo-jobs-1\"");
  if (!j.contains("jobs") || !j["jobs"].is_array()) throw InputError(file + ": jobs: expected a list");
  std::vector<Job> jobs;
  for (size_t i = 0; i < j["jobs"].size(); ++i) {
    const auto& o = j["jobs"][i];
    const std::string where = file + ": jobs[" + std::to_string(i) + "]";
    if (!o.is_object()) throw InputError(where + ": expected a mapping");
    Job job;
    try {
      job.scenario = o.at("scenario").get<std::string>();
      job.seed = o.at("seed").get<uint64_t>();
      if (!o.at("seed").is_number_unsigned()) throw InputError(where + ".seed: expected a whole number >= 0");
      job.params = o.at("params").get<std::string>();
      job.methods = o.at("methods").get<std::vector<std::string>>();
      job.out = o.at("out").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where + ": expected scenario, seed, params, methods and out (" + e.what() + ")");
    }
    std::string why;
    if (!job.IsValid(&why)) throw InputError(where + ": " + why);
    jobs.push_back(job);
  }
  return jobs;
}

std::vector<JobOutcome> GatherResults(const std::vector<Job>& jobs) {
  std::vector<JobOutcome> out;
  for (const auto& job : jobs) {
    JobOutcome o;
    o.job = job;
    const std::string path = job.out + "/result.json";
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      o.failure = "no result.json: the job crashed or did not run (see " + job.out + "/job.log)";
      // the log's last line says more (the pool notes a signal there)
      std::ifstream log(job.out + "/job.log");
      std::string line, last;
      while (std::getline(log, line))
        if (!line.empty()) last = line;
      if (!last.empty()) o.failure += "; its log ends: " + last.substr(0, 300);
    } else {
      try {
        o.result = ParseJobResult(ReadFileOrThrow(path), path);
        if (o.result.seed != job.seed || o.result.scenario != job.scenario || o.result.params != job.params)
          o.failure = path + ": belongs to another job (scenario, seed or params differ)";
        else if (o.result.status != 0)
          o.failure = "status " + std::to_string(o.result.status) + ": " + o.result.error;
        else
          o.ok = true;
      } catch (const InputError& e) {
        o.failure = e.what();
      }
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace gvo::tools

