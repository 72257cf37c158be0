// Scene elements that stress a stereo VO as the field does (issue 21), placed
// along the path: a two-lane road with its markings, a forest edge and single
// trees, delineator posts, a guardrail, noise-barrier walls (half of them a
// repeated panel pattern, half bare: repeated and low-texture surfaces),
// parked cars, and actors that break VO's static-world assumption: moving
// cars and walking pedestrians.
//
// The path is the centre of the ego lane. Lateral offsets are to the left of
// the path's direction; lanes are road_width_m / 2 wide, the oncoming lane on
// the left (driving on the right, as in Karlsruhe, where KITTI was recorded).
// The right road edge is at -lane / 2, the left one at +1.5 lane.
//
// Everything is drawn from named streams of one seed (world.scene is seeded
// from the scenario), so the same scenario gives the same scene. Static
// elements are MuJoCo geoms; the road, its markings and the actors are
// visual only (they never block the sky, and the actors are not seen by the
// GNSS rays at all: moving cars do not shadow satellites here). Trees, cars,
// posts and walls block the sky like buildings. Each actor is a mocap body;
// PoseActors() moves them to time t before a frame is rendered.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sensors/common/validation.h"

struct mjModel_;
typedef struct mjModel_ mjModel;
struct mjData_;
typedef struct mjData_ mjData;

namespace gvo::sim {

struct WorldOptions;

struct SceneOptions {
  bool road = false;                   // the asphalt strip and its markings along the path
  double road_width_m = 7.0;           // two lanes
  double road_grey = 1.0;              // the road's asphalt: its texture times this
  std::string road_surface = "pavement";  // its texture: the world's pavement, or asphalt (fine-grained)
  double forest_offset_m = 0.0;        // a forest edge this far beyond each road edge; 0: none
  double forest_height_m = 14.0;       // its mean height (each 10 m section 0.6 to 1.4 times)
  double trees_per_100m = 0.0;         // single trees on each side, between the edge and the forest
  double parked_cars_per_100m = 0.0;   // on each side, on the shoulder
  double post_spacing_m = 0.0;         // delineator posts on both sides; 0: none (German roads: 50 m)
  bool guardrail = false;              // beyond the left (oncoming) edge
  double barrier_share = 0.0;          // share of the right side lined with 3.5 m walls, 6 m out
  int moving_cars = 0;                 // oncoming, in the left lane
  double moving_car_speed_mps = 12.0;
  int pedestrians = 0;                 // walking along the verges at 1.4 m/s
  bool shadows = false;                // the sun casts shadows (MuJoCo shadow map)
  double sky_haze = 0.0;               // 0: the default sky gradient; 1: white
  double run_out_m = 0.0;              // the scene continued this far past both ends of the path
  // Uncut grass on both verges of the road (with `road` only), this wide beyond its shoulder
  // (the sward texture, sim/world_textures.h, over the world's own grass); 0: none
  double verge_sward_width_m = 0.0;
  uint64_t seed = 0;                   // from the scenario (not a key)
  // The path's centreline in g, every metre (filled from the path by the simulation, not a key).
  std::vector<Eigen::Vector2d> centreline_ing;
  bool Any() const;
  // The ranges, each key by its scenario name under world.scene.
  void Check(Checker c) const;
};

// One moving element: arc length at t = 0, signed speed along the centreline
// (wrapping round its ends), lateral offset.
struct SceneActor {
  std::string body;  // its mocap body's name
  bool car = true;
  double s0_m = 0.0, speed_mps = 0.0, lateral_m = 0.0;
};
std::vector<SceneActor> PlanActors(const SceneOptions& scene);

// A point on the centreline: arc length s (wrapped into the line's length),
// offset `lateral_m` to the left; its heading (from x towards y).
struct CentrelinePoint {
  Eigen::Vector2d p_ing = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
};
CentrelinePoint PointOnCentreline(const std::vector<Eigen::Vector2d>& line, double s_m, double lateral_m);
double CentrelineLength(const std::vector<Eigen::Vector2d>& line);
// The path's centreline (points every metre or so, at least two) continued straight along its
// end directions by run_out_m before the first point and after the last, a point every metre:
// the scene then carries on out of view at the path's ends instead of stopping with the path.
std::vector<Eigen::Vector2d> CentrelineWithRunOut(const std::vector<Eigen::Vector2d>& line, double run_out_m);

// The MJCF: the scene's textures and materials (into `assets`, their PNG
// files into `files`), and its geoms and mocap bodies (into `bodies`).
void WriteSceneMjcf(const WorldOptions& world, std::string* assets, std::string* bodies,
                    std::vector<std::pair<std::string, std::string>>* files);

// Moves the actors' mocap bodies to time t_s (before mj_kinematics).
void PoseActors(const mjModel* model, const std::vector<SceneActor>& actors, const WorldOptions& world, double t_s,
                mjData* data);

// Counts of what WriteSceneMjcf placed, by kind ("tree", "parked_car", ...), for the tests and the report.
std::vector<std::pair<std::string, int>> SceneCounts(const WorldOptions& world);

}  // namespace gvo::sim
