#include "sim/mjcf_world.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

#include <mujoco/mujoco.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"

namespace gvo::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

bool Finite(const Eigen::Vector2d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

std::string N(double x) { return MjcfNumber(x); }
std::string V(const Eigen::Vector3d& v) { return N(v.x()) + " " + N(v.y()) + " " + N(v.z()); }

// Breakpoints along one axis: the world's edges and every patch edge, then
// any interval longer than a tile split evenly. Few tiles step faster.
std::vector<double> Breaks(double lo, double hi, double tile, const std::vector<double>& extra) {
  std::set<double> edges = {lo, hi};
  for (double e : extra)
    if (e > lo && e < hi) edges.insert(e);
  std::vector<double> merged;
  for (double x : edges)
    if (merged.empty() || x - merged.back() > 0.05) merged.push_back(x);  // merge slivers
  merged.back() = hi;
  std::vector<double> out = {merged.front()};
  for (size_t i = 1; i < merged.size(); ++i) {
    const double a = merged[i - 1], b = merged[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a) / tile - 1e-9)));
    for (int k = 1; k <= n; ++k) out.push_back(k == n ? b : a + (b - a) * k / n);
  }
  return out;
}

// MuJoCo's custom height-field file: int32 nrow, int32 ncol, float32 data,
// row-major, row 0 at -y and column 0 at -x (checked in the tests by rays).
std::string HfieldBytes(int nrow, int ncol, const std::vector<float>& data) {
  std::string bytes(8 + 4 * data.size(), '\0');
  const int32_t hdr[2] = {nrow, ncol};
  std::memcpy(bytes.data(), hdr, 8);
  std::memcpy(bytes.data() + 8, data.data(), 4 * data.size());
  return bytes;
}

}  // namespace

std::string MjcfNumber(double x) {
  std::ostringstream s;
  s.precision(10);
  s << (std::fabs(x) < 1e-12 ? 0.0 : x);
  return s.str();
}

void RoadLayoutDefaults(WorldOptions* w) {
  w->layout = "road";
  w->default_surface = "grass";
  w->terrain_amplitude_m = 0.0;
  SceneOptions& s = w->scene;
  s.road = true;
  s.road_grey = 0.75;
  s.forest_offset_m = 30.0;  // forest_height_m keeps its 14 m default
  s.trees_per_100m = 1.0;
  s.parked_cars_per_100m = 0.5;
  s.post_spacing_m = 50.0;
  s.guardrail = true;
  s.moving_cars = 6;
  s.moving_car_speed_mps = 14.0;
  s.sky_haze = 1.0;
  s.verge_sward_width_m = 8.0;
}

const std::vector<Surface>& KnownSurfaces() {
  static const std::vector<Surface> kSurfaces = {{"pavement", 0.9}, {"grass", 0.55}, {"snow_grass", 0.35}};
  return kSurfaces;
}

std::vector<Building> CampusBuildings() {
  // centre (x, y), size (x, y, height), yaw
  return {
      {{40.0, 72.0}, {70.0, 16.0, 20.0}, 0.0},    // north hall
      {{-22.0, 30.0}, {14.0, 60.0, 18.0}, 0.0},   // west laboratories
      {{100.0, 25.0}, {14.0, 34.0, 22.0}, 0.0},   // east tower
      {{35.0, -24.0}, {50.0, 12.0, 12.0}, 0.0},   // south block
      {{85.0, 70.0}, {16.0, 16.0, 14.0}, 30.0},   // north-east residence
  };
}

std::vector<GroundPatch> CampusPatches() {
  return {{{15.0, 20.0}, {55.0, 38.0}, "snow_grass"}};  // the lawn inside the main loop
}

