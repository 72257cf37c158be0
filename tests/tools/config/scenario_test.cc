#include "tools/config/scenario.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "sim/path_trajectory.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

Scenario Parse(const std::string& text) { return ParseScenario(text, "test.yaml", "/base"); }

// Expects ParseScenario(text) to throw an InputError whose message starts with
// `prefix` ("test.yaml:LINE: key.path: ") and holds every one of `parts`.
void ExpectError(const std::string& text, const std::string& prefix, std::initializer_list<std::string> parts = {}) {
  SCOPED_TRACE(text);
  try {
    Parse(text);
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << "expected the prefix '" << prefix << "' in: " << what;
    for (const auto& part : parts) EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Scenario, TheDefaultScenarioFileParses) {
  const std::string path = GVO_SOURCE_DIR "/scenarios/default.yaml";
  const Scenario s = LoadScenario(path);
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.file, path);
  EXPECT_EQ(s.hash, Fnv1a64(ReadAll(path)));
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.emulator.seeds.base, 1u);
  EXPECT_NEAR(gnss::RadToDeg(s.origin.lat_rad), 43.782, 1e-12);
  EXPECT_NEAR(gnss::RadToDeg(s.origin.lon_rad), -79.466, 1e-12);
  EXPECT_EQ(s.origin.h_m, 150.0);
  EXPECT_EQ(s.vehicle.r_rv_inv, Eigen::Vector3d(0.60, 0.0, 0.52));
  EXPECT_EQ(s.path.type, sim::PathOptions::Type::kWaypoints);
  ASSERT_EQ(s.path.waypoints.size(), 7u);
  EXPECT_EQ(s.path.waypoints[1], Eigen::Vector3d(60, 0, 0));
  EXPECT_EQ(s.path.waypoints[6], Eigen::Vector3d(45, 33, 0));
  EXPECT_EQ(s.path.speed_mps, 1.0);
  EXPECT_EQ(s.path.turn_radius_m, 3.0);
  EXPECT_EQ(s.path.start_wait_s, 5.0);
  EXPECT_EQ(s.start, gnss::GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0}));
  EXPECT_EQ(s.emulator.interval_s, 1.0);
  EXPECT_TRUE(s.emulator.use_gps);
  EXPECT_TRUE(s.emulator.use_galileo);
  EXPECT_EQ(s.emulator.elevation_mask_deg, 10.0);
  EXPECT_EQ(s.truth_rate_hz, 4.0);
  EXPECT_TRUE(s.nav_file.empty());
  EXPECT_TRUE(s.tle_file.empty());
  EXPECT_TRUE(s.sky_sectors.empty());
  const sim::PathTrajectory trajectory(s.path);
  EXPECT_GT(trajectory.duration_s(), 200.0);
}

// Another seed for a parsed scenario (gvo job, tune, the accuracy study) is the scenario as
// parsed with that seed: every derived stream follows it (emulator, weave, textures).
TEST(Scenario, SetScenarioSeedIsParsingWithThatSeed) {
  const std::string text =
      "name: s\nseed: 1\npath:\n  waypoints: [[0, 0], [50, 0], [50, 50]]\n  turn_radius_m: 10\n"
      "  weave: {rms_m: 0.2}\nvehicle: {dynamics: kinematic}\ncamera: {enabled: true}\n";
  Scenario a = Parse(text);
  std::string seven = text;
  seven.replace(seven.find("seed: 1"), 7, "seed: 7");
  const Scenario b = Parse(seven);
  EXPECT_NE(a.path.weave.seed, b.path.weave.seed);
  EXPECT_NE(a.world.texture_seed, b.world.texture_seed);
  SetScenarioSeed(&a, 7);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.emulator.seeds.base, b.emulator.seeds.base);
  EXPECT_EQ(a.path.weave.seed, b.path.weave.seed);
  EXPECT_EQ(a.world.texture_seed, b.world.texture_seed);
}

TEST(Scenario, EveryShippedScenarioParses) {
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(std::string(GVO_SOURCE_DIR) + "/scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    EXPECT_NO_THROW(LoadScenario(e.path().string())) << e.path();
  }
  EXPECT_GE(n, 16);
}

TEST(Scenario, AnEmptyScenarioKeepsEveryDefault) {
  const Scenario s = Parse("# nothing but a comment\n");
  const Scenario d;
  const gnss::EmulatorOptions e;
  EXPECT_EQ(s.name, d.name);
  EXPECT_EQ(s.seed, d.seed);
  EXPECT_EQ(s.start, d.start);
  EXPECT_EQ(s.vehicle.r_rv_inv, d.vehicle.r_rv_inv);
  EXPECT_EQ(s.path.waypoints, d.path.waypoints);
  EXPECT_EQ(s.truth_rate_hz, d.truth_rate_hz);
  EXPECT_EQ(s.emulator.interval_s, e.interval_s);
  EXPECT_EQ(s.emulator.mp_code_sigma_m, e.mp_code_sigma_m);
  EXPECT_TRUE(s.emulator.orbit.enabled);
  EXPECT_TRUE(s.emulator.seeds.overrides.empty());
  EXPECT_EQ(s.hash, Fnv1a64("# nothing but a comment\n"));
  EXPECT_NE(s.hash, Parse("# another comment\n").hash);
}

