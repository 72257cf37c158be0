#include "tools/simulate/simulate.h"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <memory>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <mujoco/mujoco.h>

#include "sensors/camera/stereo_calib.h"
#include "sensors/camera/stereo_renderer.h"
#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/png_io.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/constellation.h"
#include "sensors/gnss/rinex/rinex.h"
#include "sim/path_trajectory.h"
#include "sim/ugv_sim.h"

namespace gvo::tools {

namespace {

// The default constellation's clock and harmonic terms are part of its
// definition, not a noise source: a fixed seed keeps them the same in every run.
constexpr uint64_t kConstellationSeed = 20201201;

gnss::NavData LoadNavigation(const Scenario& s, const gnss::GpsTime& end, std::string* source) {
  if (!s.nav_file.empty()) {
    *source = s.nav_file;
    gnss::NavData nav = gnss::ReadRinexNav(s.nav_file);
    std::set<gnss::SatId> usable;
    for (const auto& e : nav.ephemerides)
      if ((e.sat.sys == gnss::System::kGps && s.emulator.use_gps) ||
          (e.sat.sys == gnss::System::kGalileo && s.emulator.use_galileo))
        if (nav.Find(e.sat, s.start)) usable.insert(e.sat);
    if (usable.empty())
      throw InputError(s.nav_file + ": no GPS or Galileo ephemeris is valid at the scenario start " +
                       s.start.ToString() + " (gnss.start); expected a navigation file covering the run");
    return nav;
  }
  *source = s.tle_file.empty() ? DefaultDataDir() + "/gnss_tle_20201201.txt" : s.tle_file;
  const auto tles = gnss::ParseTleSet(ReadFileOrThrow(*source), *source);
  Rng rng(kConstellationSeed);
  std::vector<gnss::KeplerEphemeris> masters;
  for (const auto& t : tles) masters.push_back(gnss::MasterEphemeris(t, &rng));
  gnss::ConstellationOptions copt;
  copt.galileo = s.emulator.use_galileo;
  return gnss::GenerateBroadcast(masters, s.start, end, copt);
}

std::string RinexDate(const gnss::GpsTime& t) {
  const gnss::Calendar c = gnss::UtcFromGps(t);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%04d%02d%02d %02d%02d%02d UTC", c.year, c.month, c.day, c.hour, c.minute,
                static_cast<int>(c.second));
  return buf;
}

}  // namespace

void CheckPathInWorld(const Scenario& s, const sim::PathTrajectory& path) {
  if (s.path.type != sim::PathOptions::Type::kWaypoints) return;
  const sim::WorldOptions& w = s.world;
  constexpr double kMargin = 2.0;
  const std::string file = s.file.empty() ? "scenario" : s.file;
  for (size_t i = 0; i < s.path.waypoints.size(); ++i) {
    const Eigen::Vector3d& p = s.path.waypoints[i];
    if (!w.Contains(p.x(), p.y(), kMargin)) {
      char buf[400];
      std::snprintf(buf, sizeof(buf),
                    "path.waypoints[%zu] (%.1f, %.1f) m leaves the world: expected x in [%.1f, %.1f] and y in "
                    "[%.1f, %.1f] m (world.min_m and world.max_m, less a %.0f m margin)",
                    i, p.x(), p.y(), w.min_ing.x() + kMargin, w.max_ing.x() - kMargin, w.min_ing.y() + kMargin,
                    w.max_ing.y() - kMargin, kMargin);
      throw InputError(file + ": " + buf);
    }
  }
  const auto buildings = w.EffectiveBuildings();
  const double half_width = 0.5 * std::max(2.0 * s.vehicle.chassis_half_m.y(), s.vehicle.track_m + s.vehicle.wheel_width_m);
  for (double d = 0.0; d <= path.path_length_m(); d += 0.25) {
    Eigen::Vector3d p, t;
    path.PointAt(d, &p, &t);
    for (size_t j = 0; j < buildings.size(); ++j) {
      const auto& b = buildings[j];
      const double a = b.yaw_deg * 3.14159265358979323846 / 180.0;
      const Eigen::Vector2d q = p.head<2>() - b.centre_ing;
      const double lx = std::cos(a) * q.x() + std::sin(a) * q.y(), ly = -std::sin(a) * q.x() + std::cos(a) * q.y();
      const double dx = std::max(0.0, std::fabs(lx) - 0.5 * b.size_m.x());
      const double dy = std::max(0.0, std::fabs(ly) - 0.5 * b.size_m.y());
      if (std::hypot(dx, dy) < half_width + 1.5) {
        char buf[400];
        std::snprintf(buf, sizeof(buf),
                      "path.waypoints: the path passes within %.1f m of building %zu (%s) at (%.1f, %.1f) m, %.0f m "
                      "along it; expected at least 1.5 m of clearance beside the vehicle",
                      std::hypot(dx, dy), j, w.buildings_given ? "world.buildings" : "the campus layout", p.x(), p.y(),
                      d);
        throw InputError(file + ": " + buf);
      }
    }
  }
}