namespace {
// SplitMix64's finaliser: a fixed, portable hash for the urban lots.
uint64_t Mix(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
double Unit(uint64_t key) { return static_cast<double>(Mix(key) >> 11) / 9007199254740992.0; }  // [0, 1)
}  // namespace

std::vector<Building> UrbanCanyonBuildings(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                           const UrbanCanyonOptions& uo) {
  std::vector<Building> out;
  const double w = uo.street_width_m, px = kUrbanBlockPitchX_m, py = kUrbanBlockPitchY_m;
  constexpr double kGap = 1.0, kLane = 2.0;
  const int i0 = static_cast<int>(std::floor(lo.x() / px)), i1 = static_cast<int>(std::ceil(hi.x() / px));
  const int j0 = static_cast<int>(std::floor(lo.y() / py)), j1 = static_cast<int>(std::ceil(hi.y() / py));
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      const double x0 = i * px + 0.5 * w, x1 = (i + 1) * px - 0.5 * w;
      const double y0 = j * py + 0.5 * w, y1 = (j + 1) * py - 0.5 * w;
      if (x0 < lo.x() || x1 > hi.x() || y0 < lo.y() || y1 > hi.y()) continue;
      const double depth = 0.5 * (y1 - y0 - kLane);
      for (int row = 0; row < 2; ++row) {
        const double yc = row == 0 ? y0 + 0.5 * depth : y1 - 0.5 * depth;
        // lots of 16 to 34 m along the street, the last one taking what is left
        double x = x0;
        for (int lot = 0; x < x1 - 1e-9; ++lot) {
          const uint64_t key = (static_cast<uint64_t>(static_cast<uint32_t>(i)) << 40) ^
                               (static_cast<uint64_t>(static_cast<uint32_t>(j)) << 20) ^
                               (static_cast<uint64_t>(row) << 16) ^ static_cast<uint64_t>(lot);
          double len = 16.0 + 18.0 * Unit(2 * key);
          if (x1 - (x + len + kGap) < 16.0) len = x1 - x;  // no sliver at the block's end
          const double height = uo.height_min_m + (uo.height_max_m - uo.height_min_m) * Unit(2 * key + 1);
          out.push_back({{x + 0.5 * len, yc}, {len, depth, height}, 0.0});
          x += len + kGap;
        }
      }
    }
  return out;
}

std::vector<GroundPatch> WorldOptions::EffectivePatches() const {
  if (patches_given) return patches;
  return layout == "campus" ? CampusPatches() : std::vector<GroundPatch>{};
}

std::vector<Building> WorldOptions::EffectiveBuildings() const {
  if (buildings_given) return buildings;
  if (layout == "urban_canyon") return UrbanCanyonBuildings(min_ing, max_ing, urban);
  return layout == "campus" ? CampusBuildings() : std::vector<Building>{};
}

void WorldOptions::Check(Checker c) const {
  c.Require("layout", layout == "campus" || layout == "open" || layout == "urban_canyon" || layout == "road",
            "'" + layout + "' is not one of: campus, urban_canyon, open, road");
  scene.Check(c.Scope("scene"));
  c.Require("max_m", Finite(min_ing) && Finite(max_ing) && (max_ing - min_ing).minCoeff() >= 10.0 &&
                         (max_ing - min_ing).maxCoeff() <= 5000.0,
            "expected the extent max_m - min_m to be 10 m to 5 km on both axes");
  c.Range("tile_m", tile_m, "[2, 500]");
  const Checker u = c.Scope("urban");
  u.Range("street_width_m", urban.street_width_m, "[8, 60]");
  u.Range("height_min_m", urban.height_min_m, "[1, 500]");
  u.Range("height_max_m", urban.height_max_m, "[1, 500]");
  u.Require("height_max_m", urban.height_max_m >= urban.height_min_m, "expected at least height_min_m");
  const Checker t = c.Scope("terrain");
  t.Range("amplitude_m", terrain_amplitude_m, "[0, 20]");
  t.Range("wavelength_m", terrain_wavelength_m, "[5, 10000]");
  t.Range("cell_m", terrain_cell_m, "[0.25, inf)");
  t.Require("cell_m", terrain_cell_m <= tile_m, "expected at most tile_m");
  std::string names;
  for (const auto& k : KnownSurfaces()) names += (names.empty() ? "" : ", ") + k.name;
  auto known = [](const std::string& s) {
    for (const auto& k : KnownSurfaces())
      if (k.name == s) return true;
    return false;
  };
  c.Require("surface", known(default_surface), "'" + default_surface + "' is not one of: " + names);
  for (size_t i = 0; i < patches.size(); ++i) {
    const Checker pc = c.Scope("patches[" + std::to_string(i) + "]");
    const auto& p = patches[i];
    pc.Require("max_m", Finite(p.min_ing) && Finite(p.max_ing) && (p.max_ing - p.min_ing).minCoeff() > 0.0,
               "expected max_m greater than min_m on both axes");
    pc.Require("surface", known(p.surface), "'" + p.surface + "' is not one of: " + names);
  }
  for (size_t i = 0; i < buildings.size(); ++i) {
    const Checker bc = c.Scope("buildings[" + std::to_string(i) + "]");
    const auto& b = buildings[i];
    bc.Require("centre_m", Finite(b.centre_ing), "expected a finite point");
    for (int k = 0; k < 3; ++k) bc.Range("size_m", b.size_m[k], "[0.5, 1000]");
  }
}