TEST(Scenario, EveryKeyReachesTheScenario) {
  const std::string text = R"(name: every-key
seed: 42
world:
  origin: {lat_deg: -33.5, lon_deg: 151.25, h_m: 25.5}
vehicle:
  lever_arm_m: [0.1, -0.2, 1.5]
path:
  type: waypoints
  waypoints: [[0, 0], [10, 0, 2], [10, 10, 4.5]]
  speed_mps: 2.5
  accel_mps2: 0.75
  turn_radius_m: 4
  start_wait_s: 12
  end_wait_s: 7
  duration_s: 600
  heading_deg: -45
  poses_file: poses/run1.csv
gnss:
  start: "2021-02-28 23:59:30.5"
  nav_file: nav/brdc.rnx
  tle_file: /abs/tle.txt
  interval_s: 0.5
  elevation_mask_deg: 15
  constellations: [galileo]
  errors:
    all_enabled: false
    receiver_clock: {enabled: true, scale: 2, h0: 1e-19, hm2: 3e-21, initial_bias_max_s: 1e-4,
                     initial_drift_sigma: 2e-8, millisecond_jumps: true}
    orbit: {enabled: true, scale: 0.5, radial_sigma_m: 0.1, along_sigma_m: 0.2, cross_sigma_m: 0.3}
    satellite_clock: {scale: 3, sigma_m: 0.7}
    troposphere: {enabled: true, wet_residual_sigma_m: 0.05}
    ionosphere: {enabled: true, residual_fraction: 0.25, residual_sat_fraction: 0.05}
    multipath: {enabled: true, code_sigma_m: 1.2, phase_alpha: 0.5, elevation_scale_deg: 15,
                reflector_height_m: 2.5, period_min_s: 30, period_max_s: 200}
    noise: {enabled: true, cn0_zenith_dbhz: 50, cn0_horizon_dbhz: 30, cn0_sigma_db: 2,
            dll_bandwidth_hz: 1, correlator_spacing_chips: 0.2, pll_bandwidth_hz: 15,
            fll_bandwidth_hz: 5, integration_time_s: 0.01}
    cycle_slips: {enabled: true, per_hour: 2, weak_cn0_dbhz: 34, min_cn0_dbhz: 26}
  occlusion:
    sectors:
      - {az_min_deg: 350, az_max_deg: 20, el_max_deg: 40}
      - {az_min_deg: 90, az_max_deg: 180, el_max_deg: 90}
  dropouts:
    - {start_s: 60, duration_s: 10, keep: 3}
    - {start_s: 120, duration_s: 5}
  seeds: {noise: 7, ambiguity: 18446744073709551615}
truth:
  rate_hz: 10
)";
  const Scenario s = ParseScenario(text, "/data/s/every.yaml", "/data/s");
  EXPECT_EQ(s.name, "every-key");
  EXPECT_EQ(s.file, "/data/s/every.yaml");
  EXPECT_EQ(s.hash, Fnv1a64(text));
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.emulator.seeds.base, 42u);
  EXPECT_NEAR(gnss::RadToDeg(s.origin.lat_rad), -33.5, 1e-12);
  EXPECT_NEAR(gnss::RadToDeg(s.origin.lon_rad), 151.25, 1e-12);
  EXPECT_EQ(s.origin.h_m, 25.5);
  EXPECT_EQ(s.vehicle.r_rv_inv, Eigen::Vector3d(0.1, -0.2, 1.5));
  // path
  const sim::PathOptions& p = s.path;
  EXPECT_EQ(p.type, sim::PathOptions::Type::kWaypoints);
  ASSERT_EQ(p.waypoints.size(), 3u);
  EXPECT_EQ(p.waypoints[0], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(p.waypoints[1], Eigen::Vector3d(10, 0, 2));
  EXPECT_EQ(p.waypoints[2], Eigen::Vector3d(10, 10, 4.5));
  EXPECT_EQ(p.speed_mps, 2.5);
  EXPECT_EQ(p.accel_mps2, 0.75);
  EXPECT_EQ(p.turn_radius_m, 4.0);
  EXPECT_EQ(p.start_wait_s, 12.0);
  EXPECT_EQ(p.end_wait_s, 7.0);
  EXPECT_EQ(p.static_duration_s, 600.0);
  EXPECT_EQ(p.static_heading_deg, -45.0);
  EXPECT_EQ(p.poses_file, "/data/s/poses/run1.csv");  // relative to the scenario's folder
  // gnss
  EXPECT_EQ(s.start, gnss::GpsTime::FromCalendar({2021, 2, 28, 23, 59, 30.5}));
  EXPECT_EQ(s.nav_file, "/data/s/nav/brdc.rnx");
  EXPECT_EQ(s.tle_file, "/abs/tle.txt");  // absolute paths stay
  const gnss::EmulatorOptions& o = s.emulator;
  EXPECT_EQ(o.interval_s, 0.5);
  EXPECT_EQ(o.elevation_mask_deg, 15.0);
  EXPECT_FALSE(o.use_gps);
  EXPECT_TRUE(o.use_galileo);
  EXPECT_TRUE(o.receiver_clock.enabled);
  EXPECT_EQ(o.receiver_clock.scale, 2.0);
  EXPECT_EQ(o.clock.h0, 1e-19);
  EXPECT_EQ(o.clock.hm2, 3e-21);
  EXPECT_EQ(o.clock.initial_bias_max_s, 1e-4);
  EXPECT_EQ(o.clock.initial_drift_sigma, 2e-8);
  EXPECT_TRUE(o.clock.millisecond_jumps);
  EXPECT_TRUE(o.orbit.enabled);
  EXPECT_EQ(o.orbit.scale, 0.5);
  EXPECT_EQ(o.orbit_radial_sigma_m, 0.1);
  EXPECT_EQ(o.orbit_along_sigma_m, 0.2);
  EXPECT_EQ(o.orbit_cross_sigma_m, 0.3);
  // all_enabled: false turned satellite_clock off; a scale alone does not turn it back on
  EXPECT_FALSE(o.satellite_clock.enabled);
  EXPECT_EQ(o.satellite_clock.scale, 3.0);
  EXPECT_EQ(o.satellite_clock.Factor(), 0.0);
  EXPECT_EQ(o.sat_clock_sigma_m, 0.7);
  EXPECT_TRUE(o.troposphere.enabled);
  EXPECT_EQ(o.tropo_wet_residual_sigma_m, 0.05);
  EXPECT_TRUE(o.ionosphere.enabled);
  EXPECT_EQ(o.iono_residual_fraction, 0.25);
  EXPECT_EQ(o.iono_residual_sat_fraction, 0.05);
  EXPECT_TRUE(o.multipath.enabled);
  EXPECT_EQ(o.mp_code_sigma_m, 1.2);
  EXPECT_EQ(o.mp_phase_alpha, 0.5);
  EXPECT_EQ(o.mp_elevation_scale_deg, 15.0);
  EXPECT_EQ(o.mp_reflector_height_m, 2.5);
  EXPECT_EQ(o.mp_period_min_s, 30.0);
  EXPECT_EQ(o.mp_period_max_s, 200.0);
  EXPECT_TRUE(o.noise.enabled);
  EXPECT_EQ(o.cn0_zenith_dbhz, 50.0);
  EXPECT_EQ(o.cn0_horizon_dbhz, 30.0);
  EXPECT_EQ(o.cn0_sigma_db, 2.0);
  EXPECT_EQ(o.dll_bandwidth_hz, 1.0);
  EXPECT_EQ(o.correlator_spacing_chips, 0.2);
  EXPECT_EQ(o.pll_bandwidth_hz, 15.0);
  EXPECT_EQ(o.fll_bandwidth_hz, 5.0);
  EXPECT_EQ(o.integration_time_s, 0.01);
  EXPECT_TRUE(o.cycle_slips.enabled);
  EXPECT_EQ(o.slips_per_hour, 2.0);
  EXPECT_EQ(o.weak_cn0_dbhz, 34.0);
  EXPECT_EQ(o.min_cn0_dbhz, 26.0);
  ASSERT_EQ(s.sky_sectors.size(), 2u);
  EXPECT_EQ(s.sky_sectors[0].az_min_deg, 350.0);
  EXPECT_EQ(s.sky_sectors[0].az_max_deg, 20.0);
  EXPECT_EQ(s.sky_sectors[0].el_max_deg, 40.0);
  EXPECT_EQ(s.sky_sectors[1].az_min_deg, 90.0);
  EXPECT_EQ(s.sky_sectors[1].el_max_deg, 90.0);
  ASSERT_EQ(o.dropouts.size(), 2u);
  EXPECT_EQ(o.dropouts[0].start_s, 60.0);
  EXPECT_EQ(o.dropouts[0].duration_s, 10.0);
  EXPECT_EQ(o.dropouts[0].keep, 3);
  EXPECT_EQ(o.dropouts[1].start_s, 120.0);
  EXPECT_EQ(o.dropouts[1].duration_s, 5.0);
  EXPECT_EQ(o.dropouts[1].keep, gnss::Dropout().keep);
  ASSERT_EQ(o.seeds.overrides.size(), 2u);
  EXPECT_EQ(o.seeds.overrides.at("noise"), 7u);
  EXPECT_EQ(o.seeds.overrides.at("ambiguity"), 18446744073709551615u);
  // an override changes that stream's seed only
  EXPECT_NE(o.seeds.Seed("noise"), DeriveSeed(42, "noise"));
  EXPECT_EQ(o.seeds.Seed("orbit"), DeriveSeed(42, "orbit"));
  EXPECT_EQ(s.truth_rate_hz, 10.0);
}

