#include "tools/config/scenario.h"

#include "sensors/camera/camera_profile.h"
#include "tools/config/method.h"
#include "tools/config/scenario_gnss.h"

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iterator>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/receiver_profile.h"
#include "tools/io/yaml_util.h"

namespace gvo::tools {

namespace fs = std::filesystem;

std::string DefaultDataDir() {
  if (const char* d = std::getenv("GVO_DATA_DIR")) return d;
  return std::string(GVO_SOURCE_DIR) + "/scenarios/data";
}

std::string ResolveScenarioPath(const std::string& base_dir, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute() || base_dir.empty()) return p;
  return (fs::path(base_dir) / p).string();
}

namespace {

void ParsePath(StrictMap m, const std::string& base_dir, sim::PathOptions* p) {
  std::string type = "waypoints";
  m.ReadEnum("type", &type, {"waypoints", "static", "poses_file"});
  p->type = type == "static" ? sim::PathOptions::Type::kStatic
            : type == "poses_file" ? sim::PathOptions::Type::kPosesFile
                                   : sim::PathOptions::Type::kWaypoints;
  if (YAML::Node n = m.Node("waypoints")) {
    if (!n.IsSequence() || n.size() < 2)
      throw InputError(m.Error("waypoints", "expected a list of at least 2 points [x_m, y_m] or [x_m, y_m, z_m]"));
    p->waypoints.clear();
    for (const auto& e : n) {
      if (!e.IsSequence() || (e.size() != 2 && e.size() != 3))
        throw InputError(m.ErrorAt(e, m.Path("waypoints"), "expected a point [x_m, y_m] or [x_m, y_m, z_m]"));
      Eigen::Vector3d w = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < e.size(); ++i) {
        double x;
        if (!e[i].IsScalar() || !YAML::convert<double>::decode(e[i], x) || !std::isfinite(x) || std::fabs(x) > 1e5)
          throw InputError(m.ErrorAt(e[i], m.Path("waypoints"), "expected a coordinate in metres within +-100 km"));
        w[i] = x;
      }
      p->waypoints.push_back(w);
    }
  }
  m.Read("speed_mps", &p->speed_mps);
  m.Read("accel_mps2", &p->accel_mps2);
  m.Read("turn_radius_m", &p->turn_radius_m);
  m.Read("start_wait_s", &p->start_wait_s);
  m.Read("end_wait_s", &p->end_wait_s);
  m.Read("duration_s", &p->static_duration_s);
  m.Read("heading_deg", &p->static_heading_deg, -360.0, 360.0);
  m.Read("poses_file", &p->poses_file);
  p->poses_file = ResolveScenarioPath(base_dir, p->poses_file);
  m.Read("max_lateral_accel_mps2", &p->max_lateral_accel_mps2);
  {
    StrictMap w = m.Map("weave");
    w.Read("rms_m", &p->weave.rms_m);
    w.Read("wavelength_min_m", &p->weave.wavelength_min_m);
    w.Read("wavelength_max_m", &p->weave.wavelength_max_m);
    w.Read("components", &p->weave.components);
    w.Finish();
  }
  if (YAML::Node n = m.Node("stops")) {
    if (!n.IsSequence()) throw InputError(m.Error("stops", "expected a list of {waypoint, wait_s}"));
    int i = 0;
    for (const auto& sn : n) {
      StrictMap sm(sn, m.file(), m.Path("stops") + "[" + std::to_string(i++) + "]");
      sim::PathStop st;
      if (!sm.Has("waypoint")) throw InputError(sm.Error("waypoint", "expected the index of an interior waypoint"));
      sm.Read("waypoint", &st.waypoint);
      sm.Read("wait_s", &st.wait_s);
      sm.Finish();
      p->stops.push_back(st);
    }
  }
  m.Finish();
  // the path's ranges (one statement each), reported at the key's line
  Checker check;
  p->Check(check);
  if (!check.ok()) m.Throw(check.first());
}