namespace {

std::string ScenarioLabel(const Scenario& s) { return s.file.empty() ? std::string("scenario") : s.file; }

// The world's label in MuJoCo's messages.
std::string WorldLabel(const Scenario& s) {
  return s.world.include_mjcf.empty() ? ScenarioLabel(s) + ": world" : "world.include_mjcf (" + s.world.include_mjcf + ")";
}

// The path keys that only the kinematic path honours.
void CheckPhysicsPath(const Scenario& s) {
  if (s.path.type == sim::PathOptions::Type::kPosesFile)
    throw InputError(ScenarioLabel(s) + ": path.type poses_file replays poses and needs vehicle.dynamics: kinematic");
  if (s.path.UsesSpeedProfile())
    throw InputError(ScenarioLabel(s) +
                     ": path.stops and path.max_lateral_accel_mps2 shape the kinematic path's speed and need "
                     "vehicle.dynamics: kinematic (the MuJoCo follower keeps its own speed)");
  if (s.path.weave.rms_m > 0.0)
    throw InputError(ScenarioLabel(s) + ": path.weave offsets the kinematic path and needs vehicle.dynamics: kinematic");
}

// The vehicle's motion: MuJoCo's (physics), or the exact path posed every 10 ms in the world
// when the sky rays need one (kinematic with occlusion); *rec stays empty otherwise.
void SimulateMotion(const Scenario& s, const sim::PathTrajectory& path, const ProgressFn& progress, Simulation* sim,
                    sim::UgvRecording* rec, sim::ModelPtr* model) {
  if (sim->physics()) {
    CheckPathInWorld(s, path);
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), t0 = Eigen::Vector3d::UnitX();
    double yaw0 = s.path.static_heading_deg * 3.14159265358979323846 / 180.0;
    if (s.path.type == sim::PathOptions::Type::kWaypoints) {
      path.PointAt(0.0, &p0, &t0);
      yaw0 = std::atan2(t0.y(), t0.x());
    }
    const sim::VehicleOptions& veh = s.vehicle;
    sim->model = sim::BuildMjcf(s.world, veh, p0.head<2>(), yaw0, s.ugv.physics_dt_s);
    *model = sim::CompileMjcf(sim->model, WorldLabel(s));
    const auto t_phys = std::chrono::steady_clock::now();
    *rec = sim::SimulateUgv(model->get(), path, s.path, s.world, veh, s.ugv,
                            progress ? std::function<void(double)>([&](double f) { progress("physics", f); })
                                     : std::function<void(double)>(),
                            &sim->ugv);
    sim->physics_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_phys).count();
    sim->duration_s = rec->duration_s();
    sim->path_length_m = sim->ugv.distance_m;
    return;
  }
  sim->duration_s = path.duration_s();
  sim->path_length_m = path.path_length_m();
  if (!s.world.KinematicOcclusion()) return;
  // the world without physics: the vehicle posed along the exact path (every 10 ms) for the sky rays
  CheckPathInWorld(s, path);
  const sim::VehiclePose p0 = path.PoseAt(0.0);
  const Eigen::Vector3d x0 = p0.C_gv.col(0);
  sim->model = sim::BuildMjcf(s.world, s.vehicle, p0.r_vg_ing.head<2>(), std::atan2(x0.y(), x0.x()),
                              s.ugv.physics_dt_s);
  *model = sim::CompileMjcf(sim->model, WorldLabel(s));
  constexpr double kPoseDt = 0.01;
  std::vector<sim::UgvSample> samples;
  const long n = static_cast<long>(std::ceil(sim->duration_s / kPoseDt)) + 1;
  samples.reserve(n);
  for (long k = 0; k < n; ++k) {
    const sim::VehiclePose p = path.PoseAt(k * kPoseDt);
    samples.push_back({p.r_vg_ing, Eigen::Quaterniond(p.C_gv).normalized()});
  }
  *rec = sim::UgvRecording(kPoseDt, std::move(samples));
}