TEST(Scenario, PathTypesAndErrorSwitches) {
  Scenario s = Parse("path: {type: static, duration_s: 90, heading_deg: 30}\n");
  EXPECT_EQ(s.path.type, sim::PathOptions::Type::kStatic);
  EXPECT_EQ(s.path.static_duration_s, 90.0);
  EXPECT_EQ(s.path.static_heading_deg, 30.0);
  s = Parse("path: {type: poses_file, poses_file: p.csv}\n");
  EXPECT_EQ(s.path.type, sim::PathOptions::Type::kPosesFile);
  EXPECT_EQ(s.path.poses_file, "/base/p.csv");
  s = Parse("gnss: {errors: {all_enabled: false}}\n");
  for (const auto* sw : {&s.emulator.receiver_clock, &s.emulator.orbit, &s.emulator.satellite_clock,
                         &s.emulator.troposphere, &s.emulator.ionosphere, &s.emulator.multipath, &s.emulator.noise,
                         &s.emulator.cycle_slips})
    EXPECT_FALSE(sw->enabled);
  s = Parse("gnss: {errors: {multipath: {enabled: false}, noise: {scale: 0.5}}}\n");
  EXPECT_FALSE(s.emulator.multipath.enabled);
  EXPECT_TRUE(s.emulator.noise.enabled);
  EXPECT_EQ(s.emulator.noise.Factor(), 0.5);
  EXPECT_TRUE(s.emulator.orbit.enabled);
  s = Parse("gnss: {constellations: [gps, gps]}\n");
  EXPECT_TRUE(s.emulator.use_gps);
  EXPECT_FALSE(s.emulator.use_galileo);
  s = Parse("gnss: {start: \"2020-02-29 12:00:00\"}\n");  // a leap day
  EXPECT_EQ(s.start, gnss::GpsTime::FromCalendar({2020, 2, 29, 12, 0, 0.0}));
}

TEST(Scenario, RelativePathsAreResolvedAgainstTheScenarioFolder) {
  const fs::path dir = fs::temp_directory_path() / ("gvo_scenario_test." + std::to_string(::getpid()));
  fs::create_directories(dir / "sub");
  const std::string file = (dir / "sub" / "s.yaml").string();
  std::ofstream(file) << "path: {type: poses_file, poses_file: poses.csv}\n"
                         "gnss: {nav_file: ../nav/brdc.rnx, tle_file: /abs/t.txt}\n";
  const Scenario s = LoadScenario(file);
  EXPECT_EQ(s.path.poses_file, (dir / "sub" / "poses.csv").string());
  EXPECT_EQ(s.nav_file, (dir / "sub" / ".." / "nav" / "brdc.rnx").string());
  EXPECT_EQ(s.tle_file, "/abs/t.txt");
  // without a base folder, paths stay as written
  const Scenario t = ParseScenario("gnss: {nav_file: nav.rnx}\n", "x.yaml", "");
  EXPECT_EQ(t.nav_file, "nav.rnx");
  fs::remove_all(dir);
  // a missing scenario file names itself
  try {
    LoadScenario((dir / "missing.yaml").string());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "missing.yaml").string()), std::string::npos) << e.what();
  }
}