Eigen::Vector2d ReadXy(StrictMap& m, const std::string& key, const Eigen::Vector2d& def) {
  std::vector<double> v;
  m.ReadVector(key, &v, 2, -1e5, 1e5);
  return v.empty() ? def : Eigen::Vector2d(v[0], v[1]);
}

void ParseScene(StrictMap m, sim::SceneOptions* o) {
  m.Read("road", &o->road);
  m.Read("road_width_m", &o->road_width_m);
  m.Read("road_grey", &o->road_grey);
  m.Read("road_surface", &o->road_surface);
  m.Read("forest_offset_m", &o->forest_offset_m);
  m.Read("forest_height_m", &o->forest_height_m);
  m.Read("trees_per_100m", &o->trees_per_100m);
  m.Read("parked_cars_per_100m", &o->parked_cars_per_100m);
  m.Read("post_spacing_m", &o->post_spacing_m);
  m.Read("guardrail", &o->guardrail);
  m.Read("barrier_share", &o->barrier_share);
  m.Read("moving_cars", &o->moving_cars);
  m.Read("moving_car_speed_mps", &o->moving_car_speed_mps);
  m.Read("pedestrians", &o->pedestrians);
  m.Read("shadows", &o->shadows);
  m.Read("sky_haze", &o->sky_haze);
  m.Read("run_out_m", &o->run_out_m);
  m.Read("verge_sward_width_m", &o->verge_sward_width_m);
  m.Finish();
  Checker check;
  o->Check(check);
  if (!check.ok()) m.Throw(check.first());
}

void ParseWorld(StrictMap w, const std::string& base_dir, Scenario* s) {
  {
    StrictMap o = w.Map("origin");
    double lat = gnss::RadToDeg(s->origin.lat_rad), lon = gnss::RadToDeg(s->origin.lon_rad);
    o.Read("lat_deg", &lat, -89.0, 89.0);
    o.Read("lon_deg", &lon, -180.0, 180.0);
    o.Read("h_m", &s->origin.h_m, -500.0, 9000.0);
    o.Finish();
    s->origin.lat_rad = gnss::DegToRad(lat);
    s->origin.lon_rad = gnss::DegToRad(lon);
  }
  sim::WorldOptions& o = s->world;
  w.ReadEnum("layout", &o.layout, {"campus", "urban_canyon", "open", "road"});
  if (o.layout == "road") sim::RoadLayoutDefaults(&o);  // the later keys override it
  {
    StrictMap u = w.Map("urban");
    u.Read("street_width_m", &o.urban.street_width_m);
    u.Read("height_min_m", &o.urban.height_min_m);
    u.Read("height_max_m", &o.urban.height_max_m);
    u.Finish();
  }
  o.min_ing = ReadXy(w, "min_m", o.min_ing);
  o.max_ing = ReadXy(w, "max_m", o.max_ing);
  w.Read("tile_m", &o.tile_m);
  std::vector<std::string> surfaces;
  for (const auto& k : sim::KnownSurfaces()) surfaces.push_back(k.name);
  w.ReadEnum("surface", &o.default_surface, surfaces);
  {
    StrictMap t = w.Map("terrain");
    t.Read("amplitude_m", &o.terrain_amplitude_m);
    t.Read("wavelength_m", &o.terrain_wavelength_m);
    t.Read("cell_m", &o.terrain_cell_m);
    t.Finish();
  }
  if (YAML::Node n = w.Node("patches")) {
    if (!n.IsSequence()) throw InputError(w.Error("patches", "expected a list of {min_m, max_m, surface}"));
    o.patches.clear();
    o.patches_given = true;
    int i = 0;
    for (const auto& pn : n) {
      StrictMap pm(pn, w.file(), w.Path("patches") + "[" + std::to_string(i++) + "]");
      sim::GroundPatch p;
      if (!pm.Has("min_m") || !pm.Has("max_m"))
        throw InputError(pm.Error("min_m", "expected both corners, min_m: [x, y] and max_m: [x, y]"));
      p.min_ing = ReadXy(pm, "min_m", p.min_ing);
      p.max_ing = ReadXy(pm, "max_m", p.max_ing);
      pm.ReadEnum("surface", &p.surface, surfaces);
      pm.Finish();
      o.patches.push_back(p);
    }
  }
  if (YAML::Node n = w.Node("buildings")) {
    if (!n.IsSequence()) throw InputError(w.Error("buildings", "expected a list of {centre_m, size_m, yaw_deg}"));
    o.buildings.clear();
    o.buildings_given = true;
    int i = 0;
    for (const auto& bn : n) {
      StrictMap bm(bn, w.file(), w.Path("buildings") + "[" + std::to_string(i++) + "]");
      sim::Building b;
      if (!bm.Has("centre_m") || !bm.Has("size_m"))
        throw InputError(bm.Error("centre_m", "expected centre_m: [x, y] and size_m: [length, width, height]"));
      b.centre_ing = ReadXy(bm, "centre_m", b.centre_ing);
      std::vector<double> size;
      bm.ReadVector("size_m", &size, 3);
      b.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
      bm.Read("yaw_deg", &b.yaw_deg, -360.0, 360.0);
      bm.Finish();
      o.buildings.push_back(b);
    }
  }
  ParseScene(w.Map("scene"), &o.scene);
  w.Read("include_mjcf", &o.include_mjcf);
  o.include_mjcf = ResolveScenarioPath(base_dir, o.include_mjcf);
  o.kinematic_occlusion_given = w.Has("kinematic_occlusion");
  w.Read("kinematic_occlusion", &o.kinematic_occlusion);
  w.Finish();
  Checker check;
  o.Check(check);
  if (!check.ok()) w.Throw(check.first());
}

