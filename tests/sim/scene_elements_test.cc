#include "sim/scene_elements.h"

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "sim/mjcf_world.h"

namespace gvo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Eigen::Vector2d> StraightLine(double length_m) {
  std::vector<Eigen::Vector2d> line;
  for (double s = 0.0; s <= length_m + 1e-9; s += 1.0) line.emplace_back(s, 0.0);
  return line;
}

WorldOptions OpenWorld(const SceneOptions& scene) {
  WorldOptions w;
  w.layout = "open";
  w.terrain_amplitude_m = 0.0;
  w.min_ing = Eigen::Vector2d(-60.0, -80.0);
  w.max_ing = Eigen::Vector2d(260.0, 80.0);
  w.scene = scene;
  return w;
}

std::map<std::string, int> Counts(const WorldOptions& w) {
  std::map<std::string, int> n;
  for (const auto& [kind, count] : SceneCounts(w)) n[kind] = count;
  return n;
}

// Points along an L of two legs by hand: 5 m along the first leg 2 m to its left is (5, 2);
// 5 m into the second leg (heading +y, whose left is -x) 1 m left is (9, 5); s = -1 wraps to
// 1 m before the end.
TEST(SceneElements, PointsOnTheCentrelineByHand) {
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {10, 0}, {10, 10}};
  EXPECT_DOUBLE_EQ(CentrelineLength(line), 20.0);
  CentrelinePoint p = PointOnCentreline(line, 5.0, 2.0);
  EXPECT_NEAR((p.p_ing - Eigen::Vector2d(5, 2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p.yaw_rad, 0.0, 1e-12);
  p = PointOnCentreline(line, 15.0, 1.0);
  EXPECT_NEAR((p.p_ing - Eigen::Vector2d(9, 5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p.yaw_rad, 0.5 * kPi, 1e-12);
  p = PointOnCentreline(line, -1.0, 0.0);
  EXPECT_NEAR((p.p_ing - Eigen::Vector2d(10, 9)).norm(), 0.0, 1e-12);
}

// The run-out by hand: an L of two 10 m legs continued 3 m straight back from its start along
// -x and 2.5 m on from its end along +y (the last point exactly 2.5 m out); none leaves it as
// it is.
TEST(SceneElements, RunOutContinuesTheEndsByHand) {
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i <= 10; ++i) line.emplace_back(i, 0.0);
  for (int i = 1; i <= 10; ++i) line.emplace_back(10.0, i);
  EXPECT_EQ(CentrelineWithRunOut(line, 0.0), line);
  const std::vector<Eigen::Vector2d> a = CentrelineWithRunOut(line, 3.0);
  ASSERT_EQ(a.size(), line.size() + 6);
  EXPECT_NEAR((a[0] - Eigen::Vector2d(-3, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a[2] - Eigen::Vector2d(-1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a[3] - Eigen::Vector2d(0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a.back() - Eigen::Vector2d(10, 13)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(CentrelineLength(a), 26.0);
  const std::vector<Eigen::Vector2d> b = CentrelineWithRunOut(line, 2.5);
  ASSERT_EQ(b.size(), line.size() + 6);
  EXPECT_NEAR((b.front() - Eigen::Vector2d(-2.5, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((b.back() - Eigen::Vector2d(10, 12.5)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(CentrelineLength(b), 25.0);
}

// The counts follow the densities: on a straight 200 m road, trees_per_100m 5 gives
// 5 x 2 x 2 = 20 trees, posts every 50 m give s = 0, 50, 100, 150 on both sides (8), the
// road is 100 strips of 2 m and the dashed centre line one dash every 9 m (22).
TEST(SceneElements, CountsFollowTheDensities) {
  SceneOptions o;
  o.road = true;
  o.trees_per_100m = 5.0;
  o.post_spacing_m = 50.0;
  o.moving_cars = 3;
  o.pedestrians = 2;
  o.seed = 17;
  o.centreline_ing = StraightLine(200.0);
  const auto n = Counts(OpenWorld(o));
  EXPECT_EQ(n.at("tree"), 20);
  EXPECT_EQ(n.at("post"), 8);
  EXPECT_EQ(n.at("road"), 100);
  EXPECT_EQ(n.at("marking"), 2 * 100 + 22);
  EXPECT_EQ(n.at("moving_car"), 3);
  EXPECT_EQ(n.at("pedestrian"), 2);
  EXPECT_EQ(n.count("parked_car"), 0u);
  EXPECT_EQ(n.count("verge_sward"), 0u);
  // the sward: 2 m sections on both verges
  o.verge_sward_width_m = 8.0;
  EXPECT_EQ(Counts(OpenWorld(o)).at("verge_sward"), 2 * 100);
}

// The same seed gives the same world; another seed moves the trees.
TEST(SceneElements, DeterministicFromTheSeed) {
  WorldOptions w;
  RoadLayoutDefaults(&w);
  w.scene.seed = 5;
  w.scene.centreline_ing = StraightLine(100.0);
  const VehicleOptions v;
  const std::string a = BuildMjcf(w, v, Eigen::Vector2d::Zero(), 0.0, 0.002).xml;
  EXPECT_EQ(a, BuildMjcf(w, v, Eigen::Vector2d::Zero(), 0.0, 0.002).xml);
  w.scene.seed = 6;
  EXPECT_NE(a, BuildMjcf(w, v, Eigen::Vector2d::Zero(), 0.0, 0.002).xml);
  // without a scene, nothing of it is written
  const std::string none = BuildMjcf(WorldOptions{}, v, Eigen::Vector2d::Zero(), 0.0, 0.002).xml;
  EXPECT_EQ(none.find("scene_"), std::string::npos);
  EXPECT_EQ(none.find("foliage"), std::string::npos);
}

struct ModelDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// The compiled road world: nothing solid stands in the ego lane (every solid scene geom's
// centre is at least 1.9 m from the path, beyond the vehicle's half width), and the actors
// move along the road: an oncoming car 14 m against the path's direction in 1 s, in the left
// lane, a pedestrian 1.4 m on a verge.
TEST(SceneElements, ClearOfTheLaneAndActorsMoveAsPlanned) {
  WorldOptions w;
  RoadLayoutDefaults(&w);
  w.min_ing = Eigen::Vector2d(-60.0, -80.0);
  w.max_ing = Eigen::Vector2d(260.0, 80.0);
  w.scene.parked_cars_per_100m = 4.0;
  w.scene.pedestrians = 2;
  w.scene.seed = 9;
  w.scene.centreline_ing = StraightLine(200.0);
  const ModelPtr model = CompileMjcf(BuildMjcf(w, VehicleOptions{}, Eigen::Vector2d::Zero(), 0.0, 0.002), "test");
  int solid = 0;
  for (int g = 0; g < model->ngeom; ++g) {
    const char* name = mj_id2name(model.get(), mjOBJ_GEOM, g);
    if (!name || std::string(name).rfind("scene_", 0) != 0 || model->geom_group[g] == kVisualOnlyGroup) continue;
    ++solid;
    EXPECT_GE(std::abs(model->geom_pos[3 * g + 1]), 1.9) << name;
  }
  EXPECT_GT(solid, 50);
  const std::vector<SceneActor> actors = PlanActors(w.scene);
  ASSERT_EQ(static_cast<int>(actors.size()), w.scene.moving_cars + w.scene.pedestrians);
  ASSERT_EQ(model->nmocap, static_cast<int>(actors.size()));
  std::unique_ptr<mjData, ModelDeleter> data(mj_makeData(model.get()));
  auto where = [&](double t) {
    PoseActors(model.get(), actors, w, t, data.get());
    mj_kinematics(model.get(), data.get());
    std::vector<Eigen::Vector3d> out;
    for (const SceneActor& a : actors) {
      const int b = mj_name2id(model.get(), mjOBJ_BODY, a.body.c_str());
      out.emplace_back(data->xpos[3 * b], data->xpos[3 * b + 1], data->xpos[3 * b + 2]);
    }
    return out;
  };
  const auto p0 = where(3.0), p1 = where(4.0);
  for (size_t i = 0; i < actors.size(); ++i) {
    const Eigen::Vector3d d = p1[i] - p0[i];
    if (std::abs(d.x()) > 100.0) continue;  // wrapped round the road's end in this second
    if (actors[i].car) {
      EXPECT_NEAR(d.x(), -14.0, 1e-9) << actors[i].body;
      EXPECT_NEAR(p0[i].y(), 3.5, 1e-9);  // the oncoming lane: one lane of 3.5 m left of the path
    } else {
      EXPECT_NEAR(std::abs(d.x()), 1.4, 1e-9) << actors[i].body;
    }
    EXPECT_NEAR(d.y(), 0.0, 1e-9);
  }
}

TEST(SceneElements, RangesNameTheirKeys) {
  SceneOptions o;
  o.barrier_share = 1.5;
  std::string why;
  WorldOptions w;
  w.scene = o;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_NE(why.find("scene.barrier_share"), std::string::npos) << why;
  w.scene = SceneOptions{};
  w.scene.post_spacing_m = 1.0;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_NE(why.find("scene.post_spacing_m"), std::string::npos) << why;
  w.scene = SceneOptions{};
  w.scene.road_surface = "gravel";
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_NE(why.find("scene.road_surface"), std::string::npos) << why;
  EXPECT_NE(why.find("gravel"), std::string::npos) << why;
  w.scene = SceneOptions{};
  w.scene.run_out_m = -1.0;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_NE(why.find("scene.run_out_m"), std::string::npos) << why;
  w.scene = SceneOptions{};
  w.scene.verge_sward_width_m = 60.0;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_NE(why.find("scene.verge_sward_width_m"), std::string::npos) << why;
}

}  // namespace
}  // namespace gvo::sim