bool WorldOptions::IsValid(std::string* why) const { return IsValidBy(*this, "world", why); }

double WorldOptions::HeightAt(double x, double y) const {
  if (terrain_amplitude_m <= 0.0) return 0.0;
  const double k = 2.0 * kPi / terrain_wavelength_m;
  // Peak |h| <= amplitude; slopes <= amplitude * k * 1.2.
  const double h = 0.5 * std::sin(k * x + 0.7) * std::cos(0.77 * k * y) + 0.3 * std::sin(1.25 * k * (x + y) + 2.1) +
                   0.2 * std::cos(0.6 * k * (x - 0.5 * y));
  return terrain_amplitude_m * h;
}

const Surface& WorldOptions::SurfaceAt(double x, double y) const {
  std::string name = default_surface;
  for (const auto& p : EffectivePatches())
    if (x >= p.min_ing.x() && x <= p.max_ing.x() && y >= p.min_ing.y() && y <= p.max_ing.y()) name = p.surface;
  for (const auto& s : KnownSurfaces())
    if (s.name == name) return s;
  return KnownSurfaces().front();
}

bool WorldOptions::Contains(double x, double y, double margin) const {
  return x >= min_ing.x() + margin && x <= max_ing.x() - margin && y >= min_ing.y() + margin &&
         y <= max_ing.y() - margin;
}

void VehicleOptions::Check(Checker c) const {
  c.Range("mass_kg", mass_kg, "[10, 20000]");
  c.Range("wheel_mass_kg", wheel_mass_kg, "(0, inf)");
  c.Require("wheel_mass_kg", 4.0 * wheel_mass_kg < 0.8 * mass_kg, "expected the four wheels under 80 % of mass_kg");
  c.Range("wheelbase_m", wheelbase_m, "[0.2, 10]");
  c.Range("track_m", track_m, "[0.2, 10]");
  c.Range("wheel_radius_m", wheel_radius_m, "[0.05, 2]");
  c.Range("wheel_armature_kgm2", wheel_armature_kgm2, "[0, 1000]");
  c.Range("wheel_kv", wheel_kv, "(0, inf)");
  c.Range("wheel_torque_max_nm", wheel_torque_max_nm, "(0, inf)");
  // not scenario keys (the camera ones follow camera:)
  c.Range("wheel_width_m", wheel_width_m, "[0.02, inf)");
  c.Require("wheel_width_m", wheel_width_m < track_m, "expected less than track_m");
  c.Require("chassis_half_m", chassis_half_m.minCoeff() > 0.01, "expected each half-size over 0.01 m");
  c.Range("wheel_speed_max_radps", wheel_speed_max_radps, "(0, inf)");
  c.Range("camera_baseline_m", camera_baseline_m, "(0, 5)");
  c.Range("camera_fovy_deg", camera_fovy_deg, "(1, 170)");
  c.Range("camera_width_px", camera_width_px, "[16, 4096]");
  c.Range("camera_height_px", camera_height_px, "[16, 4096]");
}

bool VehicleOptions::IsValid(std::string* why) const { return IsValidBy(*this, "vehicle", why); }