// The GNSS observations of the antenna on the motion, under the scenario's sky sectors and
// (with a world) MuJoCo's rays.
void EmulateGnss(const Scenario& s, const sim::PathTrajectory& path, const sim::UgvRecording& rec, mjModel* model,
                 const gnss::GpsTime& end, Simulation* sim) {
  const sim::AntennaOnPath antenna_path(&path, sim->frame, s.start, s.vehicle.r_rv_inv);
  const sim::AntennaOnRecording antenna_rec(&rec, sim->frame, s.start, s.vehicle.r_rv_inv);
  const gnss::AntennaTrajectory& antenna =
      sim->physics() ? static_cast<const gnss::AntennaTrajectory&>(antenna_rec) : antenna_path;
  const gnss::SectorOcclusion sectors(s.sky_sectors);
  std::unique_ptr<sim::MujocoSkyOcclusion> rays;
  std::vector<const gnss::SkyOcclusion*> blockers;
  if (!s.sky_sectors.empty()) blockers.push_back(&sectors);
  if (model) {
    rays = std::make_unique<sim::MujocoSkyOcclusion>(model, &rec, sim->frame, s.start);
    blockers.push_back(rays.get());
  }
  const gnss::AnyOcclusion occlusion(blockers);
  const auto t0 = std::chrono::steady_clock::now();
  sim->gnss = gnss::Emulate(s.emulator, sim->nav, antenna, blockers.empty() ? nullptr : &occlusion, s.start, end);
  sim->emulate_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (rays) {
    sim->occlusion_rays = rays->rays();
    sim->wall_reflections = rays->reflections();
    sim->blocked_by = rays->blocked_by();
  }
}

// The vehicle at simulation time t_s: MuJoCo's recording or the path's pose.
sim::UgvSample VehicleAt(const Simulation& sim, const sim::PathTrajectory& path, const sim::UgvRecording& rec,
                         double t_s) {
  if (sim.physics()) return rec.PoseAt(t_s);
  const sim::VehiclePose p = path.PoseAt(t_s);
  return sim::UgvSample{p.r_vg_ing, Eigen::Quaterniond(p.C_gv).normalized()};
}

// The truth: the vehicle frame in ECEF at the truth rate, with optional RTK-like noise.
void SampleTruth(const Scenario& s, const sim::PathTrajectory& path, const sim::UgvRecording& rec, Simulation* sim) {
  Rng truth_rng(DeriveSeed(s.seed, "truth_rtk_noise"));
  const double dt = 1.0 / s.truth_rate_hz;
  const Eigen::Matrix3d C_eg = sim->frame.C_ge().transpose();
  const long n = static_cast<long>(std::floor(sim->duration_s / dt + 1e-9)) + 1;
  for (long k = 0; k < n; ++k) {
    const double t = k * dt;
    Eigen::Vector3d r_ing;
    Eigen::Matrix3d C_gv;
    if (sim->physics()) {
      const sim::UgvSample p = rec.PoseAt(t);
      r_ing = p.r_vg_ing;
      C_gv = p.q_gv.toRotationMatrix();
    } else {
      const sim::VehiclePose p = path.PoseAt(t);
      r_ing = p.r_vg_ing;
      C_gv = p.C_gv;
    }
    if (s.truth_rtk_noise) {
      const double sigma = 0.01 + 1e-6 * r_ing.norm();
      r_ing += sigma * Eigen::Vector3d(truth_rng.Normal(), truth_rng.Normal(), truth_rng.Normal());
    }
    TruthSample ts;
    ts.t = s.start + t;
    ts.r_ve_ine = sim->frame.EcefFromEnu(r_ing);
    ts.q_ev = Eigen::Quaterniond(C_eg * C_gv);
    sim->truth.push_back(ts);
  }
}