// The "expected one of" list of the map at `yaml` (which holds the unknown key zz_unknown).
std::vector<std::string> ExpectedKeys(const std::string& yaml) {
  try {
    Parse(yaml);
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string tag = "expected one of: ";
    const size_t at = what.find(tag);
    if (what.find("zz_unknown") == std::string::npos || at == std::string::npos) {
      ADD_FAILURE() << yaml << ": " << what;
      return {};
    }
    std::vector<std::string> keys;
    std::stringstream list(what.substr(at + tag.size()));
    for (std::string k; std::getline(list, k, ',');) keys.push_back(k.substr(k.find_first_not_of(' ')));
    return keys;
  }
  ADD_FAILURE() << yaml << ": accepted";
  return {};
}

TEST(Scenario, DocsListEveryKeyTheParserKnows) {
  const std::string doc = ReadAll(GVO_SOURCE_DIR "/docs/scenario.md");
  ASSERT_FALSE(doc.empty());
  std::vector<std::string> maps = {"zz_unknown: 1",
                                   "world: {zz_unknown: 1}",
                                   "world: {origin: {zz_unknown: 1}}",
                                   "vehicle: {zz_unknown: 1}",
                                   "path: {zz_unknown: 1}",
                                   "truth: {zz_unknown: 1}",
                                   "gnss: {zz_unknown: 1}",
                                   "gnss: {errors: {zz_unknown: 1}}",
                                   "gnss: {occlusion: {zz_unknown: 1}}",
                                   "gnss: {occlusion: {sectors: [{zz_unknown: 1}]}}",
                                   "gnss: {dropouts: [{zz_unknown: 1}]}",
                                   "gnss: {seeds: {zz_unknown: 1}}",
                                   "gnss: {tracking: {zz_unknown: 1}}",
                                   "gnss: {cabin: {zz_unknown: 1}}",
                                   "world: {terrain: {zz_unknown: 1}}",
                                   "world: {patches: [{min_m: [0, 0], max_m: [1, 1], zz_unknown: 1}]}",
                                   "world: {buildings: [{centre_m: [0, 0], size_m: [1, 1, 1], zz_unknown: 1}]}",
                                   "vehicle: {follower: {zz_unknown: 1}}",
                                   "estimators: [{method: tdcp, zz_unknown: 1}]",
                                   "estimators: [{label: a, command: [x], output: {file: f}, zz_unknown: 1}]",
                                   "estimators: [{label: a, command: [x], output: {file: f, zz_unknown: 1}}]",
                                   "evaluation: {zz_unknown: 1}",
                                   "camera: {zz_unknown: 1}",
                                   "camera: {effects: {zz_unknown: 1}}"};
  for (const char* model : {"receiver_clock", "orbit", "satellite_clock", "troposphere", "ionosphere", "multipath",
                            "noise", "cycle_slips"})
    maps.push_back(std::string("gnss: {errors: {") + model + ": {zz_unknown: 1}}}");
  int keys = 0;
  for (const auto& yaml : maps) {
    for (const auto& key : ExpectedKeys(yaml)) {
      ++keys;
      // written `key`, `a.key`, `key.b` or `a.key.b` in the tables
      bool found = false;
      for (size_t at = doc.find(key); at != std::string::npos && !found; at = doc.find(key, at + 1)) {
        const char before = at > 0 ? doc[at - 1] : ' ', after = at + key.size() < doc.size() ? doc[at + key.size()] : ' ';
        found = (before == '`' || before == '.') && (after == '`' || after == '.');
      }
      EXPECT_TRUE(found) << "docs/scenario.md does not document '" << key << "' (from " << yaml << ")";
    }
  }
  EXPECT_GT(keys, 70);
}

TEST(Scenario, TheDocumentedExampleParses) {
  const std::string doc = ReadAll(GVO_SOURCE_DIR "/docs/scenario.md");
  const size_t b = doc.find("```yaml\n");
  ASSERT_NE(b, std::string::npos);
  const size_t e = doc.find("```", b + 8);
  ASSERT_NE(e, std::string::npos);
  const Scenario s = Parse(doc.substr(b + 8, e - b - 8));
  EXPECT_EQ(s.name, "north-wall");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.path.waypoints.size(), 5u);
  EXPECT_EQ(s.emulator.multipath.scale, 2.0);
  EXPECT_FALSE(s.emulator.cycle_slips.enabled);
  EXPECT_EQ(s.sky_sectors.size(), 1u);
  EXPECT_EQ(s.emulator.dropouts.size(), 1u);
  EXPECT_EQ(s.emulator.seeds.overrides.at("noise"), 12u);
  EXPECT_EQ(s.truth_rate_hz, 10.0);
  const sim::PathTrajectory path(s.path);
  EXPECT_GT(path.duration_s(), 0.0);
}

TEST(ScenarioErrors, YamlSyntaxErrorsGiveTheLine) {
  ExpectError("name: x\npath: [1, 2\nseed: 3\n", "test.yaml:3: YAML syntax error");
  ExpectError("name: x\npath:\n  speed_mps: 1\n bad: 2\n", "test.yaml:4: YAML syntax error");
  ExpectError("name: x\n---\nseed: 2\n", "test.yaml:2: expected one YAML document");
  // yaml-cpp reads a stray ',' before the first key as an empty document, which would
  // silently turn the whole file into the defaults
  ExpectError(",\nname: x\nseed: 5\n", "test.yaml:1: expected one YAML document");
  ExpectError("name: x\nseed: 5\n,\n", "test.yaml:3: YAML syntax error");
  ExpectError("[1, 2]\n", "test.yaml:1: (document): expected a mapping");
}