namespace {

// The skybox and the materials: the seeded procedural textures (their PNGs into model->files)
// or MuJoCo's built-in ones.
void WriteMaterials(const WorldOptions& w, std::ostringstream& x, MjcfModel* out) {
  MjcfModel& model = *out;
  // the sky's gradient, hazed towards white by scene.sky_haze
  const double hz = w.scene.sky_haze;
  const Eigen::Vector3d top = (1.0 - hz) * Eigen::Vector3d(0.55, 0.7, 0.9) + hz * Eigen::Vector3d::Ones();
  const Eigen::Vector3d bottom = (1.0 - hz) * Eigen::Vector3d(0.95, 0.97, 1.0) + hz * Eigen::Vector3d::Ones();
  x << "  <asset>\n"
    << "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"" << V(top) << "\" rgb2=\"" << V(bottom)
    << "\" width=\"256\" height=\"256\"/>\n";
  if (w.procedural_textures) {
    // seeded textures (sim/world_textures.h); a ground texture spans textures.ground_tile_m
    const double rep = 1.0 / w.textures.ground_tile_m;
    for (const WorldTexture& t : MakeWorldTextures(w.texture_seed, w.textures)) {
      model.files.emplace_back(t.file, t.png);
      if (t.name == "horizon") {
        x << "    <texture name=\"horizon\" type=\"cube\" file=\"" << t.file << "\"/>\n"
          << "    <material name=\"horizon\" texture=\"horizon\" texuniform=\"false\" specular=\"0\" emission=\"0.6\"/>\n";
      } else if (t.name == "facade") {
        x << "    <texture name=\"facade\" type=\"cube\" file=\"" << t.file << "\"/>\n"
          << "    <material name=\"facade\" texture=\"facade\" texuniform=\"false\"/>\n";
      } else {
        x << "    <texture name=\"" << t.name << "\" type=\"2d\" file=\"" << t.file << "\"/>\n"
          << "    <material name=\"" << t.name << "\" texture=\"" << t.name << "\" texuniform=\"true\" texrepeat=\"" << N(rep)
          << " " << N(rep) << "\" specular=\"0.1\"/>\n";
      }
    }
  } else {
    x << "    <texture name=\"facade\" type=\"cube\" builtin=\"flat\" mark=\"random\" random=\"0.08\" rgb1=\"0.62 0.55 "
         "0.5\" rgb2=\"0.3 0.3 0.3\" markrgb=\"0.95 0.95 0.9\" width=\"512\" height=\"512\"/>\n"
      << "    <material name=\"facade\" texture=\"facade\" texuniform=\"true\" texrepeat=\"0.2 0.2\"/>\n"
      << "    <texture name=\"ground\" type=\"2d\" builtin=\"checker\" mark=\"random\" random=\"0.05\" "
         "rgb1=\"0.42 0.42 0.4\" rgb2=\"0.36 0.36 0.35\" markrgb=\"0.7 0.7 0.7\" width=\"512\" height=\"512\"/>\n"
      << "    <material name=\"pavement\" texture=\"ground\" texrepeat=\"8 8\"/>\n"
      << "    <material name=\"grass\" rgba=\"0.3 0.5 0.25 1\"/>\n"
      << "    <material name=\"snow_grass\" rgba=\"0.88 0.9 0.92 1\"/>\n";
  }
  x << "    <material name=\"body\" rgba=\"0.85 0.75 0.1 1\"/>\n"
    << "    <material name=\"tyre\" rgba=\"0.1 0.1 0.1 1\"/>\n";
}

// The terrain tiles: one height field per tile (a box where it is flat), their files into
// model->files; the hfield assets go to x, the geoms to geoms.
void WriteTerrain(const WorldOptions& w, std::ostringstream& x, std::ostringstream& geoms, MjcfModel* out) {
  MjcfModel& model = *out;
  std::vector<double> ex, ey;
  for (const auto& p : w.EffectivePatches()) {
    ex.push_back(p.min_ing.x());
    ex.push_back(p.max_ing.x());
    ey.push_back(p.min_ing.y());
    ey.push_back(p.max_ing.y());
  }
  const std::vector<double> bx = Breaks(w.min_ing.x(), w.max_ing.x(), w.tile_m, ex);
  const std::vector<double> by = Breaks(w.min_ing.y(), w.max_ing.y(), w.tile_m, ey);
  int tile = 0;
  for (size_t j = 0; j + 1 < by.size(); ++j) {
    for (size_t i = 0; i + 1 < bx.size(); ++i, ++tile) {
      const double x0 = bx[i], x1 = bx[i + 1], y0 = by[j], y1 = by[j + 1];
      const Surface& surf = w.SurfaceAt(0.5 * (x0 + x1), 0.5 * (y0 + y1));
      const std::string name = "ground_" + std::to_string(tile);
      const std::string fr = N(surf.friction) + " 0.005 0.0001";
      const int ncol = std::max(2, static_cast<int>(std::ceil((x1 - x0) / w.terrain_cell_m - 1e-9)) + 1);
      const int nrow = std::max(2, static_cast<int>(std::ceil((y1 - y0) / w.terrain_cell_m - 1e-9)) + 1);
      std::vector<double> z(static_cast<size_t>(nrow) * ncol);
      for (int r = 0; r < nrow; ++r)
        for (int c = 0; c < ncol; ++c)
          z[static_cast<size_t>(r) * ncol + c] =
              w.HeightAt(x0 + (x1 - x0) * c / (ncol - 1), y0 + (y1 - y0) * r / (nrow - 1));
      const auto [zmin, zmax] = std::minmax_element(z.begin(), z.end());
      const double hmin = *zmin, hmax = *zmax;
      const double range = hmax - hmin;
      if (range < 1e-4) {  // flat: a box whose top is the ground
        geoms << "    <geom name=\"" << name << "\" type=\"box\" pos=\"" << N(0.5 * (x0 + x1)) << " "
              << N(0.5 * (y0 + y1)) << " " << N(hmin - 0.25) << "\" size=\"" << N(0.5 * (x1 - x0)) << " "
              << N(0.5 * (y1 - y0)) << " 0.25\" contype=\"0\" conaffinity=\"1\" friction=\"" << fr << "\" material=\"" << surf.name << "\"/>\n";
        continue;
      }
      std::vector<float> h(z.size());
      for (size_t i = 0; i < z.size(); ++i) h[i] = static_cast<float>((z[i] - hmin) / range);
      const std::string file = "terrain_" + std::to_string(tile) + ".bin";
      model.files.emplace_back(file, HfieldBytes(nrow, ncol, h));
      x << "    <hfield name=\"" << name << "\" file=\"" << file << "\" size=\"" << N(0.5 * (x1 - x0)) << " "
        << N(0.5 * (y1 - y0)) << " " << N(range) << " 0.5\"/>\n";
      geoms << "    <geom name=\"" << name << "\" type=\"hfield\" hfield=\"" << name << "\" pos=\""
            << N(0.5 * (x0 + x1)) << " " << N(0.5 * (y0 + y1)) << " " << N(hmin) << "\" contype=\"0\" conaffinity=\"1\" friction=\"" << fr
            << "\" material=\"" << surf.name << "\"" << (w.procedural_textures ? " group=\"" + std::to_string(kPhysicsOnlyGroup) + "\"" : "")
            << "/>\n";
      if (!w.procedural_textures) continue;
      // what the cameras see: the same surface sampled every visual_terrain_cell_m (visual only);
      // drawing the physics height field costs llvmpipe about 15 ms per stereo pair on the campus
      const double cell = std::max(w.terrain_cell_m, w.visual_terrain_cell_m);
      const int vc = std::max(2, static_cast<int>(std::ceil((x1 - x0) / cell - 1e-9)) + 1);
      const int vr = std::max(2, static_cast<int>(std::ceil((y1 - y0) / cell - 1e-9)) + 1);
      std::vector<double> zv(static_cast<size_t>(vr) * vc);
      for (int r = 0; r < vr; ++r)
        for (int c = 0; c < vc; ++c)
          zv[static_cast<size_t>(r) * vc + c] = w.HeightAt(x0 + (x1 - x0) * c / (vc - 1), y0 + (y1 - y0) * r / (vr - 1));
      const auto [vmin_it, vmax_it] = std::minmax_element(zv.begin(), zv.end());
      const double vmin = *vmin_it, vrange = std::max(*vmax_it - vmin, 1e-6);
      std::vector<float> hv(zv.size());
      for (size_t i = 0; i < zv.size(); ++i) hv[i] = static_cast<float>((zv[i] - vmin) / vrange);
      const std::string vname = "ground_vis_" + std::to_string(tile), vfile = "terrain_vis_" + std::to_string(tile) + ".bin";
      model.files.emplace_back(vfile, HfieldBytes(vr, vc, hv));
      x << "    <hfield name=\"" << vname << "\" file=\"" << vfile << "\" size=\"" << N(0.5 * (x1 - x0)) << " "
        << N(0.5 * (y1 - y0)) << " " << N(vrange) << " 0.5\"/>\n";
      geoms << "    <geom name=\"" << vname << "\" type=\"hfield\" hfield=\"" << vname << "\" pos=\"" << N(0.5 * (x0 + x1))
            << " " << N(0.5 * (y0 + y1)) << " " << N(vmin) << "\" contype=\"0\" conaffinity=\"0\" group=\"" << kVisualOnlyGroup
            << "\" material=\"" << surf.name << "\"/>\n";
    }
  }
}

// The horizon: four visual-only walls 2 m outside the ground, 12 m high, their textured face
// towards the world (a box's +-y faces carry the cube image upright).
void WriteHorizon(const WorldOptions& w, std::ostringstream& x) {
  const Eigen::Vector2d lo = w.min_ing, hi = w.max_ing, mid = 0.5 * (lo + hi);
  const double lx = hi.x() - lo.x() + 8.0, ly = hi.y() - lo.y() + 8.0;
  struct Wall {
    double x, y, len, yaw;
  };
  const Wall walls[4] = {{mid.x(), hi.y() + 2.5, lx, 0.0}, {mid.x(), lo.y() - 2.5, lx, kPi},
                         {hi.x() + 2.5, mid.y(), ly, -0.5 * kPi}, {lo.x() - 2.5, mid.y(), ly, 0.5 * kPi}};
  for (int i = 0; i < 4; ++i)
    x << "    <geom name=\"horizon_" << i << "\" type=\"box\" pos=\"" << N(walls[i].x) << " " << N(walls[i].y) << " "
      << N(5.0) << "\" size=\"" << N(0.5 * walls[i].len) << " 0.5 7\" euler=\"0 0 " << N(walls[i].yaw)
      << "\" contype=\"0\" conaffinity=\"0\" group=\"" << kVisualOnlyGroup << "\" material=\"horizon\"/>\n";
}

// Buildings stand on the lowest point of their footprint's corners and reach 1 m below it.
void WriteBuildings(const WorldOptions& w, std::ostringstream& x) {
  const auto buildings = w.EffectiveBuildings();
  for (size_t i = 0; i < buildings.size(); ++i) {
    const auto& b = buildings[i];
    // Buildings stand on the lowest point of their footprint's corners and reach 1 m below it.
    double base = 1e300;
    for (double sx : {-0.5, 0.5})
      for (double sy : {-0.5, 0.5}) {
        const double a = b.yaw_deg * kPi / 180.0;
        const double px = b.centre_ing.x() + std::cos(a) * sx * b.size_m.x() - std::sin(a) * sy * b.size_m.y();
        const double py = b.centre_ing.y() + std::sin(a) * sx * b.size_m.x() + std::cos(a) * sy * b.size_m.y();
        base = std::min(base, w.HeightAt(px, py));
      }
    const double hz = 0.5 * (b.size_m.z() + 1.0);
    x << "    <geom name=\"building_" << i << "\" type=\"box\" pos=\"" << N(b.centre_ing.x()) << " "
      << N(b.centre_ing.y()) << " " << N(base - 1.0 + hz) << "\" size=\"" << N(0.5 * b.size_m.x()) << " "
      << N(0.5 * b.size_m.y()) << " " << N(hz) << "\" euler=\"0 0 " << N(b.yaw_deg * kPi / 180.0)
      << "\" contype=\"0\" conaffinity=\"3\" material=\"facade\"/>\n";
  }
}

// The vehicle: the chassis, the mast, the camera bar, the antenna and the cameras, and four
// hinge wheels.
void WriteVehicle(const WorldOptions& w, const VehicleOptions& v, const Eigen::Vector2d& start, double yaw,
                  std::ostringstream& x) {
  const double z0 = w.HeightAt(start.x(), start.y()) + v.wheel_radius_m + 0.02;
  const double chassis_mass = v.mass_kg - 4.0 * v.wheel_mass_kg - 8.0;  // mast and sensors: 8 kg
  x << "    <body name=\"" << kVehicleBody << "\" pos=\"" << N(start.x()) << " " << N(start.y()) << " " << N(z0)
    << "\" euler=\"0 0 " << N(yaw) << "\">\n"
    << "      <freejoint name=\"vehicle_free\"/>\n"
    << "      <geom name=\"chassis\" type=\"box\" size=\"" << V(v.chassis_half_m) << "\" pos=\"0 0 "
    << N(v.chassis_centre_z_m) << "\" mass=\"" << N(chassis_mass) << "\" contype=\"1\" conaffinity=\"0\" material=\"body\" friction=\"0.5 0.005 0.0001\"/>\n"
    << "      <geom name=\"mast\" type=\"cylinder\" fromto=\"" << V(v.mast_base_inv) << " "
    << V(v.mast_base_inv + Eigen::Vector3d(0, 0, v.mast_height_m)) << "\" size=\"" << N(v.mast_radius_m)
    << "\" mass=\"5\" contype=\"2\" conaffinity=\"0\" rgba=\"0.2 0.2 0.2 1\"/>\n";
  const Eigen::Vector3d cam_r = v.r_cv_inv - Eigen::Vector3d(0, v.camera_baseline_m, 0);
  const Eigen::Vector3d bar_c = 0.5 * (v.r_cv_inv + cam_r);
  x << "      <geom name=\"camera_bar\" type=\"box\" pos=\"" << V(bar_c - Eigen::Vector3d(0.03, 0, 0)) << "\" size=\"0.03 "
    << N(0.5 * v.camera_baseline_m + 0.04) << " 0.025\" mass=\"3\" contype=\"2\" conaffinity=\"0\" rgba=\"0.15 0.15 0.15 1\"/>\n"
    << "      <geom name=\"antenna\" type=\"cylinder\" pos=\"" << V(v.r_rv_inv - Eigen::Vector3d(0, 0, 0.01))
    << "\" size=\"0.08 0.01\" mass=\"0\" contype=\"0\" conaffinity=\"0\" group=\"" << kVisualOnlyGroup
    << "\" rgba=\"0.9 0.9 0.9 1\"/>\n"
    << "      <site name=\"" << kAntennaSite << "\" pos=\"" << V(v.r_rv_inv) << "\" size=\"0.02\"/>\n"
    << "      <site name=\"" << kCameraLeft << "\" pos=\"" << V(v.r_cv_inv) << "\" size=\"0.015\"/>\n"
    << "      <site name=\"" << kCameraRight << "\" pos=\"" << V(cam_r) << "\" size=\"0.015\"/>\n"
    // MuJoCo cameras look along -z with y up: x_cam = -y_v (right), y_cam = z_v (up).
    << "      <camera name=\"" << kCameraLeft << "\" pos=\"" << V(v.r_cv_inv) << "\" xyaxes=\"0 -1 0 0 0 1\" fovy=\""
    << N(v.camera_fovy_deg) << "\"/>\n"
    << "      <camera name=\"" << kCameraRight << "\" pos=\"" << V(cam_r) << "\" xyaxes=\"0 -1 0 0 0 1\" fovy=\""
    << N(v.camera_fovy_deg) << "\"/>\n";
  const double wx[4] = {0.5, 0.5, -0.5, -0.5}, wy[4] = {0.5, -0.5, 0.5, -0.5};
  for (int i = 0; i < 4; ++i) {
    x << "      <body name=\"" << kWheelNames[i] << "\" pos=\"" << N(wx[i] * v.wheelbase_m) << " "
      << N(wy[i] * v.track_m) << " 0\">\n"
      << "        <joint name=\"" << kWheelNames[i] << "\" type=\"hinge\" axis=\"0 1 0\" damping=\"1\" armature=\"" << N(v.wheel_armature_kgm2) << "\"/>\n"
      << "        <geom name=\"" << kWheelNames[i] << "\" type=\"cylinder\" size=\"" << N(v.wheel_radius_m) << " "
      << N(0.5 * v.wheel_width_m) << "\" euler=\"1.5707963267949 0 0\" mass=\"" << N(v.wheel_mass_kg)
      // the ground sets the friction: MuJoCo takes the larger of the two geoms'
      << "\" friction=\"0.05 0.005 0.0001\" condim=\"3\" contype=\"1\" conaffinity=\"0\" material=\"tyre\"/>\n"
      << "      </body>\n";
  }
}

}  // namespace