void ParseVehicle(StrictMap v, Scenario* s) {
  std::vector<double> arm;
  v.ReadVector("lever_arm_m", &arm, 3, -10.0, 10.0);
  if (!arm.empty()) s->vehicle.r_rv_inv = Eigen::Vector3d(arm[0], arm[1], arm[2]);
  std::vector<double> cam;
  v.ReadVector("camera_position_m", &cam, 3, -10.0, 10.0);
  if (!cam.empty()) s->vehicle.r_cv_inv = Eigen::Vector3d(cam[0], cam[1], cam[2]);
  v.ReadEnum("dynamics", &s->dynamics, {"mujoco", "kinematic"});
  sim::VehicleOptions& o = s->vehicle;
  v.Read("mass_kg", &o.mass_kg);
  v.Read("wheel_mass_kg", &o.wheel_mass_kg);
  v.Read("wheelbase_m", &o.wheelbase_m);
  v.Read("track_m", &o.track_m);
  v.Read("wheel_radius_m", &o.wheel_radius_m);
  v.Read("wheel_kv", &o.wheel_kv);
  v.Read("wheel_torque_max_nm", &o.wheel_torque_max_nm);
  v.Read("wheel_armature_kgm2", &o.wheel_armature_kgm2);
  v.Read("mast_height_m", &o.mast_height_m, 0.0, 10.0);  // VehicleOptions does not check it
  v.Read("physics_dt_s", &s->ugv.physics_dt_s);
  v.Read("tip_angle_deg", &s->ugv.tip_angle_deg);
  v.Read("stuck_after_s", &s->ugv.stuck_after_s);
  {
    StrictMap f = v.Map("follower");
    sim::FollowerOptions& fo = s->ugv.follower;
    f.Read("lookahead_m", &fo.lookahead_m);
    f.Read("lookahead_time_s", &fo.lookahead_time_s);
    f.Read("yaw_rate_kp", &fo.yaw_rate_kp);
    f.Read("yaw_rate_ki", &fo.yaw_rate_ki);
    f.Read("speed_ki", &fo.speed_ki);
    f.Read("skid_factor", &fo.skid_factor);
    f.Finish();
  }
  v.Finish();
  // the vehicle's and the physics' ranges (the follower's under follower.)
  Checker check;
  o.Check(check);
  s->ugv.Check(check);
  if (!check.ok()) v.Throw(check.first());
}

