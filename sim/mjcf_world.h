// The MuJoCo model of a run: a campus world (terrain tiles with their own
// friction, buildings) and a Grizzly-like skid-steer vehicle, generated as
// MJCF for MuJoCo 2.2.2 (Debian's version). The physics uses the Euler
// integrator (joint damping implicit): on this model it steps about 1.2x as
// fast as "implicit", whose velocity derivatives dominate a step here.
//
// Frames (DESIGN.md): the world frame is the local ENU frame g (x east,
// y north, z up). The vehicle body's origin is the vehicle frame v: the
// centre of the wheel axles, at axle height, x forward, y left, z up.
//
// The terrain is a smooth height field h(x, y) of a few sinusoids (mild
// slopes of a few per cent). It is cut into tiles at the edges of the ground
// patches, and intervals longer than tile_m are split evenly, so that each tile is one MuJoCo
// height field with one surface (pavement, grass, snow-covered grass) and its
// friction. MuJoCo normalises each height field to [0, 1]; each tile is
// therefore placed at its own lowest height and scaled by its own range, and
// neighbouring tiles meet exactly at their shared edge.
//
// The model opens in Debian's viewer (`mujoco-simulate`, package
// libmujoco-samples): WriteMjcf() writes world.xml and its terrain files
// into one folder.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sensors/common/validation.h"
#include "sim/scene_elements.h"
#include "sim/world_textures.h"

struct mjModel_;
typedef struct mjModel_ mjModel;