// The camera's exposures on the simulation clock (and their ends, for motion blur).
void SampleCamera(const Scenario& s, const sim::PathTrajectory& path, const sim::UgvRecording& rec, Simulation* sim) {
  if (!s.camera.enabled) return;
  const double dt_cam = 1.0 / s.camera.rate_hz;
  const long nf = static_cast<long>(std::floor(sim->duration_s / dt_cam + 1e-9)) + 1;
  for (long k = 0; k < nf; ++k) {
    const double t = k * dt_cam;
    sim->camera_times_s.push_back(t);
    sim->camera_poses.push_back(VehicleAt(*sim, path, rec, t));
    if (s.camera.effects.motion_blur)
      sim->camera_poses_end.push_back(VehicleAt(*sim, path, rec, t + s.camera.effects.exposure_time_s));
  }
}

// The scene elements follow the path: its centreline, every metre.
void PlaceSceneAlongPath(const sim::PathTrajectory& path, Scenario* s) {
  sim::SceneOptions& scene = s->world.scene;
  if (!scene.Any()) return;
  if (s->path.type != sim::PathOptions::Type::kWaypoints)
    throw InputError(ScenarioLabel(*s) + ": world.scene places its elements along the path and needs path.waypoints");
  const double len = path.path_length_m();
  scene.centreline_ing.clear();
  for (double d = 0.0;; d = std::min(d + 1.0, len)) {
    Eigen::Vector3d p, t;
    path.PointAt(d, &p, &t);
    scene.centreline_ing.push_back(p.head<2>());
    if (d >= len) break;
  }
  scene.centreline_ing = sim::CentrelineWithRunOut(scene.centreline_ing, scene.run_out_m);
}

}  // namespace

Simulation RunSimulation(const Scenario& scenario, const ProgressFn& progress) {
  Simulation sim;
  sim.scenario = scenario;
  if (sim.physics()) CheckPhysicsPath(scenario);
  const sim::PathTrajectory path(scenario.path);
  PlaceSceneAlongPath(path, &sim.scenario);
  const Scenario& s = sim.scenario;
  sim.frame = gnss::LocalFrame(s.origin);
  sim::UgvRecording rec;
  sim::ModelPtr model;
  SimulateMotion(s, path, progress, &sim, &rec, &model);
  const gnss::GpsTime end = s.start + sim.duration_s;
  if (progress) progress("gnss", 0.0);
  sim.nav = LoadNavigation(s, end, &sim.constellation_source);
  sim.nav.BuildIndex();
  EmulateGnss(s, path, rec, model.get(), end, &sim);
  SampleTruth(s, path, rec, &sim);
  SampleCamera(s, path, rec, &sim);
  if (progress) progress("gnss", 1.0);
  return sim;
}