TEST(ScenarioErrors, UnknownKeysNameTheFileLinePathAndTheExpectedKeys) {
  ExpectError("name: a\nbogus: 1\n", "test.yaml:2: bogus: unknown key; expected one of: ",
              {"name, seed, world, vehicle, path, gnss, truth"});
  ExpectError("world:\n  origin:\n    lat_deg: 1\n    lat: 2\n", "test.yaml:4: world.origin.lat: unknown key",
              {"lat_deg, lon_deg, h_m"});
  ExpectError("world:\n  centre: {}\n", "test.yaml:2: world.centre: unknown key", {"origin"});
  ExpectError("vehicle: {lever_arm: [0, 0, 1]}\n", "test.yaml:1: vehicle.lever_arm: unknown key", {"lever_arm_m"});
  ExpectError("gnss:\n  errors:\n    orbit:\n      sigma_m: 1\n", "test.yaml:4: gnss.errors.orbit.sigma_m: unknown key",
              {"enabled, scale, radial_sigma_m, along_sigma_m, cross_sigma_m"});
  ExpectError("gnss:\n  errors:\n    multipth: {}\n", "test.yaml:3: gnss.errors.multipth: unknown key",
              {"all_enabled, receiver_clock, orbit, satellite_clock, troposphere, ionosphere, multipath, noise, "
               "cycle_slips"});
  // keys absent from the file are still listed
  ExpectError("gnss:\n  interval: 1\n", "test.yaml:2: gnss.interval: unknown key",
              {"start, nav_file, tle_file, interval_s, elevation_mask_deg, constellations, receiver_profile, errors, "
               "tracking, phase_windup, nlos, cabin, occlusion, dropouts, seeds"});
  ExpectError("path:\n  speed: 1\n", "test.yaml:2: path.speed: unknown key",
              {"type, waypoints, speed_mps, accel_mps2, turn_radius_m, start_wait_s, end_wait_s, duration_s, "
               "heading_deg, poses_file"});
  ExpectError("truth: {rate: 1}\n", "test.yaml:1: truth.rate: unknown key", {"rate_hz"});
  ExpectError("gnss: {occlusion: {sector: []}}\n", "test.yaml:1: gnss.occlusion.sector: unknown key", {"sectors"});
  ExpectError("seed: 1\nname: a\nseed: 2\n", "test.yaml:3: seed: duplicate key", {"line 1"});
  ExpectError("path:\n  speed_mps: 1\n  speed_mps: 2\n", "test.yaml:3: path.speed_mps: duplicate key", {"line 2"});
}

TEST(ScenarioErrors, WrongTypes) {
  ExpectError("seed: abc\n", "test.yaml:1: seed: expected a non-negative whole number");
  ExpectError("seed: 1.5\n", "test.yaml:1: seed: expected a non-negative whole number");
  ExpectError("seed: 18446744073709551616\n", "test.yaml:1: seed: expected a non-negative whole number");
  ExpectError("name: [a]\n", "test.yaml:1: name: expected a string");
  ExpectError("name: 'a \"quoted\" name'\n", "test.yaml:1: name: expected 1 to 60 printable");
  ExpectError("name: \"\"\n", "test.yaml:1: name: expected 1 to 60 printable");
  ExpectError("world: 5\n", "test.yaml:1: world: expected a mapping");
  ExpectError("path:\n  speed_mps: fast\n", "test.yaml:2: path.speed_mps: expected a number");
  ExpectError("path: {speed_mps: .nan}\n", "test.yaml:1: path.speed_mps: expected a number");
  ExpectError("path: {type: spiral}\n", "test.yaml:1: path.type: 'spiral' is not one of: waypoints, static, poses_file");
  ExpectError("path: {waypoints: [[0, 0]]}\n", "test.yaml:1: path.waypoints: expected a list of at least 2 points");
  ExpectError("path:\n  waypoints:\n    - [0, 0]\n    - [1]\n", "test.yaml:4: path.waypoints: expected a point");
  ExpectError("path:\n  waypoints:\n    - [0, 0]\n    - [1, a]\n", "test.yaml:4: path.waypoints: expected a coordinate");
  ExpectError("path: {type: poses_file}\n", "test.yaml:1: path.poses_file: expected a file of timed poses");
  ExpectError("vehicle:\n  lever_arm_m: [1, 2]\n", "test.yaml:2: vehicle.lever_arm_m: expected a list of 3 numbers");
  ExpectError("vehicle: {lever_arm_m: 1}\n", "test.yaml:1: vehicle.lever_arm_m: expected a list of 3 numbers");
  ExpectError("gnss: {errors: {all_enabled: maybe}}\n", "test.yaml:1: gnss.errors.all_enabled: expected true or false");
  ExpectError("gnss: {errors: {orbit: {enabled: 2}}}\n", "test.yaml:1: gnss.errors.orbit.enabled: expected true or false");
  ExpectError("gnss: {errors: {receiver_clock: {millisecond_jumps: [1]}}}\n",
              "test.yaml:1: gnss.errors.receiver_clock.millisecond_jumps: expected true or false");
  ExpectError("gnss:\n  errors: 3\n", "test.yaml:2: gnss.errors: expected a mapping");
  ExpectError("gnss:\n  dropouts:\n    - {keep: 1.5}\n", "test.yaml:3: gnss.dropouts[0].keep: expected a whole number");
}