void ParseCamera(StrictMap c, Scenario* s) {
  camera::StereoCameraOptions& o = s->camera;
  {  // the profile first: the keys below override it
    std::string name = "ideal";
    c.ReadEnum("profile", &name, camera::CameraProfileNames());
    camera::CameraProfile profile;
    camera::CameraProfileByName(name, &profile);  // a name ReadEnum accepted
    camera::ApplyCameraProfile(profile, &o);
    s->camera_profile = name;
    s->vehicle.camera_baseline_m = profile.baseline_m;
  }
  c.Read("enabled", &o.enabled);
  c.Read("rate_hz", &o.rate_hz);
  c.Read("width_px", &o.width_px);
  c.Read("height_px", &o.height_px);
  c.Read("hfov_deg", &o.hfov_deg);
  c.Read("write_images", &o.write_images);
  c.Read("in_memory", &o.in_memory);
  c.Read("sun", &o.sun);
  c.Read("sun_azimuth_deg", &o.sun_azimuth_deg);
  c.Read("sun_elevation_deg", &o.sun_elevation_deg);
  {
    StrictMap e = c.Map("effects");
    camera::ImageEffectsOptions& fx = o.effects;
    e.Read("noise", &fx.noise);
    e.Read("full_well_e", &fx.full_well_e);
    e.Read("read_noise_e", &fx.read_noise_e);
    e.Read("exposure", &fx.exposure);
    e.Read("exposure_sigma_log2", &fx.exposure_sigma_log2);
    e.Read("exposure_tau_s", &fx.exposure_tau_s);
    e.Read("vignetting", &fx.vignetting);
    e.Read("vignetting_strength", &fx.vignetting_strength);
    e.Read("motion_blur", &fx.motion_blur);
    e.Read("exposure_time_s", &fx.exposure_time_s);
    e.Read("optics_blur_px", &fx.optics_blur_px);
    e.Read("rectification_dy_px", &fx.rectification_dy_px);
    e.Read("rectification_roll_deg", &fx.rectification_roll_deg);
    e.Read("distortion_k1", &fx.distortion_k1);
    e.Finish();
  }
  c.Finish();
  // the camera's ranges (the effects' under effects.)
  Checker check;
  o.Check(check);
  if (!check.ok()) c.Throw(check.first());
  if (o.enabled) {
    s->world.procedural_textures = true;
    s->world.texture_seed = DeriveSeed(s->seed, "world_textures");  // SetScenarioSeed keeps it so
    if (o.sun) {
      const double az = o.sun_azimuth_deg * 3.14159265358979323846 / 180.0, el = o.sun_elevation_deg * 3.14159265358979323846 / 180.0;
      s->world.sun_given = true;
      s->world.sun_dir_ing = Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    }
    s->vehicle.camera_fovy_deg = o.FovyDeg();
    s->vehicle.camera_width_px = o.width_px;
    s->vehicle.camera_height_px = o.height_px;
  }
}

