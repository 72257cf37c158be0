#include "sim/scene_elements.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <mujoco/mujoco.h>

#include "sensors/common/rng.h"
#include "sim/mjcf_world.h"
#include "sim/world_textures.h"

namespace gvo::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kPaints = 6, kClothes = 4;
// The road's asphalt strip runs this far beyond each road edge (the shoulder).
constexpr double kShoulder_m = 0.5;

// One static geom of the scene.
struct Prop {
  std::string kind;  // what SceneCounts counts ("" for a part of an element counted already)
  std::string type;  // MuJoCo geom type
  Eigen::Vector3d pos = Eigen::Vector3d::Zero(), size = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  std::string material;
  bool visual_only = false;
};

struct Lanes {
  double lane_m, right_edge_m, left_edge_m;
};
Lanes LanesOf(const SceneOptions& o) {
  const double lane = 0.5 * o.road_width_m;
  return {lane, -0.5 * lane, 1.5 * lane};
}

double DistanceToLine(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  double d = 1e300;
  for (const auto& q : line) d = std::min(d, (q - p).norm());
  return d;
}

// A box along the centreline from s_a to s_b, centred `lateral_m` to the left, half width
// half_w: as long as the longer of its two edges' chords, so that a strip of them has no
// gaps on the outside of a bend (they overlap on the inside).
Prop StripBox(const std::vector<Eigen::Vector2d>& line, double s_a, double s_b, double lateral_m, double half_w,
              double half_h) {
  const CentrelinePoint a = PointOnCentreline(line, s_a, lateral_m), b = PointOnCentreline(line, s_b, lateral_m);
  double len = (b.p_ing - a.p_ing).norm();
  for (double e : {-half_w, half_w})
    len = std::max(len, (PointOnCentreline(line, s_b, lateral_m + e).p_ing -
                         PointOnCentreline(line, s_a, lateral_m + e).p_ing).norm());
  Prop p;
  p.type = "box";
  const Eigen::Vector2d c = 0.5 * (a.p_ing + b.p_ing), d = b.p_ing - a.p_ing;
  p.pos = Eigen::Vector3d(c.x(), c.y(), 0.0);
  p.size = Eigen::Vector3d(0.5 * len + 0.02, half_w, half_h);
  p.yaw_rad = d.squaredNorm() > 1e-12 ? std::atan2(d.y(), d.x()) : a.yaw_rad;
  return p;
}

class Placer {
 public:
  explicit Placer(const WorldOptions& w) : w_(w), o_(w.scene), line_(w.scene.centreline_ing), l_(LanesOf(w.scene)) {
    length_m_ = CentrelineLength(line_);
  }
  std::vector<Prop> Place() {
    if (line_.size() < 2) return {};
    if (o_.road) Road();
    if (o_.road && o_.verge_sward_width_m > 0.0) VergeSward();
    if (o_.forest_offset_m > 0.0) Forest();
    if (o_.barrier_share > 0.0) Barriers();
    if (o_.trees_per_100m > 0.0) Trees();
    if (o_.parked_cars_per_100m > 0.0) ParkedCars();
    if (o_.post_spacing_m > 0.0) Posts();
    if (o_.guardrail) Guardrail();
    return std::move(props_);
  }

