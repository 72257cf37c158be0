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
// and, to take a receiver profile apart (the profile's parts one at a time):
//   no_fading        the tracking model's C/N0 fading off (shadowing in distance)
//   no_motion_loss   the loop's deficit and lock hazard while moving off
//   no_tracking      the whole tracking model off (fading, lock losses, pull-in,
//                    half cycles, slips, ADR resets, duty cycling)
//   no_pull_in       a fresh lock's carrier error off
//   no_nlos          reflected-only reception off (a blocked satellite is lost)
//   no_wall_mp       the building-face multipath off (mp_wall_alpha 0)
//   no_body_mp       the multipath of scatterers on the vehicle off
//   open_sky_cn0     the C/N0 of a patch antenna in open sky (45 / 30 dB-Hz
//                    at the zenith / horizon), no fading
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
  } else if (v == "no_fading") {
    o.tracking.fading_sigma_db = 0.0;
  } else if (v == "no_motion_loss") {
    o.tracking.motion_loss_db = o.tracking.motion_lock_loss_hz = 0.0;
  } else if (v == "no_tracking") {
    o.tracking.enabled = false;
  } else if (v == "no_pull_in") {
    o.tracking.pull_in_sigma_mps = 0.0;
  } else if (v == "no_nlos") {
    o.nlos.enabled = false;
  } else if (v == "no_wall_mp") {
    o.mp_wall_alpha = 0.0;
  } else if (v == "no_body_mp") {
    o.mp_body_alpha = 0.0;
  } else if (v == "open_sky_cn0") {
    o.cn0_zenith_dbhz = 45.0;
    o.cn0_horizon_dbhz = 30.0;
    o.tracking.fading_sigma_db = 0.0;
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
  const std::string receiver_variants =
      "no_fading,no_motion_loss,no_tracking,no_pull_in,no_nlos,no_wall_mp,no_body_mp,open_sky_cn0";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::cout << "usage: gvo_error_study (FOLDER | SCENARIO.yaml ...) [--variants a,b,...] [--out DIR]\n"
                   "variants: " << variants_arg << "\n"
                   "receiver-profile variants: " << receiver_variants << "\n";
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
