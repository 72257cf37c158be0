// Scenario files: one YAML document per run (DESIGN.md, "Scenario file").
//
// Top-level keys, one per concern: name, seed, world, vehicle, path, gnss,
// truth, camera, estimators, evaluation. A scenario states only what differs from the defaults, which live in
// each module's options struct. Unknown keys and out-of-range values are
// errors naming the file, the line and the key. Relative file paths inside a
// scenario are relative to the scenario file's folder.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/config/method.h"
#include "sensors/camera/stereo_renderer.h"
#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/emulator/occlusion.h"
#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"
#include "sim/mjcf_world.h"
#include "sim/path_trajectory.h"
#include "sim/ugv_sim.h"
#include "tools/eval/evaluate.h"
#include "tools/eval/gates.h"
#include "tools/eval/trajectory_file.h"

namespace gvo::tools {

// A user's own estimator (method kExternal; docs/own_estimator.md): a command run without a
// shell, in its own output folder, under a time limit, whose output file is then read as a
// trajectory file (tools/eval/trajectory_file.h). The words of `command` may hold the
// placeholders {dataset}, {out}, {params}, {seed} and {params.KEY} (tools/pipeline/external.h).
struct ExternalCommand {
  std::vector<std::string> command;
  std::string output_file;   // relative to {out}
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  TrajectoryPoint point = TrajectoryPoint::kDefault;
  double timeout_s = 600.0;
};

// One estimator run of `gvo run`: a method, a label for its folder, and
// parameters (a params file, or YAML text written inline in the scenario).
struct EstimatorRun {
  Method method = Method::kTdcp;
  std::string label;         // output folder name; defaults to the method's name
  std::string params_file;   // resolved path, or empty
  std::string params_yaml;   // inline parameters as YAML text, or empty
  std::string where;         // "FILE:LINE: estimators[i]" for errors
  ExternalCommand external;  // method kExternal only
};

struct Scenario {
  std::string name = "default";
  std::string file;            // where it was read from ("" for built-in defaults)
  uint64_t hash = 0;           // FNV-1a 64 of the file's bytes
  uint64_t seed = 1;
  // world
  gnss::Geodetic origin{gnss::DegToRad(43.782), gnss::DegToRad(-79.466), 150.0};  // UTIAS
  sim::WorldOptions world;
  // vehicle
  // "mujoco": the skid-steer vehicle in the MuJoCo world (buildings block the
  // sky by ray casting); "kinematic": the exact path, no world (for tests).
  std::string dynamics = "mujoco";
  sim::VehicleOptions vehicle;  // and vehicle.r_rv_inv, the antenna in v (m), for every dynamics
  sim::UgvSimOptions ugv;
  // path
  sim::PathOptions path;
  // gnss
  gnss::GpsTime start = gnss::GpsTime::FromCalendar({2020, 12, 1, 14, 0, 0.0});
  std::string nav_file;        // RINEX navigation file; empty = the TLE constellation
  std::string tle_file;        // TLE subset; empty = the shipped 2020-12-01 set
  std::string receiver_profile = "survey";  // gnss.receiver_profile (applied to emulator)
  gnss::EmulatorOptions emulator;
  std::vector<gnss::SkySector> sky_sectors;
  // truth
  double truth_rate_hz = 4.0;
  bool truth_rtk_noise = false;  // RTK-like noise on truth.csv: 1 cm + 1 ppm of the distance from the origin
  // camera: the stereo pair (off by default); when enabled it sets the
  // vehicle's camera field of view and image size
  camera::StereoCameraOptions camera;
  std::string camera_profile = "ideal";  // camera.profile (sensors/camera/camera_profile.h)
  // gvo run
  std::vector<EstimatorRun> estimators = {{Method::kSpp, "spp", "", "", "", {}},
                                          {Method::kDoppler, "doppler", "", "", "", {}},
                                          {Method::kTdcp, "tdcp", "", "", "", {}}};
  EvaluateOptions evaluation;  // evaluation.* keys; validated when parsed
  std::vector<Gate> gates;     // gates: metric thresholds checked by `gvo run` (tools/eval/gates.h)
};

// Reads and validates a scenario file. Throws InputError.
Scenario LoadScenario(const std::string& path);
// Parses scenario text; `file` names it in errors, `base_dir` resolves paths.
Scenario ParseScenario(const std::string& text, const std::string& file, const std::string& base_dir);
// Runs the scenario at another seed: the seed, and every stream derived from it when the file was
// parsed (the emulator's, the path's weave, the world's textures). Monte Carlo, jobs and tuning
// go through here, so a new derived stream is reseeded in one place.
void SetScenarioSeed(Scenario* s, uint64_t seed);

// Where the shipped data (the TLE subset) lives: GVO_DATA_DIR if set, else the
// source tree's scenarios/data.
std::string DefaultDataDir();

}  // namespace gvo::tools