 private:
  // Keeps p if its footprint centre lies in the world and at least `clear_m` from the path.
  bool Keep(Prop p, double clear_m, double base_z) {
    const Eigen::Vector2d xy = p.pos.head<2>();
    if (!w_.Contains(xy.x(), xy.y(), 1.0) || DistanceToLine(line_, xy) < clear_m) return false;
    p.pos.z() += w_.HeightAt(xy.x(), xy.y()) + base_z;
    props_.push_back(std::move(p));
    return true;
  }
  void Strip(const std::string& kind, double s_a, double s_b, double lateral, double half_w, double top_m,
             const std::string& material, bool visual_only, double half_h) {
    Prop p = StripBox(line_, s_a, s_b, lateral, half_w, half_h);
    p.kind = kind;
    p.material = material;
    p.visual_only = visual_only;
    const Eigen::Vector2d xy = p.pos.head<2>();
    if (!w_.Contains(xy.x(), xy.y(), 0.0)) return;
    // flat strips sit on the higher end of the ground under them
    const CentrelinePoint a = PointOnCentreline(line_, s_a, lateral), b = PointOnCentreline(line_, s_b, lateral);
    p.pos.z() = std::max(w_.HeightAt(a.p_ing.x(), a.p_ing.y()), w_.HeightAt(b.p_ing.x(), b.p_ing.y())) + top_m - half_h;
    props_.push_back(std::move(p));
  }
  void Road() {
    const double centre = 0.5 * (l_.right_edge_m + l_.left_edge_m), half_w = 0.5 * o_.road_width_m + kShoulder_m;
    for (double s = 0.0; s < length_m_; s += 2.0)
      Strip("road", s, std::min(s + 2.0, length_m_), centre, half_w, 0.01, "road", true, 0.005);
    // edge lines (solid, 15 cm) and the centre line (3 m dashes every 9 m, 12 cm), 3 mm proud
    for (double s = 0.0; s < length_m_; s += 2.0)
      for (double e : {l_.right_edge_m + 0.2, l_.left_edge_m - 0.2})
        Strip("marking", s, std::min(s + 2.0, length_m_), e, 0.075, 0.013, "marking", true, 0.0015);
    for (double s = 0.0; s + 3.0 < length_m_; s += 9.0)
      Strip("marking", s, s + 3.0, l_.right_edge_m + l_.lane_m, 0.06, 0.013, "marking", true, 0.0015);
  }
  // A strip of the sward on each verge, from the asphalt's outer edge (kShoulder_m beyond the
  // road edge) outwards, in 2 m sections as the road's (longer ones leave gaps on the inside
  // of a bend and overlap on the outside). Alternate sections lie 1 mm apart in height (5 and
  // 6 mm, under the road's top at 1 cm), so that where two overlap one of them is drawn, not
  // both in turn (z-fighting).
  void VergeSward() {
    const double half_w = 0.5 * o_.verge_sward_width_m;
    for (int side = 0; side < 2; ++side) {
      const double lat = side == 0 ? l_.right_edge_m - kShoulder_m - half_w : l_.left_edge_m + kShoulder_m + half_w;
      int i = 0;
      for (double s = 0.0; s < length_m_; s += 2.0, ++i)
        Strip("verge_sward", s, std::min(s + 2.0, length_m_), lat, half_w, 0.005 + 0.001 * (i % 2), "sward", true,
              0.0005);
    }
  }
  void Forest() {
    Rng rng(DeriveSeed(o_.seed, "scene_forest"));
    for (int side = 0; side < 2; ++side) {
      const double lat = side == 0 ? l_.right_edge_m - o_.forest_offset_m - 4.0 : l_.left_edge_m + o_.forest_offset_m + 4.0;
      for (double s = 0.0; s < length_m_; s += 10.0) {
        const double h = o_.forest_height_m * rng.Uniform(0.6, 1.4);
        Prop p = StripBox(line_, s, std::min(s + 10.0, length_m_), lat, 4.0, 0.5 * h);
        p.kind = "forest";
        p.material = "foliage";
        const double edge = side == 0 ? -l_.right_edge_m : l_.left_edge_m;
        if (!Keep(p, o_.forest_offset_m + edge, 0.5 * h - 0.3)) continue;
        // crowns on the section's top (an uneven skyline) and bulging from its face towards
        // the road at every height (depth edges within the canopy, as a real forest edge has)
        const double towards_road = side == 0 ? 1.0 : -1.0;
        for (int k = 0; k < 5; ++k) {
          const bool top = k < 2;
          const double out = top ? rng.Uniform(-2.0, 2.0) : 4.0 + rng.Uniform(-0.5, 2.5);
          const CentrelinePoint c = PointOnCentreline(line_, s + rng.Uniform(0.0, 10.0), lat + towards_road * out);
          const double r = top ? rng.Uniform(2.5, 5.0) : rng.Uniform(1.2, 3.0);
          // the draws in a fixed order (function arguments have none)
          const double z = top ? h - 0.3 : rng.Uniform(0.5, h - 0.5);
          const double rz = r * rng.Uniform(0.8, 1.5), yaw = rng.Uniform(0.0, kPi);
          Keep(Prop{"", "ellipsoid", Eigen::Vector3d(c.p_ing.x(), c.p_ing.y(), 0.0), Eigen::Vector3d(r, r, rz), yaw,
                    "foliage", false},
               0.0, z);
        }
      }
    }
  }
  void Barriers() {
    Rng rng(DeriveSeed(o_.seed, "scene_barriers"));
    int built = 0;
    for (double s = 0.0; s + 20.0 <= length_m_; s += 20.0) {
      if (rng.Uniform() >= o_.barrier_share) continue;
      Prop p = StripBox(line_, s, s + 20.0, l_.right_edge_m - 6.0, 0.15, 1.75);
      p.kind = built % 2 == 0 ? "barrier_repeated" : "barrier_bare";
      p.material = built % 2 == 0 ? "barrier_panels" : "concrete";
      if (Keep(p, 5.5, 1.75)) ++built;
    }
  }
  void Trees() {
    Rng rng(DeriveSeed(o_.seed, "scene_trees"));
    const double far = o_.forest_offset_m > 0.0 ? o_.forest_offset_m : 12.0;
    for (int side = 0; side < 2; ++side) {
      const int n = static_cast<int>(std::lround(o_.trees_per_100m * length_m_ / 100.0));
      for (int i = 0; i < n; ++i) {
        const double s = rng.Uniform(0.0, length_m_), out = rng.Uniform(std::min(2.5, far), far);
        const double lat = side == 0 ? l_.right_edge_m - out : l_.left_edge_m + out;
        const double trunk_h = rng.Uniform(1.5, 3.5), trunk_r = rng.Uniform(0.12, 0.3);
        const double r = rng.Uniform(1.5, 3.5), rz = r * rng.Uniform(1.0, 1.6);
        const CentrelinePoint c = PointOnCentreline(line_, s, lat);
        Prop trunk{"tree", "cylinder", Eigen::Vector3d(c.p_ing.x(), c.p_ing.y(), 0.0),
                   Eigen::Vector3d(trunk_r, 0.5 * trunk_h + 0.2, 0.0), 0.0, "bark", false};
        const double edge = side == 0 ? -l_.right_edge_m : l_.left_edge_m;  // the edge's distance from the path
        if (!Keep(trunk, out + edge - 0.5, 0.5 * trunk_h - 0.2)) continue;
        Prop crown{"", "ellipsoid", Eigen::Vector3d(c.p_ing.x(), c.p_ing.y(), 0.0), Eigen::Vector3d(r, r, rz),
                   rng.Uniform(0.0, kPi), "foliage", false};
        Keep(crown, 0.0, trunk_h + 0.7 * rz);
      }
    }
  }
  void ParkedCars() {
    Rng rng(DeriveSeed(o_.seed, "scene_parked_cars"));
    for (int side = 0; side < 2; ++side) {
      const int n = static_cast<int>(std::lround(o_.parked_cars_per_100m * length_m_ / 100.0));
      std::vector<double> at;
      for (int i = 0; i < n; ++i) at.push_back(rng.Uniform(0.0, length_m_));
      std::sort(at.begin(), at.end());
      double last = -1e300;
      for (double s : at) {
        const int paint = static_cast<int>(rng.UniformInt(0, kPaints - 1));
        if (s - last < 6.0) continue;  // no two cars in one bay
        last = s;
        const double lat = side == 0 ? l_.right_edge_m - 1.1 : l_.left_edge_m + 1.1;
        const CentrelinePoint c = PointOnCentreline(line_, s, lat);
        AddCar(c, "parked_car", paint, false);
      }
    }
  }
  void AddCar(const CentrelinePoint& c, const std::string& kind, int paint, bool visual_only) {
    const Eigen::Vector2d fwd(std::cos(c.yaw_rad), std::sin(c.yaw_rad));
    const Eigen::Vector2d cab = c.p_ing - 0.2 * fwd;
    const double clear = 0.5;
    Prop body{kind, "box", Eigen::Vector3d(c.p_ing.x(), c.p_ing.y(), 0.0), Eigen::Vector3d(2.2, 0.88, 0.35),
              c.yaw_rad, "paint_" + std::to_string(paint), visual_only};
    if (!Keep(body, clear, 0.6)) return;
    Keep(Prop{"", "box", Eigen::Vector3d(cab.x(), cab.y(), 0.0), Eigen::Vector3d(1.2, 0.8, 0.28), c.yaw_rad, "glass",
              visual_only},
         0.0, 1.23);
  }
  void Posts() {
    for (double s = 0.0; s < length_m_; s += o_.post_spacing_m)
      for (double lat : {l_.right_edge_m - 0.5, l_.left_edge_m + 0.5}) {
        const CentrelinePoint c = PointOnCentreline(line_, s, lat);
        const Eigen::Vector3d at(c.p_ing.x(), c.p_ing.y(), 0.0);
        if (Keep(Prop{"post", "box", at, Eigen::Vector3d(0.05, 0.06, 0.5), c.yaw_rad, "post", false}, 0.5, 0.5))
          Keep(Prop{"", "box", at, Eigen::Vector3d(0.052, 0.062, 0.06), c.yaw_rad, "post_band", false}, 0.0, 0.82);
      }
  }
  void Guardrail() {
    const double lat = l_.left_edge_m + 1.2;
    for (double s = 0.0; s < length_m_; s += 4.0) {
      Prop rail = StripBox(line_, s, std::min(s + 4.0, length_m_), lat, 0.03, 0.16);
      rail.kind = "guardrail";
      rail.material = "metal";
      Keep(rail, 1.0, 0.6);
      const CentrelinePoint c = PointOnCentreline(line_, s, lat + 0.08);
      Keep(Prop{"", "box", Eigen::Vector3d(c.p_ing.x(), c.p_ing.y(), 0.0), Eigen::Vector3d(0.05, 0.05, 0.35), c.yaw_rad,
                "post_band", false},
           1.0, 0.35);
    }
  }