TEST(ScenarioErrors, OutOfRangeNumbers) {
  ExpectError("path:\n  speed_mps: 31\n", "test.yaml:2: path.speed_mps: value 31 is out of range [0.001, 30]");
  ExpectError("path: {accel_mps2: 0}\n", "test.yaml:1: path.accel_mps2: value 0 is out of range [0.001, 10]");
  ExpectError("path: {turn_radius_m: -1}\n", "test.yaml:1: path.turn_radius_m: value -1 is out of range");
  ExpectError("path: {start_wait_s: 3601}\n", "test.yaml:1: path.start_wait_s: value 3601 is out of range");
  ExpectError("path: {duration_s: 0}\n", "test.yaml:1: path.duration_s: value 0 is out of range (0, 86400]");
  ExpectError("path: {heading_deg: 400}\n", "test.yaml:1: path.heading_deg: value 400 is out of range [-360, 360]");
  ExpectError("path:\n  waypoints: [[0, 0], [1e6, 0]]\n", "test.yaml:2: path.waypoints: expected a coordinate in metres within +-100 km");
  ExpectError("world:\n  origin: {lat_deg: 90}\n", "test.yaml:2: world.origin.lat_deg: value 90 is out of range [-89, 89]");
  ExpectError("world: {origin: {lon_deg: -181}}\n", "test.yaml:1: world.origin.lon_deg: value -181 is out of range");
  ExpectError("world: {origin: {h_m: 1e4}}\n", "test.yaml:1: world.origin.h_m: value 1e4 is out of range [-500, 9000]");
  ExpectError("vehicle:\n  lever_arm_m:\n    - 0\n    - 11\n    - 0\n", "test.yaml:4: vehicle.lever_arm_m: value 11 is out of range [-10, 10]");
  ExpectError("gnss: {interval_s: 0.01}\n", "test.yaml:1: gnss.interval_s: value 0.01 is out of range [0.05, 60]");
  ExpectError("gnss: {elevation_mask_deg: 61}\n", "test.yaml:1: gnss.elevation_mask_deg: value 61 is out of range");
  ExpectError("gnss:\n  errors:\n    noise:\n      scale: 101\n", "test.yaml:4: gnss.errors.noise.scale: value 101 is out of range [0, 100]");
  ExpectError("gnss: {errors: {multipath: {phase_alpha: 1}}}\n", "test.yaml:1: gnss.errors.multipath.phase_alpha: value 1 is out of range [0, 1)");
  ExpectError("gnss: {errors: {receiver_clock: {h0: 1e-14}}}\n", "test.yaml:1: gnss.errors.receiver_clock.h0: value 1e-14 is out of range");
  ExpectError("gnss: {errors: {noise: {integration_time_s: 0.1}}}\n", "test.yaml:1: gnss.errors.noise.integration_time_s: value 0.1 is out of range");
  ExpectError("truth: {rate_hz: 0}\n", "test.yaml:1: truth.rate_hz: value 0 is out of range [0.1, 1000]");
  // ranges that join two keys are checked after parsing, naming the section
  ExpectError("gnss: {errors: {noise: {cn0_zenith_dbhz: 40, cn0_horizon_dbhz: 45}}}\n", "test.yaml:1: gnss.errors.noise.cn0_zenith_dbhz: expected at least cn0_horizon_dbhz");
  ExpectError("gnss: {errors: {cycle_slips: {weak_cn0_dbhz: 30, min_cn0_dbhz: 31}}}\n", "test.yaml:1: gnss.errors.cycle_slips.min_cn0_dbhz: expected at most weak_cn0_dbhz");
  ExpectError("gnss: {errors: {multipath: {period_min_s: 100, period_max_s: 50}}}\n", "test.yaml:1: gnss.errors.multipath.period_max_s: expected at least period_min_s");
}

TEST(ScenarioErrors, BadStartTimes) {
  for (const std::string bad : {"2020-13-01 00:00:00", "2020-02-30 12:00:00", "2021-02-29 12:00:00", "2020-04-31 00:00:00",
                                "2020-12-01 24:00:00", "2020-12-01 14:60:00", "2020-12-01 14:00:60",
                                "2020-12-01 14:00:nan", "1989-12-31 23:59:59", "2101-01-01 00:00:00", "2020-12-01",
                                "yesterday", "2020-12-01 14:00:00 GPST", "2020-12-01T14:00:00"}) {
    ExpectError("name: t\ngnss:\n  start: \"" + bad + "\"\n", "test.yaml:3: gnss.start: expected a GPS time 'YYYY-MM-DD hh:mm:ss'",
                {"'" + bad + "'"});
  }
  ExpectError("gnss: {start: [2020, 12, 1]}\n", "test.yaml:1: gnss.start: expected a string");
}

TEST(ScenarioErrors, BadConstellations) {
  ExpectError("gnss:\n  constellations: [gps,\n    glonass]\n", "test.yaml:3: gnss.constellations: 'glonass' is not one of: gps, galileo");
  ExpectError("gnss: {constellations: []}\n", "test.yaml:1: gnss.constellations: expected a non-empty list of gps, galileo");
  ExpectError("gnss: {constellations: gps}\n", "test.yaml:1: gnss.constellations: expected a non-empty list");
  ExpectError("gnss: {constellations: [[gps]]}\n", "test.yaml:1: gnss.constellations: '' is not one of");
}

TEST(ScenarioErrors, BadSkySectors) {
  const std::string head = "gnss:\n  occlusion:\n    sectors:\n      - {az_min_deg: 10, az_max_deg: 20}\n";
  ExpectError(head + "      - {az_min_deg: 400}\n", "test.yaml:5: gnss.occlusion.sectors[1].az_min_deg: value 400 is out of range [0, 360]");
  ExpectError(head + "      - {el_max_deg: 91}\n", "test.yaml:5: gnss.occlusion.sectors[1].el_max_deg: value 91 is out of range [-5, 90]");
  ExpectError(head + "      - {az_min_deg: 1, el_deg: 3}\n", "test.yaml:5: gnss.occlusion.sectors[1].el_deg: unknown key",
              {"az_min_deg, az_max_deg, el_max_deg"});
  ExpectError(head + "      - 45\n", "test.yaml:5: gnss.occlusion.sectors[1]: expected a mapping");
  ExpectError("gnss: {occlusion: {sectors: 5}}\n", "test.yaml:1: gnss.occlusion.sectors: expected a list of sectors");
  ExpectError("gnss: {occlusion: 5}\n", "test.yaml:1: gnss.occlusion: expected a mapping");
}

