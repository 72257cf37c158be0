#include "tools/config/method.h"
#include "tools/pipeline/estimate_dataset.h"
#include "tools/tune/evaluators.h"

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
#include "tools/batch/jobs.h"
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
      const bool camera = NeedsStereo(space.method);
      if (camera) {
        // the scenario's camera, PNGs on disk (VO reads them as `gvo estimate --dataset D --method vo`);
        // the world's textures follow the seed, as ParseScenario and `gvo job` derive them
        if (!s.camera.enabled) throw InputError(file + ": method " + MethodName(space.method) + " needs camera: {enabled: true}");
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
      // a new build may simulate otherwise: its datasets are made again
      char key[160];
      std::snprintf(key, sizeof(key), "scenario_fnv1a64 %016llx seed %llu camera %s build %s\n",
                    static_cast<unsigned long long>(s.hash), static_cast<unsigned long long>(seed),
                    camera ? "on" : "off", SelfBuildHash().c_str());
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

TuneEvaluator InProcessEvaluator(Method method, double length_m, int threads,
                                 const std::string& work_dir) {
  const Method method_id = method;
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
          // as `gvo estimate --dataset D --method M`
          fs::remove_all(dir, ec);
          EstimateDataset(method_id, data[k].dir, data[k].r_rv_inv, params, dir);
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

TuneEvaluator JobRunnerEvaluator(Method method, double length_m, const RunnerOptions& runner,
                                 const std::string& work_dir, const std::string& label) {
  auto batch = std::make_shared<int>(0);
  const std::string name = label.empty() ? MethodName(method) : label;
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
        j.methods = {name};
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
      if (o.result.estimator_failures.count(name)) {
        sc.error = name + ": " + o.result.estimator_failures.at(name);
        continue;
      }
      for (const auto& m : o.result.methods) {
        if (m.label != name && (!label.empty() || m.method != name)) continue;
        auto it = m.segments_m.find(key);
        if (it == m.segments_m.end()) break;
        for (double e : it->second) {
          sc.drift_m.push_back(e);
          sc.drift_pct.push_back(100.0 * e / length_m);
        }
        break;
      }
      sc.ok = !sc.drift_m.empty();
      if (!sc.ok) sc.error = o.job.out + "/result.json: no segment of " + FormatNumber(length_m, false) + " m for " + name;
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

}  // namespace gvo::tools