  const WorldOptions& w_;
  const SceneOptions& o_;
  const std::vector<Eigen::Vector2d>& line_;
  const Lanes l_;
  double length_m_ = 0.0;
  std::vector<Prop> props_;
};

std::string Quat(double yaw) {
  return MjcfNumber(std::cos(0.5 * yaw)) + " 0 0 " + MjcfNumber(std::sin(0.5 * yaw));
}

std::string GeomXml(const std::string& name, const Prop& p, int visual_group) {
  std::ostringstream x;
  x << "    <geom name=\"" << name << "\" type=\"" << p.type << "\" pos=\"" << MjcfNumber(p.pos.x()) << " "
    << MjcfNumber(p.pos.y()) << " " << MjcfNumber(p.pos.z()) << "\" size=\"" << MjcfNumber(p.size.x());
  if (p.type == "cylinder" || p.type == "capsule") x << " " << MjcfNumber(p.size.y());
  if (p.type == "box" || p.type == "ellipsoid")
    x << " " << MjcfNumber(p.size.y()) << " " << MjcfNumber(p.size.z());
  x << "\" quat=\"" << Quat(p.yaw_rad) << "\" material=\"" << p.material << "\"";
  if (p.visual_only) x << " contype=\"0\" conaffinity=\"0\" group=\"" << visual_group << "\"";
  else x << " contype=\"0\" conaffinity=\"3\"";
  x << "/>\n";
  return x.str();
}

}  // namespace

