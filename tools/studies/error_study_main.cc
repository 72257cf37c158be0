// gvo_error_study: which error source dominates the drift of a set of runs.
// It runs every scenario of a folder (or the given files) end to end, the
// way `gvo run` does, once per variant of the GNSS error budget, and prints
// the pooled segment drift of each method per variant:
//   all              the scenarios as written
//   no_iono          ionosphere off
//   no_multipath     multipath off
//   no_sat_clock     satellite clock residual off
//   no_clock_orbit   satellite clock and orbit residuals off
//   no_clock_orbit_iono
//   noise_only       every error off but thermal noise; the estimators'
//                    atmosphere models off too (the sky has no atmosphere)
//   exact            every error off, models off: the vehicle and estimator floor
//   exact_kinematic  the same on the exact kinematic path (no world, no occlusion)
//   wall_multipath   the scenarios with multipath.wall_alpha 0.3
//   gvo_error_study (FOLDER | SCENARIO.yaml ...) [--variants a,b,...] [--out DIR]
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "sensors/common/error.h"
#include "tools/pipeline/run.h"
#include "tools/config/scenario.h"

namespace fs = std::filesystem;
using namespace gvo;

namespace {

// The estimators of a variant whose sky has no atmosphere: SPP and TDCP without their models.
void ModelsOff(tools::Scenario* s) {
  for (auto& e : s->estimators) {
    if (!e.params_file.empty() || !e.params_yaml.empty())
      throw InputError(e.where + ": the no-atmosphere variants replace estimator parameters; give none here");
    e.params_yaml = "{spp: {troposphere: false, ionosphere: false}, tdcp: {troposphere: false, ionosphere: false}}";
  }
}

bool Apply(const std::string& v, tools::Scenario* s) {
  gnss::EmulatorOptions& o = s->emulator;
  if (v == "all") return true;
  if (v == "no_iono") o.ionosphere.enabled = false;
  else if (v == "no_multipath") o.multipath.enabled = false;
  else if (v == "no_sat_clock") o.satellite_clock.enabled = false;
  else if (v == "no_clock_orbit") o.satellite_clock.enabled = o.orbit.enabled = false;
  else if (v == "no_clock_orbit_iono") o.satellite_clock.enabled = o.orbit.enabled = o.ionosphere.enabled = false;
  else if (v == "noise_only") {
    o.DisableAllErrors();
    o.noise.enabled = true;
    ModelsOff(s);
  } else if (v == "exact") {
    o.DisableAllErrors();
    ModelsOff(s);
  } else if (v == "exact_kinematic") {
    o.DisableAllErrors();
    ModelsOff(s);
    s->dynamics = "kinematic";
  } else if (v == "wall_multipath") {
    o.mp_wall_alpha = 0.3;
  } else {
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> inputs;
  std::string out, variants_arg =
                       "all,no_iono,no_multipath,no_sat_clock,no_clock_orbit,no_clock_orbit_iono,noise_only,exact,"
                       "exact_kinematic,wall_multipath";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::cout << "usage: gvo_error_study (FOLDER | SCENARIO.yaml ...) [--variants a,b,...] [--out DIR]\n"
                   "variants: " << variants_arg << "\n";
      return 0;
    } else if (a == "--variants" && i + 1 < argc) {
      variants_arg = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (!a.empty() && a[0] != '-') {
      inputs.push_back(a);
    } else {
      std::cerr << "gvo_error_study: unexpected argument " << a << "\n";
      return 2;
    }
  }
  try {
    if (inputs.empty()) throw InputError("gvo_error_study: expected a folder or scenario files (see --help)");
    std::vector<tools::Scenario> base;
    for (const auto& in : inputs)
      for (const auto& f : tools::ScenarioFiles(in)) base.push_back(tools::LoadScenario(f));
    std::vector<std::string> variants;
    std::stringstream vs(variants_arg);
    for (std::string v; std::getline(vs, v, ',');) {
      tools::Scenario probe = base.front();
      if (!Apply(v, &probe)) throw InputError("--variants: '" + v + "' is not a variant (see --help)");
      variants.push_back(v);
    }
    const fs::path root = out.empty() ? fs::temp_directory_path() / ("gvo_error_study_" + std::to_string(::getpid()))
                                      : fs::path(out);
    fs::create_directories(root);
    // variant -> label -> length -> every segment's error
    std::map<std::string, std::map<std::string, std::map<double, std::vector<double>>>> pooled;
    std::vector<std::string> labels;
    std::vector<double> lengths;
    for (const auto& v : variants) {
      for (const auto& b : base) {
        tools::Scenario s = b;
        Apply(v, &s);
        const tools::RunFigures f = tools::RunScenario(s, (root / v / s.name).string(), tools::RunOptions{});
        for (const auto& w : f.warnings) std::fprintf(stderr, "gvo_error_study: WARNING: %s %s: %s\n", v.c_str(), s.name.c_str(), w.c_str());
        for (const auto& m : f.methods) {
          if (std::find(labels.begin(), labels.end(), m.label) == labels.end()) labels.push_back(m.label);
          for (const auto& d : m.drift) {
            if (std::find(lengths.begin(), lengths.end(), d.length_m) == lengths.end()) lengths.push_back(d.length_m);
            auto& p = pooled[v][m.label][d.length_m];
            p.insert(p.end(), d.errors_m.begin(), d.errors_m.end());
          }
        }
      }
      std::fprintf(stderr, "gvo_error_study: %s done\n", v.c_str());
    }
    std::sort(lengths.begin(), lengths.end());
    std::printf("Pooled segment drift over %zu scenarios (mean over every segment; m and %% of the length)\n\n",
                base.size());
    std::printf("| variant |");
    for (const auto& l : labels)
      for (double L : lengths) std::printf(" %s %.0f m |", l.c_str(), L);
    std::printf("\n|---|");
    for (size_t i = 0; i < labels.size() * lengths.size(); ++i) std::printf("---:|");
    std::printf("\n");
    for (const auto& v : variants) {
      std::printf("| %s |", v.c_str());
      for (const auto& l : labels)
        for (double L : lengths) {
          const auto& e = pooled[v][l][L];
          if (e.empty()) {
            std::printf(" - |");
            continue;
          }
          double sum = 0;
          for (double x : e) sum += x;
          std::printf(" %.3f (%.2f %%) |", sum / e.size(), 100.0 * sum / e.size() / L);
        }
      std::printf("\n");
    }
    std::fprintf(stderr, "gvo_error_study: runs kept in %s\n", root.string().c_str());
    return 0;
  } catch (const InputError& e) {
    std::cerr << "gvo_error_study: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gvo_error_study: internal error: " << e.what() << "\n";
    return 1;
  }
}
