// Stereo pairs rendered per second: the campus world of the default scenario
// (sim/mjcf_world.cc), the vehicle posed along a line through it, both
// 512x384 cameras from one state, grey images read back (and, in the second
// benchmark, the depth maps too); with a camera profile's image effects applied to both
// images (camera.profile xb3), and with the scene elements of sim/scene_elements.h. Run: build/bin/stereo_render_benchmark
// (GVO_GL=egl for the EGL backend).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include "sensors/camera/camera_profile.h"
#include "sensors/camera/image_effects.h"
#include "sensors/camera/stereo_renderer.h"
#include "sim/mjcf_world.h"

namespace {

using namespace gvo;

void RenderPairs(benchmark::State& state, bool depth, bool flat = false, bool textures = true,
                 const std::string& profile = "", bool scene = false) {
  sim::WorldOptions world;            // the campus, textured as for a camera run
  world.procedural_textures = textures;
  world.texture_seed = 1;
  if (flat) world.terrain_amplitude_m = 0.0;
  if (scene) {  // the elements of scenarios/road/campus_xb3_scene.yaml along the drive's line
    sim::SceneOptions& o = world.scene;
    o.trees_per_100m = 4.0;
    o.parked_cars_per_100m = 2.0;
    o.pedestrians = 4;
    o.moving_cars = 2;
    o.moving_car_speed_mps = 5.0;
    o.barrier_share = 0.2;
    o.seed = 1;
    for (double x = -30.0; x <= 110.0; x += 1.0) o.centreline_ing.emplace_back(x, 0.0);
  }
  const std::vector<sim::SceneActor> actors = sim::PlanActors(world.scene);
  const sim::VehicleOptions vehicle;  // the default stereo pair
  const sim::ModelPtr model = sim::CompileMjcf(sim::BuildMjcf(world, vehicle, {0.0, 0.0}, 0.0, 0.002), "benchmark");
  std::unique_ptr<mjData, void (*)(mjData*)> data(mj_makeData(model.get()), mj_deleteData);
  const int body = mj_name2id(model.get(), mjOBJ_BODY, sim::kVehicleBody);
  const int qadr = model->jnt_qposadr[model->body_jntadr[body]];
  std::unique_ptr<camera::StereoRenderer> renderer;
  try {
    camera::StereoRendererOptions ro;
    std::copy(std::begin(sim::kCameraGeomGroups), std::end(sim::kCameraGeomGroups), ro.geom_groups.begin());
    renderer = std::make_unique<camera::StereoRenderer>(model.get(), ro);
  } catch (const camera::GlUnavailableError& e) {
    state.SkipWithError(e.what());
    return;
  }
  camera::StereoImages img;
  camera::CameraProfile prof;
  const bool effects = !profile.empty() && camera::CameraProfileByName(profile, &prof);
  camera::ImageEffects fx_left(prof.effects, 1, 0), fx_right(prof.effects, 1, 1);
  const camera::PairInputs in;  // K = I: the effects of the xb3 profile do not use it
  long k = 0;
  for (auto _ : state) {
    // 1 m/s at 16 Hz along the main loop's first leg, turning slowly
    const double s = 0.0625 * (k++ % 1000);
    const double yaw = 0.2 * std::sin(0.05 * s);
    data->qpos[qadr + 0] = s;
    data->qpos[qadr + 1] = 0.0;
    data->qpos[qadr + 2] = world.HeightAt(s, 0.0) + vehicle.wheel_radius_m;
    data->qpos[qadr + 3] = std::cos(0.5 * yaw);
    data->qpos[qadr + 4] = 0.0;
    data->qpos[qadr + 5] = 0.0;
    data->qpos[qadr + 6] = std::sin(0.5 * yaw);
    sim::PoseActors(model.get(), actors, world, s, data.get());  // t = s at 1 m/s
    mj_kinematics(model.get(), data.get());
    mj_comPos(model.get(), data.get());
    mj_camlight(model.get(), data.get());
    renderer->Render(data.get(), depth, &img);
    if (effects) camera::ApplyPairEffects(&fx_left, &fx_right, &img.left, &img.right, 0.0625, in);
    benchmark::DoNotOptimize(img.left.data);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(renderer->gl().backend());
}

void BM_StereoPairCampus(benchmark::State& state) { RenderPairs(state, false); }
BENCHMARK(BM_StereoPairCampus)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_StereoPairCampusWithDepth(benchmark::State& state) { RenderPairs(state, true); }
BENCHMARK(BM_StereoPairCampusWithDepth)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// the same campus without relief: flat boxes instead of height fields (about 45k triangles fewer per camera)
void BM_StereoPairFlatCampus(benchmark::State& state) { RenderPairs(state, false, true); }
BENCHMARK(BM_StereoPairFlatCampus)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// MuJoCo's builtin textures (a run without the camera's procedural ones)
void BM_StereoPairCampusBuiltinTextures(benchmark::State& state) { RenderPairs(state, false, false, false); }
BENCHMARK(BM_StereoPairCampusBuiltinTextures)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// the pair with the xb3 profile's effects (noise, exposure, optics blur, rectification residual)
void BM_StereoPairCampusXb3Effects(benchmark::State& state) { RenderPairs(state, false, false, true, "xb3"); }
BENCHMARK(BM_StereoPairCampusXb3Effects)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// the same with the campus scene elements (trees, parked and moving cars, pedestrians, walls)
void BM_StereoPairCampusXb3Scene(benchmark::State& state) { RenderPairs(state, false, false, true, "xb3", true); }
BENCHMARK(BM_StereoPairCampusXb3Scene)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The xb3 profile's effects alone on a pair of 512x384 images (no render): the two cameras one
// after the other, and on two threads as the simulation applies them (camera::ApplyPairEffects).
void EffectsXb3Pair(benchmark::State& state, bool two_threads) {
  camera::CameraProfile prof;
  camera::CameraProfileByName("xb3", &prof);
  camera::ImageEffects fx_left(prof.effects, 1, 0), fx_right(prof.effects, 1, 1);
  cv::Mat img(384, 512, CV_8UC1);
  cv::randu(img, 0, 256);
  const camera::PairInputs in;
  for (auto _ : state) {
    cv::Mat left = img.clone(), right = img.clone();
    if (two_threads) {
      camera::ApplyPairEffects(&fx_left, &fx_right, &left, &right, 0.0625, in);
    } else {
      fx_left.Apply(&left, 0.0625, in.K_left, cv::Mat(), Eigen::Isometry3d::Identity());
      fx_right.Apply(&right, 0.0625, in.K_right, cv::Mat(), Eigen::Isometry3d::Identity());
    }
    benchmark::DoNotOptimize(left.data);
    benchmark::DoNotOptimize(right.data);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_EffectsXb3PairOneThread(benchmark::State& state) { EffectsXb3Pair(state, false); }
BENCHMARK(BM_EffectsXb3PairOneThread)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
void BM_EffectsXb3PairTwoThreads(benchmark::State& state) { EffectsXb3Pair(state, true); }
BENCHMARK(BM_EffectsXb3PairTwoThreads)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