bool SceneOptions::Any() const {
  return road || forest_offset_m > 0.0 || trees_per_100m > 0.0 || parked_cars_per_100m > 0.0 ||
         post_spacing_m > 0.0 || guardrail || barrier_share > 0.0 || moving_cars > 0 || pedestrians > 0;
}

void SceneOptions::Check(Checker c) const {
  c.Range("road_width_m", road_width_m, "[4, 30]");
  c.Range("road_grey", road_grey, "(0, 1]");
  c.Require("road_surface", road_surface == "pavement" || road_surface == "asphalt",
            "expected pavement or asphalt, got '" + road_surface + "'");
  c.Range("forest_offset_m", forest_offset_m, "[0, 200]");
  c.Range("forest_height_m", forest_height_m, "[2, 60]");
  c.Range("trees_per_100m", trees_per_100m, "[0, 100]");
  c.Range("parked_cars_per_100m", parked_cars_per_100m, "[0, 16]");
  c.Require("post_spacing_m", post_spacing_m == 0.0 || (post_spacing_m >= 2.0 && post_spacing_m <= 1000.0),
            "expected 0 (none) or a spacing in [2, 1000] m");
  c.Range("barrier_share", barrier_share, "[0, 1]");
  c.Range("moving_cars", moving_cars, "[0, 100]");
  c.Range("moving_car_speed_mps", moving_car_speed_mps, "[0, 60]");
  c.Range("pedestrians", pedestrians, "[0, 200]");
  c.Range("sky_haze", sky_haze, "[0, 1]");
  c.Range("run_out_m", run_out_m, "[0, 1000]");
  c.Range("verge_sward_width_m", verge_sward_width_m, "[0, 50]");
}