// An estimator of the user's own (docs/own_estimator.md): label, command, output, timeout_s and
// params (or params_file), written to {params}.
void ParseExternalEstimator(StrictMap& em, const YAML::Node& en, const std::string& base_dir, EstimatorRun* r) {
  r->method = Method::kExternal;
  if (em.Has("method"))
    throw InputError(em.Error("method", "an estimator with a command is your own; expected no method beside it"));
  if (!em.Has("label")) throw InputError(em.Error("label", "missing; an estimator with a command needs a label"));
  em.Read("label", &r->label);
  ExternalCommand& x = r->external;
  const YAML::Node cmd = em.Node("command");
  const auto bad_command = [&] {
    return InputError(em.ErrorAt(cmd, em.Path("command"),
                                 "expected a non-empty list of words: the program, then its arguments (no shell; "
                                 "placeholders {dataset}, {out}, {params}, {seed}, {params.KEY})"));
  };
  if (!cmd.IsSequence() || cmd.size() == 0) throw bad_command();
  for (const auto& w : cmd) {
    if (!w.IsScalar() || w.Scalar().empty()) throw bad_command();
    x.command.push_back(w.Scalar());
  }
  if (!em.Has("output")) throw InputError(em.Error("output", "missing; expected output: {file: F, format: ..., point: ...}"));
  StrictMap out = em.Map("output");
  out.Read("file", &x.output_file);
  const fs::path of(x.output_file);
  bool file_ok = !x.output_file.empty() && of.is_relative();
  for (const auto& part : of) file_ok = file_ok && part != "..";
  if (!file_ok)
    throw InputError(out.Error("file", "expected a file name relative to the estimator's folder {out}, without '..'"));
  std::string format = "auto", point;
  out.ReadEnum("format", &format, {"auto", "tum", "kitti", "rtklib_pos", "ecef_csv"});
  out.ReadEnum("point", &point, {"vehicle", "antenna"});
  out.Finish();
  x.format = ParseTrajectoryFormat(format, out.Path("format"));
  if (x.format == TrajectoryFormat::kKitti)
    throw InputError(out.Error("format", "kitti poses are scored against a KITTI truth, and a scenario's truth is its "
                                         "DATASET; expected tum, rtklib_pos or ecef_csv"));
  if (!point.empty()) x.point = ParseTrajectoryPoint(point, out.Path("point"));
  em.Read("timeout_s", &x.timeout_s, 0.1, 86400.0);
  em.Read("params_file", &r->params_file);
  r->params_file = ResolveScenarioPath(base_dir, r->params_file);
  if (YAML::Node p = em.Node("params")) {
    if (!p.IsMap()) throw InputError(em.ErrorAt(p, em.Path("params"), "expected a mapping of your estimator's parameters"));
    YAML::Emitter e;
    e << p;
    r->params_yaml = e.c_str();
  }
  em.Finish();
  if (!r->params_file.empty() && !r->params_yaml.empty())
    throw InputError(em.Error("params", "give params or params_file, not both"));
  (void)en;
}

void ParseEstimators(StrictMap& m, const std::string& base_dir, Scenario* s) {
  YAML::Node n = m.Node("estimators");
  if (!n) return;
  if (!n.IsSequence() || n.size() == 0)
    throw InputError(m.Error("estimators", "expected a non-empty list of methods or {method, label, params|params_file}"));
  s->estimators.clear();
  int i = 0;
  for (const auto& en : n) {
    const std::string path = "estimators[" + std::to_string(i++) + "]";
    EstimatorRun r;
    r.where = Where(m.file(), en.Mark().line + 1, path);
    if (en.IsScalar()) {
      if (!ParseMethod(en.Scalar(), &r.method))
        throw InputError(m.ErrorAt(en, path, "'" + en.Scalar() + "' is not one of: " + MethodList()));
    } else if (en.IsMap() && en["command"]) {
      StrictMap em(en, m.file(), path);
      ParseExternalEstimator(em, en, base_dir, &r);
    } else {
      StrictMap em(en, m.file(), path);
      if (!em.Has("method"))
        throw InputError(em.Error("method", "expected one of: " + MethodList() + " (or a command: your own estimator)"));
      em.ReadEnum("method", &r.method, MethodNames());
      em.Read("label", &r.label);
      em.Read("params_file", &r.params_file);
      r.params_file = ResolveScenarioPath(base_dir, r.params_file);
      if (YAML::Node p = em.Node("params")) {
        YAML::Emitter out;
        out << p;
        r.params_yaml = out.c_str();
      }
      em.Finish();
      if (!r.params_file.empty() && !r.params_yaml.empty())
        throw InputError(em.Error("params", "give params or params_file, not both"));
    }
    if (r.label.empty()) r.label = MethodName(r.method);
    bool ok = r.label.size() <= 40;
    for (char c : r.label) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+');
    if (!ok) throw InputError(m.ErrorAt(en, path + ".label", "expected 1 to 40 letters, digits, '_', '-' or '+'"));
    for (const auto& e : s->estimators)
      if (e.label == r.label)
        throw InputError(m.ErrorAt(en, path + ".label", "label '" + r.label + "' is used twice; give each run its own label"));
    s->estimators.push_back(r);
  }
}