namespace {

std::string FormatFramesCsv(const Simulation& sim) {
  std::string out = "frame,gps_week,tow_s\n";
  char buf[96];
  for (size_t k = 0; k < sim.camera_times_s.size(); ++k) {
    const gnss::GpsTime t0 = sim.scenario.start + sim.camera_times_s[k];
    const gnss::GpsTime t(t0.week(), std::round(t0.tow_s() * 1e4) / 1e4);  // as truth.csv: 0.1 ms, carried
    std::snprintf(buf, sizeof(buf), "%zu,%d,%.4f\n", k, t.week(), t.tow_s());
    out += buf;
  }
  return out;
}

// Renders and writes the stereo frames; returns the calibration.
camera::StereoCalibration WriteStereo(DatasetStaging* stage, const Simulation& sim, DatasetWriteStats* stats,
                                      StereoSink* sink) {
  const auto t_stage = std::chrono::steady_clock::now();
  const Scenario& s = sim.scenario;
  const camera::StereoCameraOptions& co = s.camera;
  if (sim.camera_poses.empty()) throw std::logic_error("camera enabled but no exposures were simulated");
  // the world of the run, or (kinematic, no occlusion) the same world built for the cameras
  sim::MjcfModel built;
  const sim::MjcfModel* mjcf = &sim.model;
  if (sim.model.xml.empty()) {
    const sim::UgvSample& p0 = sim.camera_poses.front();
    const Eigen::Vector3d x0 = p0.q_gv * Eigen::Vector3d::UnitX();
    built = sim::BuildMjcf(s.world, s.vehicle, p0.r_vg_ing.head<2>(), std::atan2(x0.y(), x0.x()), s.ugv.physics_dt_s);
    mjcf = &built;
  }
  const sim::ModelPtr model = sim::CompileMjcf(*mjcf, (s.file.empty() ? std::string("scenario") : s.file) + ": world");
  const camera::StereoCalibration calib =
      camera::CalibrationFromModel(model.get(), sim::kCameraLeft, sim::kCameraRight, co.width_px, co.height_px);
  camera::WriteStereoCalibration(stage->PathOf("stereo/calib.yaml"), calib);
  WriteFileAtomically(stage->PathOf("stereo/frames.csv"), FormatFramesCsv(sim));
  const bool write_png = co.write_images && !co.in_memory;
  if (!co.write_images || (co.in_memory && !sink)) return calib;
  if (sink) sink->Begin(stage->PathOf("stereo"), sim.camera_poses.size());

  std::unique_ptr<mjData, void (*)(mjData*)> data(mj_makeData(model.get()), mj_deleteData);
  const int body = mj_name2id(model.get(), mjOBJ_BODY, sim::kVehicleBody);
  const int qadr = model->jnt_qposadr[model->body_jntadr[body]];
  camera::StereoRendererOptions ro;
  ro.left_camera = sim::kCameraLeft;
  ro.right_camera = sim::kCameraRight;
  ro.width_px = co.width_px;
  ro.height_px = co.height_px;
  std::copy(std::begin(sim::kCameraGeomGroups), std::end(sim::kCameraGeomGroups), ro.geom_groups.begin());
  camera::StereoRenderer renderer(model.get(), ro);
  const std::vector<sim::SceneActor> actors = sim::PlanActors(s.world.scene);
  if (stats) stats->gl = renderer.gl().backend() + ": " + renderer.gl().description();
  camera::StereoImages img;
  const camera::ImageEffectsOptions& fxo = co.effects;
  camera::ImageEffects fx[2] = {camera::ImageEffects(fxo, s.seed, 0), camera::ImageEffects(fxo, s.seed, 1)};
  // camera frames in v: the left c, the right 0.24 m along c's x
  const Eigen::Isometry3d T_vc[2] = {calib.T_cv.inverse(),
                                     calib.T_cv.inverse() * Eigen::Translation3d(calib.baseline_m, 0.0, 0.0)};
  auto T_gv = [](const sim::UgvSample& p) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = p.q_gv.normalized().toRotationMatrix();
    T.translation() = p.r_vg_ing;
    return T;
  };
  // zlib level 1: 3.9 ms a frame against 5.6 ms at level 3, for 6 % more bytes (the pixels are the same)
  auto save_png = [](const std::string& path, const cv::Mat& img) {
    const std::vector<uint8_t> bytes = EncodePng(img.data, img.cols, img.rows, img.channels(), img.step, 1);
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return static_cast<bool>(out.flush());
  };
  std::string left_dir, right_dir;
  std::unique_ptr<StereoWorker> writer;
  if (write_png) left_dir = stage->PathOf("stereo/left/"), right_dir = stage->PathOf("stereo/right/");
  if (write_png)
    writer = std::make_unique<StereoWorker>([&](size_t k, const cv::Mat& left, const cv::Mat& right) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06zu.png", k);
      if (!save_png(left_dir + name, left) || !save_png(right_dir + name, right))
        throw std::runtime_error("could not write stereo frame " + std::string(name));
    });
  for (size_t k = 0; k < sim.camera_poses.size(); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    // pose the vehicle's free joint (the wheels stay at their zero angle) and the cameras
    const sim::UgvSample& p = sim.camera_poses[k];
    for (int i = 0; i < 3; ++i) data->qpos[qadr + i] = p.r_vg_ing[i];
    const Eigen::Quaterniond q = p.q_gv.normalized();
    data->qpos[qadr + 3] = q.w();
    data->qpos[qadr + 4] = q.x();
    data->qpos[qadr + 5] = q.y();
    data->qpos[qadr + 6] = q.z();
    sim::PoseActors(model.get(), actors, s.world, sim.camera_times_s[k], data.get());
    mj_kinematics(model.get(), data.get());
    mj_comPos(model.get(), data.get());
    mj_camlight(model.get(), data.get());
    renderer.Render(data.get(), fxo.motion_blur, &img);
    if (fxo.Any()) {
      const double dt = k == 0 ? 0.0 : sim.camera_times_s[k] - sim.camera_times_s[k - 1];
      camera::PairInputs in;
      in.K_left = calib.K_left;
      in.K_right = calib.K_right;
      in.depth_left_m = img.depth_left_m;
      in.depth_right_m = img.depth_right_m;
      if (fxo.motion_blur) {
        in.T_c1_c0_left = T_vc[0].inverse() * T_gv(sim.camera_poses_end[k]).inverse() * T_gv(p) * T_vc[0];
        in.T_c1_c0_right = T_vc[1].inverse() * T_gv(sim.camera_poses_end[k]).inverse() * T_gv(p) * T_vc[1];
      }
      camera::ApplyPairEffects(&fx[0], &fx[1], &img.left, &img.right, dt, in);
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (writer) writer->Push(k, img.left, img.right);
    if (sink) sink->Push(k, img.left, img.right);
    if (stats) {
      stats->render_s += std::chrono::duration<double>(t1 - t0).count();
      ++stats->stereo_frames;
    }
  }
  if (writer) writer->Finish();
  if (sink) sink->Finish();
  if (stats) {
    if (writer) {
      stats->png_s = writer->busy_s();
      stats->png_frames = static_cast<long>(sim.camera_poses.size());
    }
    stats->stereo_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_stage).count();
  }
  return calib;
}

}  // namespace