namespace gvo::sim {

// Surfaces and their Coulomb friction (sliding), MuJoCo's first friction term.
struct Surface {
  std::string name;
  double friction = 1.0;
};
// pavement 0.9, grass 0.55, snow_grass 0.35 (typical tyre-road values:
// dry asphalt 0.8-1.0, grass 0.4-0.6, packed snow 0.2-0.4).
const std::vector<Surface>& KnownSurfaces();

struct Building {
  Eigen::Vector2d centre_ing = Eigen::Vector2d::Zero();  // footprint centre in g (m)
  Eigen::Vector3d size_m{10.0, 10.0, 10.0};              // length along x, width along y, height
  double yaw_deg = 0.0;                                  // footprint rotation about z
};

struct GroundPatch {
  Eigen::Vector2d min_ing = Eigen::Vector2d::Zero();  // rectangle in g (m)
  Eigen::Vector2d max_ing = Eigen::Vector2d::Zero();
  std::string surface = "snow_grass";
};

inline constexpr double kUrbanStreetWidth_m = 18.0;
inline constexpr double kUrbanBlockPitchX_m = 140.0;
inline constexpr double kUrbanBlockPitchY_m = 100.0;
// The street width and the range of lot heights (world.urban); the defaults are the
// layout above, a canyon deeper than the UrbanNav route (docs/scenario.md, calibration).
struct UrbanCanyonOptions {
  double street_width_m = kUrbanStreetWidth_m;  // facade to facade, in [8, 60]
  double height_min_m = 20.0;                    // lot heights: min + (max - min) * a hash of the lot
  double height_max_m = 60.0;
};

struct WorldOptions {
  // "campus": the buildings of CampusBuildings() unless `buildings` is given;
  // "urban_canyon": UrbanCanyonBuildings() over the world's extent;
  // "open": no buildings unless given;
  // "road": a KITTI-like country road along the path (RoadLayoutDefaults()).
  std::string layout = "campus";
  UrbanCanyonOptions urban;           // the urban_canyon layout's street width and heights
  Eigen::Vector2d min_ing{-40.0, -40.0};  // the ground's extent in g (m)
  Eigen::Vector2d max_ing{120.0, 100.0};
  double tile_m = 80.0;               // terrain tile size (m); fewer tiles step faster
  double terrain_cell_m = 1.0;        // height-field resolution (m)
  double terrain_amplitude_m = 0.25;  // peak height of the hills (0 = flat)
  double terrain_wavelength_m = 60.0;
  std::string default_surface = "pavement";
  std::vector<GroundPatch> patches;   // later patches win where they overlap
  bool patches_given = false;         // `patches` replaces the layout's set
  std::vector<Building> buildings;
  bool buildings_given = false;       // `buildings` replaces the layout's set
  std::string include_mjcf;           // optional extra MJCF file (<mujoco> with bodies or geoms)
  // With vehicle dynamics "kinematic" (no physics), still build the world
  // and let its buildings block and reflect the sky along the exact path.
  // The urban_canyon layout defaults to true (kinematic_occlusion_given
  // false), the others to false.
  bool kinematic_occlusion = false;
  bool kinematic_occlusion_given = false;
  // For the cameras (scenario camera.enabled): the seeded procedural
  // textures of sim/world_textures.h instead of MuJoCo's builtin checker and
  // marks. Off keeps world.xml byte-identical to a run without a camera.
  // It also draws the height fields coarser, every visual_terrain_cell_m
  // (visual-only copies, kVisualOnlyGroup), and moves the physics height
  // fields to kPhysicsOnlyGroup, which the cameras do not draw.
  bool procedural_textures = false;
  uint64_t texture_seed = 0;
  WorldTextureOptions textures;
  double visual_terrain_cell_m = 4.0;
  // The sun (the directional light) from this direction (a unit vector in g
  // towards the sun) instead of the fixed default light; for the cameras.
  bool sun_given = false;
  Eigen::Vector3d sun_dir_ing{0.0, 0.0, 1.0};
  // Scene elements along the path (sim/scene_elements.h): none by default.
  SceneOptions scene;
  bool KinematicOcclusion() const { return kinematic_occlusion_given ? kinematic_occlusion : layout == "urban_canyon"; }
  // The ranges, each key by its scenario name under world: (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
  // The buildings of the run: the layout's or the given ones.
  std::vector<Building> EffectiveBuildings() const;
  std::vector<GroundPatch> EffectivePatches() const;
  double HeightAt(double x_m, double y_m) const;
  const Surface& SurfaceAt(double x_m, double y_m) const;
  bool Contains(double x_m, double y_m, double margin_m) const;
};

// The campus of the default world: buildings around the drives of the
// shipped scenarios, 12 to 22 m tall, and a snow-covered lawn inside the main
// loop (the paper drove on pavement and snow-covered grass).
std::vector<Building> CampusBuildings();
std::vector<GroundPatch> CampusPatches();

// An urban canyon (a Hong Kong-like street grid, the UrbanNav setting):
// streets 18 m wide from facade to facade, their centrelines along x at
// y = 0, 100, 200, ... m and along y at x = 0, 140, 280, ... m; each block
// between them is built up in two rows of lots 16 to 34 m wide (1 m gaps,
// a 2 m back lane), 20 to 60 m tall (a fixed hash of the lot, not a random
// stream: the layout is part of the world). Only blocks that lie wholly
// inside [min_ing, max_ing] are built, so open ground is left where the
// extent cuts a block.
std::vector<Building> UrbanCanyonBuildings(const Eigen::Vector2d& min_ing, const Eigen::Vector2d& max_ing,
                                           const UrbanCanyonOptions& options = {});

// The road layout (world.layout: road), applied when the layout is read, before
// the other world keys, which override it: grass outside the road, flat ground,
// no buildings, and the scene of a two-lane country road like the one of the
// shared KITTI clip: a forest edge 30 m beyond the road edges, single trees,
// uncut grass on the verges, delineator posts every 50 m, a guardrail, a few
// parked cars, oncoming traffic and a hazy, bright sky.
void RoadLayoutDefaults(WorldOptions* world);

// A number for MJCF: shortest round-trip form (10 significant digits), -0 and dust as 0.
std::string MjcfNumber(double x);

// A Grizzly-like skid-steer vehicle (Clearpath Grizzly: about 2 m long,
// 1.4 m wide, 900 kg, 0.33 m wheels).
struct VehicleOptions {
  double mass_kg = 900.0;         // total, wheels included
  double wheel_mass_kg = 20.0;
  double wheelbase_m = 1.10;      // front to rear axle
  double track_m = 1.10;          // left to right wheel centres
  double wheel_radius_m = 0.33;
  double wheel_width_m = 0.25;
  Eigen::Vector3d chassis_half_m{1.0, 0.45, 0.18};  // box half-sizes
  double chassis_centre_z_m = 0.12;                 // above the axles
  Eigen::Vector3d r_rv_inv{0.60, 0.0, 0.52};        // GPS antenna in v (m)
  Eigen::Vector3d mast_base_inv{0.15, 0.0, 0.30};   // sensor mast: a pole from here
  double mast_height_m = 1.25;                      // to here above its base
  double mast_radius_m = 0.05;
  Eigen::Vector3d r_cv_inv{0.35, 0.12, 1.45};       // left camera in v; the right is 0.24 m to its right
  double camera_baseline_m = 0.24;
  double camera_fovy_deg = 51.94;                   // 66 deg horizontal at 512x384
  int camera_width_px = 512;                        // image size (MuJoCo's offscreen buffer)
  int camera_height_px = 384;
  // Geared hub motors: the rotor's inertia times the gear ratio squared. It
  // also keeps the explicit (Euler) velocity servo stable: kv dt / I < 2.
  double wheel_armature_kgm2 = 5.0;
  double wheel_kv = 2500.0;                         // velocity actuator gain (N m s/rad)
  double wheel_torque_max_nm = 1500.0;
  double wheel_speed_max_radps = 12.0;
  // The ranges, each key by its scenario name under vehicle: (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

// An MJCF document and the files it refers to (terrain height fields).
struct MjcfModel {
  std::string xml;
  std::vector<std::pair<std::string, std::string>> files;  // name, bytes
  std::string include_mjcf;                               // absolute path or empty
};

// Builds the world and the vehicle, the vehicle at rest on the terrain at
// (x, y) with heading yaw (from x towards y), physics step dt.
MjcfModel BuildMjcf(const WorldOptions& world, const VehicleOptions& vehicle, const Eigen::Vector2d& start_ing,
                    double start_yaw_rad, double physics_dt_s);

struct MjModelDeleter {
  void operator()(mjModel* m) const;
};
using ModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;

// Compiles the model in memory. A broken model (including a broken
// include_mjcf) throws InputError with MuJoCo's message; `what` names the
// scenario key or file it came from.
ModelPtr CompileMjcf(const MjcfModel& model, const std::string& what);

// Writes world.xml and the terrain files into `dir` (created), atomically per file.
void WriteMjcf(const MjcfModel& model, const std::string& dir);

// Names in the model (the simulator and the tests look them up).
inline constexpr const char* kVehicleBody = "vehicle";
inline constexpr const char* kWheelNames[4] = {"wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"};
inline constexpr const char* kAntennaSite = "gps_antenna";
inline constexpr const char* kCameraLeft = "camera_left";
inline constexpr const char* kCameraRight = "camera_right";
// Geoms in this group are drawn but never block a line of sight.
inline constexpr int kVisualOnlyGroup = 3;
// Geoms in this group block lines of sight and touch the wheels but are not
// drawn by the cameras (the fine physics terrain of a camera run).
inline constexpr int kPhysicsOnlyGroup = 4;
// The geom groups the cameras draw (mjvOption.geomgroup).
inline constexpr unsigned char kCameraGeomGroups[6] = {1, 1, 1, 1, 0, 0};

}  // namespace gvo::sim