MjcfModel BuildMjcf(const WorldOptions& w, const VehicleOptions& v, const Eigen::Vector2d& start, double yaw,
                    double dt) {
  MjcfModel model;
  // The explicit velocity servo of a wheel in the air is stable while kv dt / I < 2.
  const double wheel_inertia = v.wheel_armature_kgm2 + 0.5 * v.wheel_mass_kg * v.wheel_radius_m * v.wheel_radius_m;
  if (v.wheel_kv * dt / wheel_inertia >= 1.5)
    throw InputError("vehicle: wheel_kv " + N(v.wheel_kv) + " is too stiff for physics_dt_s " + N(dt) +
                     " and a wheel inertia of " + N(wheel_inertia) +
                     " kg m^2; expected kv * dt / inertia < 1.5 (raise wheel_armature_kgm2 or lower wheel_kv)");
  std::ostringstream x;
  const Eigen::Vector2d centre = 0.5 * (w.min_ing + w.max_ing);
  const double extent = 0.5 * (w.max_ing - w.min_ing).norm();
  x << "<mujoco model=\"gvo_campus\">\n"
    << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "  <option timestep=\"" << N(dt) << "\" integrator=\"Euler\" gravity=\"0 0 -9.81\"/>\n"
    // Depth precision near the cameras: see MEASURED.md (the extent sets znear and zfar).
    << "  <statistic extent=\"" << N(std::min(extent, 100.0)) << "\" center=\"" << N(centre.x()) << " "
    << N(centre.y()) << " 0\"/>\n"
    // with scene elements, round geoms (crowns, trunks, people) at 12 x 8 facets, not MuJoCo's
    // 28 x 16: 20 % more pairs/s on the campus with them (alternating benchmark runs)
    << "  <visual>\n    <quality offsamples=\"0\"" << (w.scene.shadows ? " shadowsize=\"4096\"" : "")
    << (w.scene.Any() ? " numslices=\"12\" numstacks=\"8\"" : "")
    << "/>\n    <map znear=\"0.002\" zfar=\"30\"/>\n"
    << "    <global offwidth=\"" << v.camera_width_px << "\" offheight=\"" << v.camera_height_px << "\"/>\n  </visual>\n"
    ;
  WriteMaterials(w, x, &model);

  std::ostringstream geoms;
  WriteTerrain(w, x, geoms, &model);
  std::string scene_assets, scene_bodies;
  if (w.scene.Any()) WriteSceneMjcf(w, &scene_assets, &scene_bodies, &model.files);
  x << scene_assets << "  </asset>\n";
  if (!w.include_mjcf.empty()) {
    model.include_mjcf = std::filesystem::absolute(w.include_mjcf).string();
    x << "  <include file=\"" << model.include_mjcf << "\"/>\n";
  }

  // Collision bits: the ground (conaffinity 1) meets the wheels and the
  // chassis (contype 1); buildings (conaffinity 3) meet them and the mast
  // (contype 2), which never touches the ground. An included MJCF keeps
  // MuJoCo's defaults (1, 1) and meets the wheels and chassis.
  x << "  <worldbody>\n"
    << "    <light name=\"sun\" directional=\"true\" pos=\"0 0 50\" dir=\""
    << (w.sun_given ? V(-w.sun_dir_ing.normalized()) : std::string("0.3 0.2 -1")) << "\" diffuse=\"0.8 0.8 0.8\" "
       "castshadow=\"" << (w.scene.shadows ? "true" : "false") << "\"/>\n"
    << geoms.str() << scene_bodies;
  if (w.procedural_textures) WriteHorizon(w, x);
  WriteBuildings(w, x);

  WriteVehicle(w, v, start, yaw, x);
  x << "    </body>\n  </worldbody>\n  <actuator>\n";
  for (const char* wn : kWheelNames)
    x << "    <velocity name=\"" << wn << "\" joint=\"" << wn << "\" kv=\"" << N(v.wheel_kv) << "\" ctrlrange=\""
      << N(-v.wheel_speed_max_radps) << " " << N(v.wheel_speed_max_radps) << "\" forcerange=\""
      << N(-v.wheel_torque_max_nm) << " " << N(v.wheel_torque_max_nm) << "\"/>\n";
  x << "  </actuator>\n</mujoco>\n";
  model.xml = x.str();
  return model;
}