std::vector<Eigen::Vector2d> CentrelineWithRunOut(const std::vector<Eigen::Vector2d>& line, double run_out_m) {
  if (line.size() < 2 || !(run_out_m > 0.0)) return line;
  // the end directions over the last few metres, so that one short last step does not set them
  const auto direction = [&](size_t from, size_t to) {
    const Eigen::Vector2d d = line[to] - line[from];
    return d.norm() > 1e-9 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(1.0, 0.0);
  };
  const size_t n = line.size(), k = std::min<size_t>(5, n - 1);
  const Eigen::Vector2d back = direction(k, 0), ahead = direction(n - 1 - k, n - 1);
  const int steps = static_cast<int>(std::ceil(run_out_m));
  std::vector<Eigen::Vector2d> out;
  out.reserve(n + 2 * static_cast<size_t>(steps));
  for (int i = steps; i >= 1; --i) out.push_back(line.front() + back * std::min(run_out_m, static_cast<double>(i)));
  out.insert(out.end(), line.begin(), line.end());
  for (int i = 1; i <= steps; ++i) out.push_back(line.back() + ahead * std::min(run_out_m, static_cast<double>(i)));
  return out;
}

double CentrelineLength(const std::vector<Eigen::Vector2d>& line) {
  double l = 0.0;
  for (size_t i = 1; i < line.size(); ++i) l += (line[i] - line[i - 1]).norm();
  return l;
}

CentrelinePoint PointOnCentreline(const std::vector<Eigen::Vector2d>& line, double s, double lateral_m) {
  if (line.empty()) return {};
  const double len = CentrelineLength(line);
  if (line.size() < 2 || len <= 0.0) return {line.front(), 0.0};
  if (s < 0.0 || s > len) s = std::fmod(std::fmod(s, len) + len, len);  // wraps round the ends
  size_t i = 1;
  double s0 = 0.0;
  for (; i + 1 < line.size(); ++i) {
    const double seg = (line[i] - line[i - 1]).norm();
    if (s0 + seg >= s) break;
    s0 += seg;
  }
  const Eigen::Vector2d d = line[i] - line[i - 1];
  const double seg = d.norm();
  const Eigen::Vector2d u = seg > 0.0 ? Eigen::Vector2d(d / seg) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d left(-u.y(), u.x());
  const double f = seg > 0.0 ? std::clamp((s - s0) / seg, 0.0, 1.0) : 0.0;
  return {line[i - 1] + f * d + lateral_m * left, std::atan2(u.y(), u.x())};
}

std::vector<SceneActor> PlanActors(const SceneOptions& o) {
  std::vector<SceneActor> out;
  const double len = CentrelineLength(o.centreline_ing);
  if (len <= 0.0) return out;
  const Lanes l = LanesOf(o);
  Rng rng(DeriveSeed(o.seed, "scene_actors"));
  // moving cars: oncoming, in the left lane, spread along the road
  for (int i = 0; i < o.moving_cars; ++i)
    out.push_back({"scene_actor_car_" + std::to_string(i), true, rng.Uniform(0.0, len), -o.moving_car_speed_mps,
                   l.right_edge_m + 1.5 * l.lane_m});
  // pedestrians: on either verge, walking either way
  for (int i = 0; i < o.pedestrians; ++i) {
    const bool right = i % 2 == 0;
    const double dir = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    out.push_back({"scene_actor_pedestrian_" + std::to_string(i), false, rng.Uniform(0.0, len), 1.4 * dir,
                   right ? l.right_edge_m - 2.0 : l.left_edge_m + 2.5});
  }
  return out;
}