void WriteDataset(const std::string& dir, const Simulation& sim, DatasetWriteStats* stats, StereoSink* sink) {
  const Scenario& s = sim.scenario;
  DatasetStaging stage(dir);
  camera::StereoCalibration calib;
  if (s.camera.enabled) calib = WriteStereo(&stage, sim, stats, sink);
  gnss::RinexWriteOptions ro;
  ro.program = "gvo-testbed " GVO_VERSION;
  ro.date = RinexDate(s.start);
  ro.comments = {"gvo simulate: scenario " + s.name};
  gnss::WriteRinexObs(stage.PathOf("gnss/obs.rnx"), sim.gnss.obs, ro);
  gnss::WriteRinexNav(stage.PathOf("gnss/nav.rnx"), sim.nav, ro);
  WriteFileAtomically(stage.PathOf("truth.csv"), FormatTruthCsv(sim.truth));
  if (!sim.model.xml.empty()) sim::WriteMjcf(sim.model, stage.PathOf("sim"));

  std::ostringstream m;
  m.precision(12);
  char hash[32];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(s.hash));
  m << "# gvo-testbed dataset metadata\n";
  m << "scenario:\n  name: \"" << s.name << "\"\n  file: \"" << s.file << "\"\n  fnv1a64: \"" << hash << "\"\n";
  m << "software_version: \"" << GVO_VERSION << "\"\n";
  m << "seeds:\n  base: " << s.seed << "\n";
  for (const char* name : gnss::kStreamNames) m << "  " << name << ": " << s.emulator.seeds.Seed(name) << "\n";
  // the tracking model's streams, only when it draws them (a survey run's meta.yaml is unchanged)
  if (s.emulator.tracking.enabled)
    for (const char* name : gnss::kTrackingStreamNames) m << "  " << name << ": " << s.emulator.seeds.Seed(name) << "\n";
  if (s.path.type == sim::PathOptions::Type::kWaypoints && s.path.weave.rms_m > 0.0)
    m << "  path_weave: " << s.path.weave.seed << "\n";
  if (s.emulator.iono_truth == gnss::IonoTruth::kTecField)
    for (const char* name : gnss::kTruthStreamNames) m << "  " << name << ": " << s.emulator.seeds.Seed(name) << "\n";
  m << "enu_origin:\n  lat_deg: " << gnss::RadToDeg(s.origin.lat_rad) << "\n  lon_deg: "
    << gnss::RadToDeg(s.origin.lon_rad) << "\n  h_m: " << s.origin.h_m << "\n";
  m << "lever_arms:\n  r_rv_inv_m: [" << s.vehicle.r_rv_inv.x() << ", " << s.vehicle.r_rv_inv.y() << ", " << s.vehicle.r_rv_inv.z() << "]\n";
  m << "gnss:\n  start: \"" << s.start.ToString() << "\"\n  start_week: " << s.start.week()
    << "\n  start_tow_s: " << s.start.tow_s() << "\n  interval_s: " << s.emulator.interval_s
    << "\n  epochs: " << sim.gnss.obs.epochs.size() << "\n  constellation_source: \"" << sim.constellation_source
    << "\"\n";
  // the truth models and clock class, when not the survey's (whose meta.yaml stays as it was)
  {
    const gnss::EmulatorOptions& e = s.emulator;
    if (e.tropo_truth != gnss::TropoTruth::kUnb3mNiell || e.iono_truth != gnss::IonoTruth::kKlobuchar ||
        e.orbit_truth != gnss::OrbitTruth::kNearestSet)
      m << "  truth_models: {troposphere: " << gnss::TropoTruthNames()[static_cast<int>(e.tropo_truth)]
        << ", ionosphere: " << gnss::IonoTruthNames()[static_cast<int>(e.iono_truth)]
        << ", orbit: " << gnss::OrbitTruthNames()[static_cast<int>(e.orbit_truth)] << "}\n";
    if (e.clock.clock_class != gnss::ClockClass::kTcxo || e.clock.millisecond_jumps) {
      // receiver clock steps of more than 0.5 ms between epochs (millisecond jumps)
      long jumps = 0;
      for (size_t i = 1; i < sim.gnss.truth.size(); ++i)
        if (std::fabs(sim.gnss.truth[i].clock_bias_s - sim.gnss.truth[i - 1].clock_bias_s) > 5e-4) ++jumps;
      m << "  receiver_clock_class: " << gnss::ClockClassNames()[static_cast<int>(e.clock.clock_class)]
        << "\n  receiver_clock_jumps: " << jumps << "\n";
    }
  }
  if (s.emulator.nlos.enabled) {
    long nlos = 0, total = 0;
    for (const auto& e : sim.gnss.truth)
      for (const auto& st : e.sats) {
        ++total;
        nlos += st.nlos ? 1 : 0;
      }
    m << "  satellite_epochs: " << total << "\n  nlos_satellite_epochs: " << nlos << "\n";
  }
  m << "truth:\n  rate_hz: " << s.truth_rate_hz << "\n  frame: \"vehicle v in ECEF (q = C_ev)\"\n";
  m << "path:\n  duration_s: " << sim.duration_s << "\n  length_m: " << sim.path_length_m << "\n";
  m << "truth_rtk_noise: " << (s.truth_rtk_noise ? "true" : "false") << "\n";
  m << "dynamics: \"" << s.dynamics << "\"\n";
  if (!sim.physics() && !sim.model.xml.empty())
    m << "kinematic_occlusion:\n  model: \"sim/world.xml\"\n  occlusion_rays: " << sim.occlusion_rays
      << "\n  wall_reflection_queries_with_a_wall: " << sim.wall_reflections << "\n";
  if (sim.physics()) {
    const sim::UgvDiagnostics& u = sim.ugv;
    m << "physics:\n  model: \"sim/world.xml\"\n  dt_s: " << s.ugv.physics_dt_s << "\n  steps: " << u.steps
      << "\n  path_progress_m: " << u.progress_m << "\n  path_length_m: " << u.path_length_m
      << "\n  cross_track_rms_m: " << u.cross_track_rms_m << "\n  cross_track_max_m: " << u.cross_track_max_m
      << "\n  lateral_speed_rms_mps: " << u.lateral_rms_mps << "\n  lateral_speed_max_mps: " << u.lateral_max_mps
      << "\n  forward_slip_rms: " << u.forward_slip_rms << "\n  wheel_odometry_end_error_m: " << u.wheel_odometry_error_m
      << "\n  wheel_odometry_end_heading_error_deg: " << u.wheel_odometry_heading_deg
      << "\n  occlusion_rays: " << sim.occlusion_rays << "\n  wall_reflection_queries_with_a_wall: " << sim.wall_reflections
      << "\n  rays_blocked_by:";
    if (sim.blocked_by.empty()) m << " {}";
    m << "\n";
    for (const auto& kv : sim.blocked_by) m << "    " << kv.first << ": " << kv.second << "\n";
    m << "warnings:";
    if (u.warnings.empty()) m << " []";
    m << "\n";
    for (const auto& wn : u.warnings) m << "  - \"" << wn << "\"\n";
  }
  if (s.camera.enabled) {
    const camera::StereoCameraOptions& co = s.camera;
    m << "camera:\n  rate_hz: " << co.rate_hz << "\n  frames: " << sim.camera_times_s.size()
      << "\n  width_px: " << co.width_px << "\n  height_px: " << co.height_px << "\n  hfov_deg: " << co.hfov_deg
      << "\n  images: " << (co.write_images && !co.in_memory ? "true" : "false") << "\n  calib: \"stereo/calib.yaml\"\n  baseline_m: "
      << calib.baseline_m << "\n  effects:\n    noise: " << (co.effects.noise ? "true" : "false")
      << "\n    exposure: " << (co.effects.exposure ? "true" : "false") << "\n    vignetting: "
      << (co.effects.vignetting ? "true" : "false") << "\n    motion_blur: " << (co.effects.motion_blur ? "true" : "false");
    if (co.effects.optics_blur_px > 0.0) m << "\n    optics_blur_px: " << co.effects.optics_blur_px;
    if (co.effects.distortion_k1 != 0.0) m << "\n    distortion_k1: " << co.effects.distortion_k1;
    if (co.effects.Rectification())
      m << "\n    rectification_dy_px: " << co.effects.rectification_dy_px
        << "\n    rectification_roll_deg: " << co.effects.rectification_roll_deg;
    m << "\n    sun: " << (co.sun ? "true" : "false") << "\n  seeds:\n    camera_exposure: "
      << DeriveSeed(s.seed, "camera_exposure") << "\n    camera_shot_noise: " << DeriveSeed(s.seed, "camera_shot_noise")
      << "\n    camera_read_noise: " << DeriveSeed(s.seed, "camera_read_noise") << "\n    world_textures: "
      << s.world.texture_seed;
    if (s.world.scene.Any()) m << "\n    scene_elements: " << s.world.scene.seed;
    m << "\n  # T_cv maps vehicle-frame coordinates into the left camera frame (OpenCV: x right, y down, z forward)\n  T_cv:\n";
    for (int r = 0; r < 4; ++r) {
      m << "    - [";
      for (int c = 0; c < 4; ++c) m << (c ? ", " : "") << calib.T_cv.matrix()(r, c);
      m << "]\n";
    }
  }
  WriteFileAtomically(stage.PathOf("meta.yaml"), m.str());
  stage.Commit();
}

}  // namespace gvo::tools