void ParseEvaluation(StrictMap e, Scenario* s) {
  EvaluateOptions& o = s->evaluation;
  std::vector<double> lengths;
  e.ReadVector("segment_lengths_m", &lengths, 0);
  if (!lengths.empty()) o.segment_lengths_m = lengths;
  e.Read("segment_spacing_m", &o.segment_spacing_m);
  e.Read("segment_offset_m", &o.segment_offset_m);
  e.Read("align", &o.align);
  e.Read("vo_align_m", &o.vo_align_m);
  e.Finish();
  Checker check;
  o.Check(check);
  if (!check.ok()) e.Throw(check.first());
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& file, const std::string& base_dir) {
  Scenario s;
  s.file = file;
  s.hash = Fnv1a64(text);
  const YAML::Node root = ParseYaml(text, file);
  StrictMap m(root, file, "");
  m.Read("name", &s.name);
  {
    bool ok = !s.name.empty() && s.name.size() <= 60;
    for (char c : s.name) ok = ok && c >= 0x20 && c < 0x7f && c != '"' && c != '\\';
    if (!ok)
      throw InputError(m.Error("name", "expected 1 to 60 printable ASCII characters without quotes or backslashes"));
  }
  m.Read("seed", &s.seed);
  s.emulator.seeds.base = s.seed;
  ParseWorld(m.Map("world"), base_dir, &s);
  ParseVehicle(m.Map("vehicle"), &s);
  ParsePath(m.Map("path"), base_dir, &s.path);
  ParseGnss(m.Map("gnss"), base_dir, &s);
  {
    StrictMap t = m.Map("truth");
    t.Read("rate_hz", &s.truth_rate_hz, 0.1, 1000.0);
    t.Read("rtk_noise", &s.truth_rtk_noise);
    t.Finish();
  }
  ParseCamera(m.Map("camera"), &s);
  ParseEstimators(m, base_dir, &s);
  // the stereo methods need the images
  for (const auto& e : s.estimators)
    if (NeedsStereo(e.method) &&
        !(s.camera.enabled && s.camera.write_images))
      throw InputError(e.where + ": method " + MethodName(e.method) +
                       " needs stereo images; expected camera: {enabled: true} (with write_images: true)");
  ParseEvaluation(m.Map("evaluation"), &s);
  {
    std::vector<std::string> labels;
    for (const auto& e : s.estimators) labels.push_back(e.label);
    s.gates = ParseGates(&m, labels, s.evaluation.segment_lengths_m);
  }
  m.Finish();  // the emulator's ranges were checked by ParseGnss
  SetScenarioSeed(&s, s.seed);
  return s;
}

void SetScenarioSeed(Scenario* s, uint64_t seed) {
  s->seed = seed;
  s->emulator.seeds.base = seed;
  s->path.weave.seed = DeriveSeed(seed, "path_weave");
  if (s->world.procedural_textures) s->world.texture_seed = DeriveSeed(seed, "world_textures");
  s->world.scene.seed = DeriveSeed(seed, "scene_elements");
}

Scenario LoadScenario(const std::string& path) {
  const std::string text = ReadFileOrThrow(path);
  return ParseScenario(text, path, fs::path(path).parent_path().string());
}

}  // namespace gvo::tools
