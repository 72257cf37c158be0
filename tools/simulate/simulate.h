// `gvo simulate`: scenario -> vehicle trajectory -> GNSS emulation -> DATASET.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sensors/gnss/emulator/emulator.h"
#include "sensors/gnss/wgs84.h"
#include "tools/config/scenario.h"
#include "tools/dataset/dataset.h"
#include "tools/simulate/stereo_pipeline.h"

namespace gvo::tools {

struct Simulation {
  Scenario scenario;
  gnss::LocalFrame frame;            // g: ENU at the scenario origin
  gnss::NavData nav;                 // broadcast navigation data (nav.rnx)
  std::string constellation_source;  // the TLE file or the nav file
  gnss::EmulatorOutput gnss;
  std::vector<TruthSample> truth;    // vehicle poses at the truth rate
  double duration_s = 0.0;
  double path_length_m = 0.0;
  double emulate_ms = 0.0;           // wall time of the GNSS emulation
  // MuJoCo runs (dynamics: mujoco)
  bool physics() const { return scenario.dynamics == "mujoco"; }
  sim::MjcfModel model;              // the world and vehicle (written to DATASET/sim/)
  sim::UgvDiagnostics ugv;           // tracking, slip, speed and warnings
  long occlusion_rays = 0;
  long wall_reflections = 0;         // satellite-epochs with a wall reflection
  std::map<std::string, long> blocked_by;  // rays blocked, by what
  double physics_ms = 0.0;
  // camera (scenario camera.enabled): the vehicle in g at each exposure
  std::vector<double> camera_times_s;          // from the start, k / camera.rate_hz
  std::vector<sim::UgvSample> camera_poses;
  std::vector<sim::UgvSample> camera_poses_end;  // at the end of each exposure (camera.effects.motion_blur)
};

// What WriteDataset measured (wall times vary; they stay out of the dataset).
struct DatasetWriteStats {
  long stereo_frames = 0;   // pairs rendered
  long png_frames = 0;      // pairs written as PNG (0 with camera.in_memory)
  double render_s = 0.0;    // posing the scene, rendering and reading both cameras (the main thread)
  double png_s = 0.0;       // encoding and writing the PNGs (their own thread, beside the rendering)
  double stereo_wall_s = 0.0;  // the whole stereo stage, until the last pair was written and consumed
  std::string gl;           // the GL backend and renderer used
};

// Progress of a long simulation: stage name and fraction done.
using ProgressFn = std::function<void(const std::string&, double)>;

// Runs the scenario in memory. Throws InputError on bad input.
Simulation RunSimulation(const Scenario& scenario, const ProgressFn& progress = nullptr);

// Checks that a waypoint path stays inside the world and clear of its
// buildings (by 1.5 m). Throws InputError naming the waypoint or the leg.
void CheckPathInWorld(const Scenario& scenario, const sim::PathTrajectory& path);
// Writes the DATASET folder (staged, then renamed into place). With the
// camera enabled it renders the stereo pair at each exposure from the
// recorded vehicle pose (the world compiled again from sim.model, or built
// for a kinematic run), both cameras from one posed state, into
// stereo/left|right/NNNNNN.png, stereo/frames.csv and stereo/calib.yaml.
// The PNGs are encoded on a second thread while the next pair renders. A
// `sink` receives every rendered pair as well (`gvo run` runs VO there, on its
// own thread). With camera.in_memory the pairs go to the sink only and no PNG
// is written (without a sink nothing is rendered then).
void WriteDataset(const std::string& dir, const Simulation& sim, DatasetWriteStats* stats = nullptr,
                  StereoSink* sink = nullptr);

}  // namespace gvo::tools