void WriteSceneMjcf(const WorldOptions& w, std::string* assets, std::string* bodies,
                    std::vector<std::pair<std::string, std::string>>* files) {
  const SceneOptions& o = w.scene;
  std::ostringstream a, b;
  const WorldTexture foliage = MakeFoliageTexture(o.seed);
  files->emplace_back(foliage.file, foliage.png);
  // the fine asphalt: 2048 px over 8 m, 3.9 mm a texel (KITTI's camera resolves 7 mm at 5 m)
  const bool asphalt = w.procedural_textures && o.road && o.road_surface == "asphalt";
  constexpr double kAsphaltTile_m = 8.0;
  const double road_tile_m = asphalt ? kAsphaltTile_m : w.textures.ground_tile_m;
  if (asphalt) {
    const WorldTexture t = MakeAsphaltTexture(o.seed, 2048, kAsphaltTile_m);
    files->emplace_back(t.file, t.png);
    a << "    <texture name=\"asphalt\" type=\"2d\" file=\"" << t.file << "\"/>\n";
  }
  a << "    <texture name=\"foliage\" type=\"cube\" file=\"" << foliage.file << "\"/>\n"
    << "    <material name=\"foliage\" texture=\"foliage\" texuniform=\"false\" specular=\"0.05\"/>\n"
    << "    <texture name=\"barrier_panels\" type=\"2d\" builtin=\"checker\" rgb1=\"0.58 0.58 0.55\" rgb2=\"0.46 0.46 "
       "0.44\" width=\"64\" height=\"64\"/>\n"
    << "    <material name=\"barrier_panels\" texture=\"barrier_panels\" texuniform=\"true\" texrepeat=\"1 1\"/>\n"
    // the road: the pavement texture or the fine asphalt, darkened by road_grey
    << "    <material name=\"road\" texture=\"" << (!w.procedural_textures ? "ground" : asphalt ? "asphalt" : "pavement")
    << "\" texuniform=\"true\" texrepeat=\"" << MjcfNumber(1.0 / road_tile_m) << " "
    << MjcfNumber(1.0 / road_tile_m) << "\" rgba=\"" << MjcfNumber(o.road_grey) << " " << MjcfNumber(o.road_grey) << " "
    << MjcfNumber(o.road_grey) << " 1\" specular=\"0.1\"/>\n"
    << "    <material name=\"concrete\" rgba=\"0.62 0.61 0.58 1\" specular=\"0.05\"/>\n"
    << "    <material name=\"marking\" rgba=\"0.92 0.92 0.9 1\" specular=\"0.2\"/>\n"
    << "    <material name=\"bark\" rgba=\"0.3 0.26 0.2 1\" specular=\"0\"/>\n"
    << "    <material name=\"metal\" rgba=\"0.66 0.68 0.7 1\" specular=\"0.6\"/>\n"
    << "    <material name=\"post\" rgba=\"0.93 0.93 0.92 1\"/>\n"
    << "    <material name=\"post_band\" rgba=\"0.06 0.06 0.06 1\"/>\n"
    << "    <material name=\"glass\" rgba=\"0.08 0.09 0.1 1\" specular=\"0.8\"/>\n"
    << "    <material name=\"skin\" rgba=\"0.8 0.62 0.5 1\"/>\n";
  // the verges' sward: 1024 px over 8 m (7.8 mm a texel)
  if (o.road && o.verge_sward_width_m > 0.0) {
    constexpr double kSwardTile_m = 8.0;
    if (w.procedural_textures) {
      const WorldTexture t = MakeSwardTexture(o.seed, 1024, kSwardTile_m);
      files->emplace_back(t.file, t.png);
      a << "    <texture name=\"sward\" type=\"2d\" file=\"" << t.file << "\"/>\n"
        << "    <material name=\"sward\" texture=\"sward\" texuniform=\"true\" texrepeat=\"" << MjcfNumber(1.0 / kSwardTile_m)
        << " " << MjcfNumber(1.0 / kSwardTile_m) << "\" specular=\"0.05\"/>\n";
    } else {
      a << "    <material name=\"sward\" rgba=\"0.3 0.5 0.25 1\"/>\n";
    }
  }
  Rng paint(DeriveSeed(o.seed, "scene_paints"));
  for (int i = 0; i < kPaints; ++i) {
    const double v = paint.Uniform(0.1, 0.9);
    a << "    <material name=\"paint_" << i << "\" rgba=\"" << MjcfNumber(v * paint.Uniform(0.7, 1.0)) << " "
      << MjcfNumber(v * paint.Uniform(0.7, 1.0)) << " " << MjcfNumber(v * paint.Uniform(0.7, 1.0))
      << " 1\" specular=\"0.5\"/>\n";
  }
  for (int i = 0; i < kClothes; ++i)
    a << "    <material name=\"clothes_" << i << "\" rgba=\"" << MjcfNumber(paint.Uniform(0.05, 0.7)) << " "
      << MjcfNumber(paint.Uniform(0.05, 0.7)) << " " << MjcfNumber(paint.Uniform(0.05, 0.7)) << " 1\"/>\n";
  std::map<std::string, int> serial;
  for (const Prop& p : Placer(w).Place()) {
    const std::string kind = p.kind.empty() ? "part" : p.kind;
    b << GeomXml("scene_" + kind + "_" + std::to_string(serial[kind]++), p, kVisualOnlyGroup);
  }
  Rng look(DeriveSeed(o.seed, "scene_actor_looks"));
  for (const SceneActor& act : PlanActors(o)) {
    b << "    <body name=\"" << act.body << "\" mocap=\"true\" pos=\"0 0 -100\">\n";
    Prop parts[2];
    if (act.car) {
      const int k = static_cast<int>(look.UniformInt(0, kPaints - 1));
      parts[0] = {"", "box", Eigen::Vector3d(0, 0, 0.6), Eigen::Vector3d(2.2, 0.88, 0.35), 0.0, "paint_" + std::to_string(k), true};
      parts[1] = {"", "box", Eigen::Vector3d(-0.2, 0, 1.23), Eigen::Vector3d(1.2, 0.8, 0.28), 0.0, "glass", true};
    } else {
      const int k = static_cast<int>(look.UniformInt(0, kClothes - 1));
      parts[0] = {"", "capsule", Eigen::Vector3d(0, 0, 0.9), Eigen::Vector3d(0.2, 0.55, 0), 0.0, "clothes_" + std::to_string(k), true};
      parts[1] = {"", "sphere", Eigen::Vector3d(0, 0, 1.62), Eigen::Vector3d(0.11, 0, 0), 0.0, "skin", true};
    }
    for (int i = 0; i < 2; ++i) b << "  " << GeomXml(act.body + "_" + std::to_string(i), parts[i], kVisualOnlyGroup);
    b << "    </body>\n";
  }
  *assets = a.str();
  *bodies = b.str();
}