TEST(ScenarioErrors, BadDropouts) {
  ExpectError("gnss:\n  dropouts:\n    - {start_s: 1, keep: 65}\n", "test.yaml:3: gnss.dropouts[0].keep: value 65 is out of range [0, 64]");
  ExpectError("gnss:\n  dropouts:\n    - {start_s: 1}\n    - {duration_s: 0}\n", "test.yaml:4: gnss.dropouts[1].duration_s: value 0 is out of range");
  ExpectError("gnss:\n  dropouts:\n    - {start_s: -1}\n", "test.yaml:3: gnss.dropouts[0].start_s: value -1 is out of range [0, 86400]");
  ExpectError("gnss:\n  dropouts:\n    - {start: 1}\n", "test.yaml:3: gnss.dropouts[0].start: unknown key", {"start_s, duration_s, keep"});
  ExpectError("gnss: {dropouts: {start_s: 1}}\n", "test.yaml:1: gnss.dropouts: expected a list of dropouts");
}

TEST(ScenarioErrors, UnknownReceiverProfileNamesTheKeyAndTheChoices) {
  ExpectError("seed: 3\ngnss:\n  receiver_profile: m8t\n", "test.yaml:3: gnss.receiver_profile: ",
              {"'m8t' is not one of: survey, ublox, phone"});
  ExpectError("gnss:\n  tracking: {half_cycle_rate: 0}\n", "test.yaml:2: gnss.tracking.half_cycle_rate: ",
              {"out of range"});
}

TEST(Scenario, ReceiverProfilesSetDefaultsThatKeysOverride) {
  const Scenario d = Parse("gnss: {receiver_profile: survey}\n");
  EXPECT_EQ(d.receiver_profile, "survey");
  EXPECT_FALSE(d.emulator.tracking.enabled);
  EXPECT_EQ(d.emulator.cn0_zenith_dbhz, gnss::EmulatorOptions().cn0_zenith_dbhz);
  const Scenario u = Parse("gnss: {receiver_profile: ublox, tracking: {half_cycle_rate: 0.3}}\n");
  EXPECT_EQ(u.receiver_profile, "ublox");
  EXPECT_TRUE(u.emulator.tracking.enabled);
  EXPECT_TRUE(u.emulator.tracking.half_cycle);
  EXPECT_EQ(u.emulator.tracking.half_cycle_rate, 0.3);
  EXPECT_EQ(u.emulator.cn0_zenith_dbhz, 40.0);  // from the profile
  EXPECT_EQ(u.emulator.tracking.phase_min_cn0_dbhz, 25.0);
  EXPECT_TRUE(u.emulator.nlos.switch_keeps_lock);
  const Scenario p = Parse("gnss:\n  receiver_profile: phone\n  errors: {noise: {cn0_zenith_dbhz: 40}}\n"
                           "  seeds: {clock_jumps: 5}\n");
  EXPECT_GT(p.emulator.tracking.adr_reset_rate, 0.0);
  EXPECT_EQ(p.emulator.cn0_zenith_dbhz, 40.0);
  EXPECT_EQ(p.emulator.seeds.overrides.at("clock_jumps"), 5u);
  // the phone's cabin, and the campus scenarios' way of taking it off (the phone on a UGV's deck)
  EXPECT_TRUE(p.emulator.cabin.enabled());
  EXPECT_EQ(p.emulator.cabin.roof_loss_db, 30.0);
  const Scenario deck = Parse("gnss: {receiver_profile: phone, cabin: {roof_loss_db: 0, glass_loss_db: 0}}\n");
  EXPECT_FALSE(deck.emulator.cabin.enabled());
  EXPECT_FALSE(Parse("gnss: {receiver_profile: ublox}\n").emulator.cabin.enabled());
  ExpectError("gnss: {cabin: {roof_loss_db: -1}}\n", "test.yaml:1: gnss.cabin.roof_loss_db: ", {"[0, 60]"});
  // all_enabled: false gives an exact receiver, tracking model included, unless it is switched back on
  EXPECT_FALSE(Parse("gnss: {receiver_profile: ublox, errors: {all_enabled: false}}\n").emulator.tracking.enabled);
  EXPECT_TRUE(Parse("gnss: {receiver_profile: ublox, errors: {all_enabled: false}, tracking: {enabled: true}}\n")
                  .emulator.tracking.enabled);
}

TEST(Scenario, TruthModelsAndClockClasses) {
  // survey: the legacy truth and the free-running TCXO
  const gnss::EmulatorOptions d = Parse("gnss: {receiver_profile: survey}\n").emulator;
  EXPECT_EQ(d.tropo_truth, gnss::TropoTruth::kUnb3mNiell);
  EXPECT_EQ(d.iono_truth, gnss::IonoTruth::kKlobuchar);
  EXPECT_EQ(d.orbit_truth, gnss::OrbitTruth::kNearestSet);
  EXPECT_EQ(d.clock.clock_class, gnss::ClockClass::kTcxo);
  EXPECT_FALSE(d.clock.millisecond_jumps);
  // ublox: the independent truth and 1 ms jumps; phone: the free TCXO
  const gnss::EmulatorOptions u = Parse("gnss: {receiver_profile: ublox}\n").emulator;
  EXPECT_EQ(u.tropo_truth, gnss::TropoTruth::kSaastamoinenGmf);
  EXPECT_EQ(u.iono_truth, gnss::IonoTruth::kTecField);
  EXPECT_EQ(u.orbit_truth, gnss::OrbitTruth::kBlend);
  EXPECT_EQ(u.clock.clock_class, gnss::ClockClass::kTcxoJumps);
  EXPECT_TRUE(u.clock.millisecond_jumps);
  EXPECT_EQ(Parse("gnss: {receiver_profile: phone}\n").emulator.clock.clock_class, gnss::ClockClass::kTcxo);
  // keys override the profile; the class sets h0 and hm2 before they are read
  const gnss::EmulatorOptions k = Parse(
      "gnss:\n  receiver_profile: ublox\n  errors:\n"
      "    receiver_clock: {class: ocxo, hm2: 1e-24, steering_time_constant_s: 12}\n"
      "    orbit: {truth: nearest_set}\n"
      "    troposphere: {truth: unb3m_niell, relative_humidity: 0.4}\n"
      "    ionosphere: {truth: tec_field, vtec_day_tecu: 30, vtec_night_tecu: 6, peak_local_time_h: 15,\n"
      "                 shell_height_km: 450, tid_fraction: 0.1}\n"
      "  seeds: {tec_waves: 4}\n").emulator;
  EXPECT_EQ(k.clock.clock_class, gnss::ClockClass::kOcxo);
  EXPECT_EQ(k.clock.h0, 2e-25);
  EXPECT_EQ(k.clock.hm2, 1e-24);
  EXPECT_FALSE(k.clock.millisecond_jumps);
  EXPECT_EQ(k.clock.steering_time_constant_s, 12.0);
  EXPECT_EQ(k.orbit_truth, gnss::OrbitTruth::kNearestSet);
  EXPECT_EQ(k.tropo_truth, gnss::TropoTruth::kUnb3mNiell);
  EXPECT_EQ(k.tropo_relative_humidity, 0.4);
  EXPECT_EQ(k.tec_field.vtec_day_tecu, 30.0);
  EXPECT_EQ(k.tec_field.vtec_night_tecu, 6.0);
  EXPECT_EQ(k.tec_field.peak_local_time_h, 15.0);
  EXPECT_EQ(k.tec_field.shell_height_m, 450e3);
  EXPECT_EQ(k.tec_field.tid_fraction, 0.1);
  EXPECT_EQ(k.seeds.overrides.at("tec_waves"), 4u);
}

