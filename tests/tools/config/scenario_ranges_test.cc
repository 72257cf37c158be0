// The ranges of the sim, camera and evaluation options, stated once in each struct's Check
// (sim/*.h, sensors/camera/*.h, tools/eval/evaluate.h): the scenario reader reads the types and
// reports the first violation as "FILE:LINE: SECTION.KEY: MESSAGE" at the key's line.
#include "tools/config/scenario.h"

#include <string>

#include <gtest/gtest.h>

#include "sensors/common/error.h"

namespace gvo::tools {
namespace {

void ExpectExactError(const std::string& text, const std::string& message) {
  SCOPED_TRACE(text);
  try {
    ParseScenario(text, "test.yaml", "/base");
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(ScenarioRanges, PathWorldVehicleCameraAndEvaluationNameTheKeyAtItsLine) {
  ExpectExactError("path:\n  weave:\n    wavelength_min_m: 50\n    wavelength_max_m: 40\n",
                   "test.yaml:4: path.weave.wavelength_max_m: expected at least wavelength_min_m");
  ExpectExactError("path: {weave: {components: 65}}\n", "test.yaml:1: path.weave.components: value 65 is out of range [1, 64]");
  ExpectExactError("path:\n  stops:\n    - {waypoint: 2}\n    - {waypoint: 4, wait_s: 1}\n",
                   "test.yaml:4: path.stops[1].waypoint: value 4 is not an interior waypoint (1 to 3, the number of waypoints - 2)");
  ExpectExactError("path:\n  stops:\n    - {waypoint: 1, wait_s: 4000}\n",
                   "test.yaml:3: path.stops[0].wait_s: value 4000 is out of range [0, 3600]");
  ExpectExactError("world:\n  tile_m: 1\n", "test.yaml:2: world.tile_m: value 1 is out of range [2, 500]");
  ExpectExactError("world:\n  urban: {height_min_m: 50, height_max_m: 40}\n",
                   "test.yaml:2: world.urban.height_max_m: expected at least height_min_m");
  ExpectExactError("world:\n  terrain:\n    cell_m: 0.1\n", "test.yaml:3: world.terrain.cell_m: value 0.1 is out of range [0.25, inf)");
  ExpectExactError("world:\n  tile_m: 20\n  terrain: {cell_m: 30}\n", "test.yaml:3: world.terrain.cell_m: expected at most tile_m");
  ExpectExactError("world:\n  min_m: [0, 0]\n  max_m: [5, 50]\n",
                   "test.yaml:3: world.max_m: expected the extent max_m - min_m to be 10 m to 5 km on both axes");
  ExpectExactError("world:\n  patches:\n    - {min_m: [0, 0], max_m: [1, 1]}\n    - {min_m: [0, 0], max_m: [1, 0]}\n",
                   "test.yaml:4: world.patches[1].max_m: expected max_m greater than min_m on both axes");
  ExpectExactError("world:\n  buildings:\n    - centre_m: [0, 0]\n      size_m:\n        - 10\n        - 0.2\n        - 5\n",
                   "test.yaml:6: world.buildings[0].size_m: value 0.2 is out of range [0.5, 1000]");
  ExpectExactError("vehicle:\n  mass_kg: 5\n", "test.yaml:2: vehicle.mass_kg: value 5 is out of range [10, 20000]");
  ExpectExactError("vehicle:\n  mass_kg: 100\n  wheel_mass_kg: 25\n",
                   "test.yaml:3: vehicle.wheel_mass_kg: expected the four wheels under 80 % of mass_kg");
  ExpectExactError("vehicle: {wheel_kv: 0}\n", "test.yaml:1: vehicle.wheel_kv: value 0 is out of range (0, inf)");
  ExpectExactError("vehicle: {tip_angle_deg: 90}\n", "test.yaml:1: vehicle.tip_angle_deg: value 90 is out of range (5, 90)");
  ExpectExactError("vehicle: {stuck_after_s: 1}\n", "test.yaml:1: vehicle.stuck_after_s: value 1 is out of range (1, inf)");
  ExpectExactError("vehicle: {physics_dt_s: 0.02}\n", "test.yaml:1: vehicle.physics_dt_s: value 0.02 is out of range [0.0001, 0.01]");
  ExpectExactError("vehicle:\n  follower:\n    skid_factor: 0.5\n",
                   "test.yaml:3: vehicle.follower.skid_factor: value 0.5 is out of range [1, 5]");
  ExpectExactError("camera:\n  width_px: 8\n", "test.yaml:2: camera.width_px: value 8 is out of range [16, 4096]");
  ExpectExactError("camera: {sun_elevation_deg: 0}\n", "test.yaml:1: camera.sun_elevation_deg: value 0 is out of range [1, 90]");
  ExpectExactError("camera:\n  effects:\n    exposure_time_s: 0\n",
                   "test.yaml:3: camera.effects.exposure_time_s: value 0 is out of range (0, 0.1]");
  ExpectExactError("camera: {effects: {full_well_e: 5}}\n", "test.yaml:1: camera.effects.full_well_e: value 5 is out of range [10, 1e7]");
  ExpectExactError("evaluation:\n  segment_lengths_m:\n    - 25\n    - -5\n",
                   "test.yaml:4: evaluation.segment_lengths_m[1]: value -5 is out of range (0, 1e6]");
  ExpectExactError("evaluation: {segment_lengths_m: [25, 25]}\n", "test.yaml:1: evaluation.segment_lengths_m: a length is given twice");
  ExpectExactError("evaluation:\n  segment_spacing_m: 0.05\n",
                   "test.yaml:2: evaluation.segment_spacing_m: value 0.05 is out of range [0.1, 1e6]");
  ExpectExactError("evaluation: {vo_align_m: 0.5}\n", "test.yaml:1: evaluation.vo_align_m: value 0.5 is out of range [1, 1e4]");
  // a wrong type names the key without the range, which the options state
  ExpectExactError("camera: {width_px: 512.5}\n", "test.yaml:1: camera.width_px: expected a whole number");
}

TEST(ScenarioRanges, ValuesInsideTheRangesAreAccepted) {
  const Scenario s = ParseScenario(
      "path: {speed_mps: 0.005, duration_s: 0.5}\nworld: {tile_m: 80, terrain: {cell_m: 60}}\n"
      "vehicle: {tip_angle_deg: 89.5, stuck_after_s: 7200}\ncamera: {effects: {exposure_time_s: 1e-6}}\n"
      "evaluation: {segment_lengths_m: [0.5, 2e5], segment_spacing_m: 0.2}\n",
      "test.yaml", "/base");
  EXPECT_EQ(s.path.speed_mps, 0.005);
  EXPECT_EQ(s.world.terrain_cell_m, 60.0);
  EXPECT_EQ(s.ugv.stuck_after_s, 7200.0);
  EXPECT_EQ(s.camera.effects.exposure_time_s, 1e-6);
  EXPECT_EQ(s.evaluation.segment_lengths_m.back(), 2e5);
}

}  // namespace
}  // namespace gvo::tools