void PoseActors(const mjModel* model, const std::vector<SceneActor>& actors, const WorldOptions& w, double t_s,
                mjData* data) {
  for (const SceneActor& act : actors) {
    const int body = mj_name2id(model, mjOBJ_BODY, act.body.c_str());
    if (body < 0 || model->body_mocapid[body] < 0) continue;
    const int m = model->body_mocapid[body];
    const CentrelinePoint c = PointOnCentreline(w.scene.centreline_ing, act.s0_m + act.speed_mps * t_s, act.lateral_m);
    const double yaw = c.yaw_rad + (act.speed_mps < 0.0 ? kPi : 0.0);
    data->mocap_pos[3 * m + 0] = c.p_ing.x();
    data->mocap_pos[3 * m + 1] = c.p_ing.y();
    data->mocap_pos[3 * m + 2] = w.HeightAt(c.p_ing.x(), c.p_ing.y());
    data->mocap_quat[4 * m + 0] = std::cos(0.5 * yaw);
    data->mocap_quat[4 * m + 1] = 0.0;
    data->mocap_quat[4 * m + 2] = 0.0;
    data->mocap_quat[4 * m + 3] = std::sin(0.5 * yaw);
  }
}

std::vector<std::pair<std::string, int>> SceneCounts(const WorldOptions& w) {
  std::map<std::string, int> n;
  for (const Prop& p : Placer(w).Place())
    if (!p.kind.empty()) ++n[p.kind];
  for (const SceneActor& a : PlanActors(w.scene)) ++n[a.car ? "moving_car" : "pedestrian"];
  return {n.begin(), n.end()};
}

}  // namespace gvo::sim