TEST(ScenarioErrors, TruthModelsAndClockClassesNameTheKey) {
  ExpectError("gnss:\n  errors:\n    receiver_clock: {class: rubidium}\n", "test.yaml:3: gnss.errors.receiver_clock.class: ",
              {"'rubidium' is not one of: tcxo, ocxo, tcxo_steered, tcxo_jumps"});
  ExpectError("gnss:\n  errors:\n    troposphere: {truth: gpt2}\n", "test.yaml:3: gnss.errors.troposphere.truth: ",
              {"is not one of: unb3m_niell, saastamoinen_gmf"});
  ExpectError("gnss:\n  errors:\n    ionosphere: {truth: nequick}\n", "test.yaml:3: gnss.errors.ionosphere.truth: ",
              {"is not one of: klobuchar, tec_field"});
  ExpectError("gnss:\n  errors:\n    orbit: {truth: sp3}\n", "test.yaml:3: gnss.errors.orbit.truth: ",
              {"is not one of: nearest_set, blend"});
  ExpectError("gnss:\n  errors:\n    ionosphere: {shell_height_km: 50}\n",
              "test.yaml:3: gnss.errors.ionosphere.shell_height_km: value 50 is out of range [100, 1000]");
  ExpectError("gnss:\n  errors:\n    troposphere: {relative_humidity: 1.5}\n",
              "test.yaml:3: gnss.errors.troposphere.relative_humidity: value 1.5 is out of range [0, 1]");
  ExpectError("gnss:\n  errors:\n    receiver_clock: {steering_time_constant_s: 0.5}\n",
              "test.yaml:3: gnss.errors.receiver_clock.steering_time_constant_s: value 0.5 is out of range [1, 86400]");
  // joined checks name the later key, at its line
  ExpectError("gnss:\n  errors:\n    ionosphere: {truth: tec_field, vtec_day_tecu: 5, vtec_night_tecu: 8}\n",
              "test.yaml:3: gnss.errors.ionosphere.vtec_night_tecu: ", {"expected at most vtec_day_tecu"});
  ExpectError("gnss:\n  errors:\n    receiver_clock: {class: tcxo_steered, millisecond_jumps: true}\n",
              "test.yaml:3: gnss.errors.receiver_clock.millisecond_jumps: ",
              {"millisecond_jumps cannot be combined with class tcxo_steered"});
}

TEST(ScenarioErrors, BadSeedOverrides) {
  ExpectError("gnss:\n  seeds:\n    noise: -1\n", "test.yaml:3: gnss.seeds.noise: expected a non-negative whole number (a seed)");
  ExpectError("gnss:\n  seeds:\n    orbit: 1.5\n", "test.yaml:3: gnss.seeds.orbit: expected a non-negative whole number");
  ExpectError("gnss:\n  seeds:\n    ambiguity: 18446744073709551616\n", "test.yaml:3: gnss.seeds.ambiguity: expected a non-negative");
  ExpectError("gnss:\n  seeds:\n    noise: 1\n    nosie: 2\n", "test.yaml:4: gnss.seeds.nosie: unknown key; expected one of: ",
              {"receiver_clock, orbit, satellite_clock, troposphere, ionosphere, multipath, noise, cycle_slips, "
               "ambiguity"});
  ExpectError("gnss: {seeds: [1, 2]}\n", "test.yaml:1: gnss.seeds: expected a mapping");
}

}  // namespace
}  // namespace gvo::tools

namespace gvo::tools {
namespace {

// camera.profile sets the camera as a whole and the baseline; the keys after it override it
TEST(Scenario, CameraProfileThenItsOverrides) {
  const Scenario ideal = Parse("name: x\n");
  EXPECT_EQ(ideal.camera_profile, "ideal");
  EXPECT_DOUBLE_EQ(ideal.vehicle.camera_baseline_m, 0.24);
  EXPECT_FALSE(ideal.camera.effects.Any());
  const Scenario k = Parse("camera: {profile: kitti, width_px: 640, effects: {exposure: false}}\n");
  EXPECT_EQ(k.camera_profile, "kitti");
  EXPECT_EQ(k.camera.width_px, 640);   // overridden
  EXPECT_EQ(k.camera.height_px, 376);  // the profile's
  EXPECT_DOUBLE_EQ(k.camera.rate_hz, 10.0);
  EXPECT_TRUE(k.camera.effects.noise);
  EXPECT_FALSE(k.camera.effects.exposure);
  EXPECT_NEAR(k.vehicle.camera_baseline_m, 0.537, 1e-3);
  ExpectError("camera:\n  profile: bumblebee\n", "test.yaml:2: camera.profile: 'bumblebee' is not one of: ideal, xb3, kitti");
}

}  // namespace
}  // namespace gvo::tools