void MjModelDeleter::operator()(mjModel* m) const { mj_deleteModel(m); }

ModelPtr CompileMjcf(const MjcfModel& model, const std::string& what) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  auto add = [&](const std::string& name, const std::string& bytes) {
    if (mj_makeEmptyFileVFS(&vfs, name.c_str(), static_cast<int>(bytes.size())) != 0) {
      mj_deleteVFS(&vfs);
      throw std::runtime_error("MuJoCo virtual file system is full (" + name + ")");
    }
    const int i = mj_findFileVFS(&vfs, name.c_str());
    std::memcpy(vfs.filedata[i], bytes.data(), bytes.size());
  };
  add("world.xml", model.xml);
  for (const auto& f : model.files) add(f.first, f.second);
  char err[2000] = "";
  mjModel* m = mj_loadXML("world.xml", &vfs, err, sizeof(err));
  mj_deleteVFS(&vfs);
  if (!m) {
    std::string msg = err;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    for (auto& c : msg)
      if (c == '\n') c = ' ';
    if (!model.include_mjcf.empty() && msg.find("Include error") != std::string::npos)
      msg = "in the included file " + model.include_mjcf + ": " + msg;
    throw InputError(what + ": MuJoCo could not load the model: " + msg);
  }
  return ModelPtr(m);
}

void WriteMjcf(const MjcfModel& model, const std::string& dir) {
  std::filesystem::create_directories(dir);
  WriteFileAtomically(dir + "/world.xml", model.xml);
  for (const auto& f : model.files) WriteFileAtomically(dir + "/" + f.first, f.second);
}

}  // namespace gvo::sim
