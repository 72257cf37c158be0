// gvo_accuracy_study: runs a scenario over several seeds (and start times, so
// that the sky changes too), estimates with SPP, Doppler and TDCP, and prints
// the 25 m, 50 m and 250 m drift of each, with the Doppler / TDCP ratio.
//   gvo_accuracy_study SCENARIO.yaml [--seeds N] [--start-step-s S] [--out DIR]
// --out keeps every run's dataset, estimates and evaluation under DIR.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "sensors/common/error.h"
#include "tools/pipeline/estimate.h"
#include "tools/eval/evaluate.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace fs = std::filesystem;
using namespace gvo;

int main(int argc, char** argv) {
  std::string scenario_path, out;
  int seeds = 5;
  double step_s = 2437.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::cout << "usage: gvo_accuracy_study SCENARIO.yaml [--seeds N] [--start-step-s S] [--out DIR]\n";
      return 0;
    } else if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--start-step-s" && i + 1 < argc) {
      step_s = std::atof(argv[++i]);
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (scenario_path.empty() && a[0] != '-') {
      scenario_path = a;
    } else {
      std::cerr << "gvo_accuracy_study: unexpected argument " << a << "\n";
      return 2;
    }
  }
  if (scenario_path.empty() || seeds < 1 || seeds > 1000) {
    std::cerr << "gvo_accuracy_study: expected a scenario and 1 <= --seeds <= 1000\n";
    return 2;
  }
  try {
    const tools::Scenario base = tools::LoadScenario(scenario_path);
    const fs::path root = out.empty() ? fs::temp_directory_path() / ("gvo_study_" + std::to_string(::getpid())) : fs::path(out);
    fs::create_directories(root);
    const std::vector<tools::Method> methods = {tools::Method::kSpp, tools::Method::kDoppler, tools::Method::kTdcp};
    std::map<std::string, std::map<double, std::vector<double>>> drift;  // method -> length -> per-run means
    std::printf("| run | start | satellites (min/median/max) | method | 25 m (m) | 50 m (m) | 250 m (m) |\n|---|---|---|---|---:|---:|---:|\n");
    for (int k = 0; k < seeds; ++k) {
      tools::Scenario s = base;
      tools::SetScenarioSeed(&s, base.seed + k);
      s.start = base.start + k * step_s;
      const tools::Simulation sim = tools::RunSimulation(s);
      const std::string run = (root / ("run" + std::to_string(k))).string();
      tools::WriteDataset(run + "/dataset", sim);
      std::vector<tools::EstimateFolder> folders;
      for (const auto& m : methods) {
        tools::EstimatorParams params;
        tools::EstimateTiming timing;
        est::TdcpStats stats;
        const auto traj = tools::Estimate(m, run + "/dataset/gnss/obs.rnx", run + "/dataset/gnss/nav.rnx",
                                          s.vehicle.r_rv_inv, params, &timing, &stats);
        tools::WriteEstimate(run + "/" + tools::MethodName(m), traj, params, timing, stats, "obs.rnx", "nav.rnx");
        folders.push_back(tools::ReadEstimateFolder(run + "/" + tools::MethodName(m)));
      }
      tools::EvaluateOptions eo;
      eo.segment_lengths_m = {25.0, 50.0, 250.0};
      const tools::Evaluation ev = tools::Evaluate(tools::LoadTruth(run + "/dataset"), folders, eo);
      tools::WriteEvaluation(run + "/evaluation", ev);
      std::vector<int> nsat;
      for (const auto& e : sim.gnss.obs.epochs) nsat.push_back(static_cast<int>(e.sats.size()));
      std::sort(nsat.begin(), nsat.end());
      for (const auto& m : ev.methods) {
        std::map<double, double> mean;
        for (const auto& d : m.drift) mean[d.length_m] = d.m.count ? d.m.mean : NAN;
        for (auto& [len, v] : mean) drift[m.method][len].push_back(v);
        std::printf("| %d | %s | %d/%d/%d | %s | %.3f | %.3f | %.3f |\n", k, s.start.ToString().c_str(), nsat.front(),
                    nsat[nsat.size() / 2], nsat.back(), m.method.c_str(), mean[25.0], mean[50.0], mean[250.0]);
      }
    }
    std::printf("\nmean over %d runs:\n| method | 25 m (m, %%) | 50 m (m, %%) | 250 m (m, %%) |\n|---|---:|---:|---:|\n", seeds);
    auto avg = [](const std::vector<double>& v) {
      double s = 0;
      int n = 0;
      for (double x : v)
        if (std::isfinite(x)) s += x, ++n;
      return n ? s / n : NAN;
    };
    for (const tools::Method m : methods) {
      const std::string& name = tools::MethodName(m);
      const double a = avg(drift[name][25.0]), b = avg(drift[name][50.0]), c = avg(drift[name][250.0]);
      std::printf("| %s | %.3f (%.2f %%) | %.3f (%.2f %%) | %.3f (%.2f %%) |\n", name.c_str(), a, a / 0.25, b, b / 0.5, c, c / 2.5);
    }
    std::printf("\nDoppler / TDCP at 250 m: %.2f\n", avg(drift["doppler"][250.0]) / avg(drift["tdcp"][250.0]));
    if (out.empty()) fs::remove_all(root);
    return 0;
  } catch (const InputError& e) {
    std::cerr << "gvo_accuracy_study: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gvo_accuracy_study: internal error: " << e.what() << "\n";
    return 1;
  }
}
