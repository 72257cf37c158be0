#include "sim/mjcf_world.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"

namespace gvo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// MuJoCo's warnings (bad contacts, NaNs, a full buffer) fail the test that caused them.
void FailOnWarning(const char* msg) { ADD_FAILURE() << "MuJoCo warning: " << msg; }
class MujocoWarnings : public ::testing::Environment {
 public:
  void SetUp() override { mju_user_warning = FailOnWarning; }
};
const auto* const kWarnings = ::testing::AddGlobalTestEnvironment(new MujocoWarnings);

int IdOf(const mjModel* m, mjtObj type, const char* name) {
  const int id = mj_name2id(m, type, name);
  EXPECT_GE(id, 0) << "no '" << name << "' in the model";
  return id;
}

// Column c of a row-major 3x3 MuJoCo matrix: axis c of a frame, in the world.
Eigen::Vector3d Col(const mjtNum* mat, int c) { return Eigen::Vector3d(mat[c], mat[3 + c], mat[6 + c]); }
Eigen::Matrix3d Mat(const mjtNum* mat) {
  Eigen::Matrix3d C;
  for (int c = 0; c < 3; ++c) C.col(c) = Col(mat, c);
  return C;
}
Eigen::Vector3d Vec(const mjtNum* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// An open world (no buildings) with real relief, small tiles and two overlapping
// patches whose edges are not on the tile grid nor on the terrain cells.
WorldOptions HillyPatchedWorld() {
  WorldOptions w;
  w.layout = "open";
  w.min_ing = {-30.0, -20.0};
  w.max_ing = {50.0, 35.0};
  w.tile_m = 25.0;
  w.terrain_cell_m = 1.0;
  w.terrain_amplitude_m = 1.0;
  w.terrain_wavelength_m = 60.0;
  w.patches = {{{13.3, -7.9}, {31.7, 12.2}, "grass"}, {{25.0, 5.0}, {40.0, 20.0}, "snow_grass"}};
  w.patches_given = true;
  return w;
}

// Casts a ray straight down from 100 m above the point; the height it hits and the geom.
double RayDown(const mjModel* m, const mjData* d, double x, double y, int* geom) {
  const mjtNum pnt[3] = {x, y, 100.0}, vec[3] = {0.0, 0.0, -1.0};
  const mjtNum dist = mj_ray(m, d, pnt, vec, nullptr, 1, -1, geom);
  return dist < 0 ? -1e9 : 100.0 - dist;
}

using gvo::testing::ExpectInputError;

// The default campus world and vehicle compile in Debian's MuJoCo (2.2.2).
TEST(MjcfWorld, DefaultModelCompilesInMujoco222) {
  EXPECT_EQ(mj_version(), 222) << "the project targets Debian's MuJoCo 2.2.2";
  const WorldOptions w;
  const VehicleOptions v;
  std::string why;
  ASSERT_TRUE(w.IsValid(&why)) << why;
  ASSERT_TRUE(v.IsValid(&why)) << why;
  const MjcfModel mj = BuildMjcf(w, v, {0.0, 0.0}, 0.0, 0.002);
  const ModelPtr m = CompileMjcf(mj, "default");
  ASSERT_NE(m, nullptr);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.002);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);  // as the header says
  // every campus building is a geom
  for (size_t i = 0; i < CampusBuildings().size(); ++i)
    EXPECT_GE(mj_name2id(m.get(), mjOBJ_GEOM, ("building_" + std::to_string(i)).c_str()), 0) << i;
  // terrain with relief: one height field per tile (and its file)
  EXPECT_GT(m->nhfield, 0);
  EXPECT_EQ(static_cast<size_t>(m->nhfield), mj.files.size());
  // a step runs
  DataPtr d(mj_makeData(m.get()));
  for (int i = 0; i < 10; ++i) mj_step(m.get(), d.get());
  EXPECT_TRUE(std::isfinite(d->qpos[2]));
}

// Four hinge joints on the wheels, each driven by one velocity actuator with
// the vehicle's gain and limits; the wheels sit at the axle corners.
TEST(MjcfWorld, FourWheelHingesWithVelocityActuators) {
  VehicleOptions v;
  v.wheel_kv = 1234.0;
  v.wheel_torque_max_nm = 777.0;
  v.wheel_speed_max_radps = 9.5;
  v.wheelbase_m = 1.3;
  v.track_m = 0.9;
  const ModelPtr m = CompileMjcf(BuildMjcf(WorldOptions(), v, {0.0, 0.0}, 0.0, 0.002), "wheels");
  const int vehicle = IdOf(m.get(), mjOBJ_BODY, kVehicleBody);
  int hinges = 0;
  for (int j = 0; j < m->njnt; ++j) hinges += m->jnt_type[j] == mjJNT_HINGE;
  EXPECT_EQ(hinges, 4);
  EXPECT_EQ(m->nu, 4);
  const double sx[4] = {0.5, 0.5, -0.5, -0.5}, sy[4] = {0.5, -0.5, 0.5, -0.5};  // fl fr rl rr
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(kWheelNames[i]);
    const int j = IdOf(m.get(), mjOBJ_JOINT, kWheelNames[i]);
    const int a = IdOf(m.get(), mjOBJ_ACTUATOR, kWheelNames[i]);
    const int b = IdOf(m.get(), mjOBJ_BODY, kWheelNames[i]);
    ASSERT_TRUE(j >= 0 && a >= 0 && b >= 0);
    EXPECT_EQ(m->jnt_type[j], mjJNT_HINGE);
    EXPECT_EQ(m->jnt_bodyid[j], b);
    EXPECT_EQ(m->body_parentid[b], vehicle);
    // spins about the vehicle's y axis (the wheel body is not rotated)
    EXPECT_LT((Vec(m->jnt_axis + 3 * j) - Eigen::Vector3d::UnitY()).norm(), 1e-9);
    EXPECT_LT((Vec(m->body_pos + 3 * b) - Eigen::Vector3d(sx[i] * v.wheelbase_m, sy[i] * v.track_m, 0.0)).norm(),
              1e-9);
    // a velocity servo: force = kv (ctrl - qvel), i.e. gain kv and bias -kv on the velocity
    EXPECT_EQ(m->actuator_trntype[a], mjTRN_JOINT);
    EXPECT_EQ(m->actuator_trnid[2 * a], j);
    EXPECT_EQ(m->actuator_dyntype[a], mjDYN_NONE);
    EXPECT_DOUBLE_EQ(m->actuator_gainprm[a * mjNGAIN], v.wheel_kv);
    EXPECT_DOUBLE_EQ(m->actuator_biasprm[a * mjNBIAS + 1], 0.0);
    EXPECT_DOUBLE_EQ(m->actuator_biasprm[a * mjNBIAS + 2], -v.wheel_kv);
    EXPECT_TRUE(m->actuator_ctrllimited[a]);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a + 1], v.wheel_speed_max_radps);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a], -v.wheel_speed_max_radps);
    EXPECT_TRUE(m->actuator_forcelimited[a]);
    EXPECT_DOUBLE_EQ(m->actuator_forcerange[2 * a + 1], v.wheel_torque_max_nm);
    EXPECT_DOUBLE_EQ(m->actuator_forcerange[2 * a], -v.wheel_torque_max_nm);
  }
}

// The vehicle's bodies (chassis, mast, sensors, wheels) weigh mass_kg in total.
TEST(MjcfWorld, VehicleMassIsMassKg) {
  for (const double mass : {900.0, 431.5}) {
    VehicleOptions v;
    v.mass_kg = mass;
    v.wheel_mass_kg = mass / 40.0;
    const ModelPtr m = CompileMjcf(BuildMjcf(WorldOptions(), v, {0.0, 0.0}, 0.0, 0.002), "mass");
    const int vehicle = IdOf(m.get(), mjOBJ_BODY, kVehicleBody);
    double total = 0.0, wheels = 0.0;
    for (int b = 0; b < m->nbody; ++b)
      if (m->body_rootid[b] == vehicle) total += m->body_mass[b];
    for (const char* wn : kWheelNames) wheels += m->body_mass[IdOf(m.get(), mjOBJ_BODY, wn)];
    EXPECT_NEAR(total, mass, 1e-6 * mass);
    EXPECT_NEAR(m->body_subtreemass[vehicle], mass, 1e-6 * mass);
    EXPECT_NEAR(wheels, 4.0 * v.wheel_mass_kg, 1e-9 * mass);
    // everything else of the model is static
    EXPECT_NEAR(mj_getTotalmass(m.get()), mass, 1e-6 * mass);
  }
}

// The antenna site is a site of the vehicle body at r_rv_inv: posed in the
// world it is r_vg_ing + C_gv r_rv_inv.
TEST(MjcfWorld, AntennaSiteAtLeverArmInVehicleBody) {
  VehicleOptions v;
  v.r_rv_inv = {0.47, -0.13, 0.61};
  const double yaw = 0.7;
  const ModelPtr m = CompileMjcf(BuildMjcf(WorldOptions(), v, {3.0, -2.0}, yaw, 0.002), "antenna");
  DataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());
  const int vehicle = IdOf(m.get(), mjOBJ_BODY, kVehicleBody);
  const int s = IdOf(m.get(), mjOBJ_SITE, kAntennaSite);
  ASSERT_GE(s, 0);
  EXPECT_EQ(m->site_bodyid[s], vehicle);
  const Eigen::Matrix3d C_gv = Mat(d->xmat + 9 * vehicle);
  const Eigen::Vector3d r_vg = Vec(d->xpos + 3 * vehicle);
  EXPECT_NEAR(std::atan2(C_gv(1, 0), C_gv(0, 0)), yaw, 1e-9);
  EXPECT_NEAR(r_vg.x(), 3.0, 1e-9);
  EXPECT_NEAR(r_vg.y(), -2.0, 1e-9);
  EXPECT_LT((Vec(d->site_xpos + 3 * s) - (r_vg + C_gv * v.r_rv_inv)).norm(), 1e-9);
}

// The stereo pair: camera sites camera_baseline_m apart along the vehicle's
// y axis (left at r_cv_inv), and MuJoCo cameras there looking along the
// vehicle's +x (a MuJoCo camera looks down its -z; its y is up, its x right).
TEST(MjcfWorld, StereoCamerasBaselineAlongYLookingForward) {
  for (const double baseline : {0.24, 0.31}) {
    SCOPED_TRACE(baseline);
    VehicleOptions v;
    v.camera_baseline_m = baseline;
    const double yaw = -2.2;
    const ModelPtr m = CompileMjcf(BuildMjcf(WorldOptions(), v, {1.0, 4.0}, yaw, 0.002), "cameras");
    DataPtr d(mj_makeData(m.get()));
    mj_forward(m.get(), d.get());
    const int vehicle = IdOf(m.get(), mjOBJ_BODY, kVehicleBody);
    const Eigen::Matrix3d C_gv = Mat(d->xmat + 9 * vehicle);
    const Eigen::Vector3d r_vg = Vec(d->xpos + 3 * vehicle);
    const int sl = IdOf(m.get(), mjOBJ_SITE, kCameraLeft), sr = IdOf(m.get(), mjOBJ_SITE, kCameraRight);
    const int cl = IdOf(m.get(), mjOBJ_CAMERA, kCameraLeft), cr = IdOf(m.get(), mjOBJ_CAMERA, kCameraRight);
    ASSERT_TRUE(sl >= 0 && sr >= 0 && cl >= 0 && cr >= 0);
    const Eigen::Vector3d left = Vec(d->site_xpos + 3 * sl), right = Vec(d->site_xpos + 3 * sr);
    // the baseline in the vehicle frame: purely along +y, left minus right
    const Eigen::Vector3d b_inv = C_gv.transpose() * (left - right);
    EXPECT_LT((b_inv - Eigen::Vector3d(0.0, baseline, 0.0)).norm(), 1e-9) << b_inv.transpose();
    EXPECT_LT((C_gv.transpose() * (left - r_vg) - v.r_cv_inv).norm(), 1e-9);
    for (const int c : {cl, cr}) {
      const Eigen::Matrix3d C_gc = Mat(d->cam_xmat + 9 * c);
      EXPECT_LT((-C_gc.col(2) - C_gv.col(0)).norm(), 1e-9) << "camera does not look along vehicle +x";
      EXPECT_LT((C_gc.col(1) - C_gv.col(2)).norm(), 1e-9) << "camera up is not vehicle +z";
      EXPECT_LT((C_gc.col(0) + C_gv.col(1)).norm(), 1e-9) << "camera right is not vehicle -y";
      EXPECT_NEAR(m->cam_fovy[c], v.camera_fovy_deg, 1e-9);
    }
    EXPECT_LT((Vec(d->cam_xpos + 3 * cl) - left).norm(), 1e-9);
    EXPECT_LT((Vec(d->cam_xpos + 3 * cr) - right).norm(), 1e-9);
  }
}

// Rays cast straight down land on WorldOptions::HeightAt within 1 cm and on
// a ground geom with the friction of SurfaceAt: this checks the height-field
// orientation (row 0 at -y, column 0 at -x), each tile's own base height and
// scale, tiles cut at patch edges, and each tile's surface.
TEST(MjcfWorld, RaysDownHitTheTerrainHeightAndSurface) {
  const WorldOptions w = HillyPatchedWorld();
  std::string why;
  ASSERT_TRUE(w.IsValid(&why)) << why;
  const Eigen::Vector2d start(-25.0, -15.0);  // the vehicle is parked in a corner, out of the way
  const ModelPtr m = CompileMjcf(BuildMjcf(w, VehicleOptions(), start, 0.0, 0.002), "hills");
  EXPECT_GT(m->nhfield, 9);  // 4 x 3 grid tiles, cut further by the patch edges
  DataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());
  auto near_patch_edge = [&](double x, double y) {
    for (const auto& p : w.patches)
      for (double e : {p.min_ing.x(), p.max_ing.x()})
        if (std::fabs(x - e) < 0.05) return true;
    for (const auto& p : w.patches)
      for (double e : {p.min_ing.y(), p.max_ing.y()})
        if (std::fabs(y - e) < 0.05) return true;
    return false;
  };
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> ux(w.min_ing.x() + 0.01, w.max_ing.x() - 0.01);
  std::uniform_real_distribution<double> uy(w.min_ing.y() + 0.01, w.max_ing.y() - 0.01);
  int n = 0, n_surface = 0;
  double max_err = 0.0, h2 = 0.0;
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 600; ++i) pts.emplace_back(ux(rng), uy(rng));
  // and the tile corners and edges, where a wrong scale or base would show first
  for (double x = w.min_ing.x() + 0.01; x < w.max_ing.x(); x += 12.5) pts.emplace_back(x, w.min_ing.y() + 0.01);
  for (double y = w.min_ing.y() + 0.01; y < w.max_ing.y(); y += 5.0) pts.emplace_back(-5.0 + 1e-3, y);
  for (const auto& p : pts) {
    if ((p - start).norm() < 3.0) continue;
    int geom = -1;
    const double z = RayDown(m.get(), d.get(), p.x(), p.y(), &geom);
    ASSERT_GE(geom, 0) << "the ray at (" << p.x() << ", " << p.y() << ") hit nothing";
    const std::string name = mj_id2name(m.get(), mjOBJ_GEOM, geom);
    ASSERT_EQ(name.rfind("ground_", 0), 0u) << name;
    const double h = w.HeightAt(p.x(), p.y());
    EXPECT_NEAR(z, h, 0.01) << "at (" << p.x() << ", " << p.y() << ") in " << name;
    max_err = std::max(max_err, std::fabs(z - h));
    h2 += h * h;
    ++n;
    if (!near_patch_edge(p.x(), p.y())) {
      EXPECT_DOUBLE_EQ(m->geom_friction[3 * geom], w.SurfaceAt(p.x(), p.y()).friction)
          << "at (" << p.x() << ", " << p.y() << ")";
      ++n_surface;
    }
  }
  // the 1 cm tolerance means something only if the relief is much larger
  const double h_rms = std::sqrt(h2 / n);
  EXPECT_GT(h_rms, 0.25);
  // and the rays do see a wrong orientation: the same model with each tile's rows reversed (row 0 at +y)
  MjcfModel flipped = BuildMjcf(w, VehicleOptions(), start, 0.0, 0.002);
  for (auto& f : flipped.files) {
    int32_t hdr[2];
    std::memcpy(hdr, f.second.data(), 8);
    const size_t row = 4 * static_cast<size_t>(hdr[1]);
    std::string bytes = f.second;
    for (int r = 0; r < hdr[0]; ++r) bytes.replace(8 + r * row, row, f.second, 8 + (hdr[0] - 1 - r) * row, row);
    f.second = bytes;
  }
  const ModelPtr mf = CompileMjcf(flipped, "flipped");
  DataPtr df(mj_makeData(mf.get()));
  mj_forward(mf.get(), df.get());
  double flipped_err = 0.0;
  for (const auto& p : pts) {
    if ((p - start).norm() < 3.0) continue;
    int geom = -1;
    flipped_err = std::max(flipped_err, std::fabs(RayDown(mf.get(), df.get(), p.x(), p.y(), &geom) - w.HeightAt(p.x(), p.y())));
  }
  EXPECT_GT(flipped_err, 0.2);
  std::printf("rays down: %d points, max |z - HeightAt| %.4f m (terrain rms %.2f m; %.2f m with the rows reversed), "
              "%d surface checks\n", n, max_err, h_rms, flipped_err, n_surface);
}

// A patch's ground geom carries the patch's friction, the default surface
// elsewhere; later patches win; and a wheel standing on the patch makes
// contacts with that friction (MuJoCo takes the larger geom's, and the tyres
// carry less than any surface).
TEST(MjcfWorld, PatchGroundHasPatchFriction) {
  WorldOptions w = HillyPatchedWorld();
  w.terrain_amplitude_m = 0.0;  // flat: box tiles
  const Eigen::Vector2d start(20.0, 0.0);  // on the grass patch
  const ModelPtr m = CompileMjcf(BuildMjcf(w, VehicleOptions(), start, 0.0, 0.002), "patches");
  DataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());
  auto friction_at = [&](double x, double y) {
    int geom = -1;
    RayDown(m.get(), d.get(), x, y, &geom);
    EXPECT_GE(geom, 0);
    return geom < 0 ? -1.0 : m->geom_friction[3 * geom];
  };
  EXPECT_DOUBLE_EQ(friction_at(16.0, -5.0), 0.55);   // grass only
  EXPECT_DOUBLE_EQ(friction_at(28.0, 10.0), 0.35);   // both: the later snow_grass wins
  EXPECT_DOUBLE_EQ(friction_at(35.0, 15.0), 0.35);   // snow_grass only
  EXPECT_DOUBLE_EQ(friction_at(0.0, 0.0), 0.9);      // pavement
  EXPECT_DOUBLE_EQ(friction_at(45.0, -15.0), 0.9);
  // settle the vehicle on the grass and look at the wheel contacts
  for (int i = 0; i < 500; ++i) mj_step(m.get(), d.get());
  int wheel_contacts = 0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    for (const char* wn : kWheelNames) {
      const int g = mj_name2id(m.get(), mjOBJ_GEOM, wn);
      if (con.geom1 == g || con.geom2 == g) {
        EXPECT_DOUBLE_EQ(con.friction[0], 0.55) << wn;
        ++wheel_contacts;
      }
    }
  }
  EXPECT_GE(wheel_contacts, 4);
}

// A valid include_mjcf adds its geoms; a broken one (an unclosed tag) throws
// InputError carrying `what` and MuJoCo's message (the XML error and its line
// in the included file). MuJoCo's message names only the <include> element of
// the generated world.xml, not the included file: the caller names the file
// in `what`, as tools/simulate/simulate.cc does ("world.include_mjcf (PATH)").
class MjcfIncludeTest : public gvo::testing::ScratchDirTest {};

TEST_F(MjcfIncludeTest, IncludeAddsGeomsAndABrokenOneThrowsInputError) {
  WorldOptions w;
  w.layout = "open";
  w.include_mjcf = Write("extra/good.xml",
                         "<mujoco><worldbody><geom name=\"extra_box\" type=\"box\" size=\"1 1 1\" pos=\"5 5 1\"/>"
                         "</worldbody></mujoco>\n");
  {
    const ModelPtr m = CompileMjcf(BuildMjcf(w, VehicleOptions(), {0.0, 0.0}, 0.0, 0.002), "world.include_mjcf");
    EXPECT_GE(mj_name2id(m.get(), mjOBJ_GEOM, "extra_box"), 0);
  }
  w.include_mjcf = Write("extra/broken.xml",
                         "<mujoco>\n  <worldbody>\n    <geom name=\"extra_box\" type=\"box\" size=\"1 1 1\">\n"
                         "  </worldbody>\n</mujoco>\n");
  const MjcfModel mj = BuildMjcf(w, VehicleOptions(), {0.0, 0.0}, 0.0, 0.002);
  EXPECT_EQ(mj.include_mjcf, w.include_mjcf);  // already absolute
  const std::string what = "world.include_mjcf (" + w.include_mjcf + ")";
  try {
    CompileMjcf(mj, what);
    ADD_FAILURE() << "a broken include compiled";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    std::printf("broken include: %s\n", msg.c_str());
    EXPECT_EQ(msg.rfind(what + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find("broken.xml"), std::string::npos) << msg;
    // MuJoCo's own words: an include error, the XML error and its line (3) in broken.xml
    EXPECT_NE(msg.find("MuJoCo"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Include error"), std::string::npos) << msg;
    EXPECT_NE(msg.find("MISMATCHED_ELEMENT"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Line number=3"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
  // a missing one: here MuJoCo names the file itself
  w.include_mjcf = Path("extra/missing.xml");
  ExpectInputError([&] { CompileMjcf(BuildMjcf(w, VehicleOptions(), {0.0, 0.0}, 0.0, 0.002), "inc"); },
                   {"inc: ", "missing.xml"});
}

// WriteMjcf writes world.xml and the terrain files; MuJoCo loads the folder from disk.
TEST_F(MjcfIncludeTest, WrittenFolderLoadsFromDisk) {
  const MjcfModel mj = BuildMjcf(HillyPatchedWorld(), VehicleOptions(), {0.0, 0.0}, 0.0, 0.002);
  WriteMjcf(mj, Path("out"));
  char err[1000] = "";
  mjModel* m = mj_loadXML(Path("out/world.xml").c_str(), nullptr, err, sizeof(err));
  ASSERT_NE(m, nullptr) << err;
  const ModelPtr from_memory = CompileMjcf(mj, "memory");
  EXPECT_EQ(m->ngeom, from_memory->ngeom);
  EXPECT_EQ(m->nhfield, from_memory->nhfield);
  EXPECT_EQ(m->nhfielddata, from_memory->nhfielddata);
  for (int i = 0; i < m->nhfielddata; ++i) ASSERT_EQ(m->hfield_data[i], from_memory->hfield_data[i]) << i;
  mj_deleteModel(m);
}

// IsValid accepts the defaults and rejects each out-of-range value, naming it.
TEST(MjcfWorld, WorldOptionsIsValidRejectsOutOfRange) {
  std::string why;
  EXPECT_TRUE(WorldOptions().IsValid(&why)) << why;
  EXPECT_TRUE(HillyPatchedWorld().IsValid(&why)) << why;
  struct Case {
    const char* name;
    std::function<void(WorldOptions*)> edit;
    const char* expect;
  };
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {"layout", [](WorldOptions* w) { w->layout = "city"; }, "layout"},
      {"extent too small", [](WorldOptions* w) { w->max_ing = w->min_ing + Eigen::Vector2d(9.0, 50.0); }, "extent"},
      {"extent inverted", [](WorldOptions* w) { std::swap(w->min_ing, w->max_ing); }, "extent"},
      {"extent too large", [](WorldOptions* w) { w->max_ing.x() = w->min_ing.x() + 6000.0; }, "extent"},
      {"extent nan", [nan](WorldOptions* w) { w->min_ing.y() = nan; }, "extent"},
      {"tile small", [](WorldOptions* w) { w->tile_m = 1.0; }, "tile_m"},
      {"tile large", [](WorldOptions* w) { w->tile_m = 600.0; }, "tile_m"},
      {"cell small", [](WorldOptions* w) { w->terrain_cell_m = 0.1; }, "cell_m"},
      {"cell over tile", [](WorldOptions* w) { w->terrain_cell_m = w->tile_m + 1.0; }, "cell_m"},
      {"amplitude negative", [](WorldOptions* w) { w->terrain_amplitude_m = -0.1; }, "amplitude_m"},
      {"amplitude large", [](WorldOptions* w) { w->terrain_amplitude_m = 25.0; }, "amplitude_m"},
      {"amplitude nan", [nan](WorldOptions* w) { w->terrain_amplitude_m = nan; }, "amplitude_m"},
      {"wavelength", [](WorldOptions* w) { w->terrain_wavelength_m = 2.0; }, "wavelength_m"},
      {"surface", [](WorldOptions* w) { w->default_surface = "ice"; }, "ice"},
      {"patch empty", [](WorldOptions* w) { w->patches = {{{5.0, 5.0}, {5.0, 9.0}, "grass"}}; w->patches_given = true; }, "patches[0]"},
      {"patch surface", [](WorldOptions* w) { w->patches = {{{0, 0}, {1, 1}, "grass"}, {{0, 0}, {1, 1}, "mud"}}; w->patches_given = true; },
       "patches[1].surface"},
      {"building small", [](WorldOptions* w) { w->buildings = {Building{{0, 0}, {10.0, 0.2, 5.0}, 0.0}}; },
       "buildings[0]"},
      {"building large", [](WorldOptions* w) { w->buildings = {Building{{0, 0}, {10.0, 10.0, 2000.0}, 0.0}}; },
       "buildings[0]"},
  };
  for (const auto& c : cases) {
    WorldOptions w;
    c.edit(&w);
    why.clear();
    EXPECT_FALSE(w.IsValid(&why)) << c.name;
    EXPECT_NE(why.find(c.expect), std::string::npos) << c.name << ": " << why;
  }
}

// The Check names each key as the scenario does, under world: and vehicle:.
TEST(MjcfWorld, ChecksNameTheScenarioKeys) {
  std::string why;
  WorldOptions w;
  w.terrain_cell_m = w.tile_m + 1.0;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_EQ(why, "world.terrain.cell_m: expected at most tile_m");
  w = WorldOptions();
  w.buildings = {Building{{0, 0}, {10.0, 10.0, 2000.0}, 0.0}};
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_EQ(why, "world.buildings[0].size_m: value 2000 is out of range [0.5, 1000]");
  w = WorldOptions();
  w.patches = {{{0, 0}, {1, 1}, "mud"}};
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_EQ(why, "world.patches[0].surface: 'mud' is not one of: pavement, grass, snow_grass");
  VehicleOptions v;
  v.wheel_mass_kg = 0.2 * v.mass_kg;
  EXPECT_FALSE(v.IsValid(&why));
  EXPECT_EQ(why, "vehicle.wheel_mass_kg: expected the four wheels under 80 % of mass_kg");
  v = VehicleOptions();
  v.wheel_width_m = v.track_m;
  EXPECT_FALSE(v.IsValid(&why));
  EXPECT_EQ(why, "vehicle.wheel_width_m: expected less than track_m");
}

TEST(MjcfWorld, VehicleOptionsIsValidRejectsOutOfRange) {
  std::string why;
  EXPECT_TRUE(VehicleOptions().IsValid(&why)) << why;
  struct Case {
    const char* name;
    std::function<void(VehicleOptions*)> edit;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"mass small", [](VehicleOptions* v) { v->mass_kg = 5.0; }, "mass_kg"},
      {"mass nan", [](VehicleOptions* v) { v->mass_kg = std::nan(""); }, "mass_kg"},
      {"wheels too heavy", [](VehicleOptions* v) { v->wheel_mass_kg = 0.2 * v->mass_kg; }, "wheel_mass_kg"},
      {"wheel mass zero", [](VehicleOptions* v) { v->wheel_mass_kg = 0.0; }, "wheel_mass_kg"},
      {"wheelbase", [](VehicleOptions* v) { v->wheelbase_m = 0.1; }, "wheelbase_m"},
      {"track", [](VehicleOptions* v) { v->track_m = 12.0; }, "track_m"},
      {"radius", [](VehicleOptions* v) { v->wheel_radius_m = 0.01; }, "wheel_radius_m"},
      {"width over track", [](VehicleOptions* v) { v->wheel_width_m = v->track_m; }, "wheel_width_m"},
      {"chassis", [](VehicleOptions* v) { v->chassis_half_m.y() = 0.0; }, "chassis"},
      {"armature", [](VehicleOptions* v) { v->wheel_armature_kgm2 = -1.0; }, "armature"},
      {"kv", [](VehicleOptions* v) { v->wheel_kv = 0.0; }, "vehicle.wheel_kv: value 0 is out of range (0, inf)"},
      {"torque", [](VehicleOptions* v) { v->wheel_torque_max_nm = -5.0; }, "vehicle.wheel_torque_max_nm"},
      {"speed", [](VehicleOptions* v) { v->wheel_speed_max_radps = 0.0; }, "vehicle.wheel_speed_max_radps"},
      {"baseline", [](VehicleOptions* v) { v->camera_baseline_m = 0.0; }, "baseline"},
      {"fovy", [](VehicleOptions* v) { v->camera_fovy_deg = 175.0; }, "fovy"},
  };
  for (const auto& c : cases) {
    VehicleOptions v;
    c.edit(&v);
    why.clear();
    EXPECT_FALSE(v.IsValid(&why)) << c.name;
    EXPECT_NE(why.find(c.expect), std::string::npos) << c.name << ": " << why;
  }
}

// The explicit velocity servo of a free wheel is stable only for kv dt / I < 2;
// BuildMjcf refuses kv dt / I >= 1.5 and says what to change.
TEST(MjcfWorld, BuildMjcfRejectsTooStiffWheelGainForDt) {
  VehicleOptions v;
  const double inertia = v.wheel_armature_kgm2 + 0.5 * v.wheel_mass_kg * v.wheel_radius_m * v.wheel_radius_m;
  const double dt = 0.002;
  const double kv_limit = 1.5 * inertia / dt;
  v.wheel_kv = 1.01 * kv_limit;
  ExpectInputError([&] { BuildMjcf(WorldOptions(), v, {0.0, 0.0}, 0.0, dt); },
                   {"wheel_kv", "physics_dt_s", "wheel_armature_kgm2"});
  // the same gain is fine at a smaller step, and a gain just under the limit at this one
  EXPECT_NO_THROW(BuildMjcf(WorldOptions(), v, {0.0, 0.0}, 0.0, 0.5 * dt));
  v.wheel_kv = 0.99 * kv_limit;
  EXPECT_NO_THROW(BuildMjcf(WorldOptions(), v, {0.0, 0.0}, 0.0, dt));
  // or a heavier rotor
  v.wheel_kv = 1.01 * kv_limit;
  v.wheel_armature_kgm2 *= 1.1;
  EXPECT_NO_THROW(BuildMjcf(WorldOptions(), v, {0.0, 0.0}, 0.0, dt));
}

// Why the limit: a wheel spun up in the air with kv dt / I just under 2
// settles on its command; just over 2 its speed oscillates and grows (the
// explicit Euler step of the servo's damping). 1.5 leaves a margin.
TEST(MjcfWorld, WheelServoStabilityLimitIsReal) {
  auto final_error = [](double ratio) {
    VehicleOptions v;
    v.wheel_torque_max_nm = 1e9;  // no saturation hides the instability
    v.wheel_speed_max_radps = 1e3;
    const double dt = 0.002;
    const double inertia = v.wheel_armature_kgm2 + 0.5 * v.wheel_mass_kg * v.wheel_radius_m * v.wheel_radius_m;
    // build at a legal gain, then raise it in the compiled model (the check is BuildMjcf's)
    const ModelPtr m = CompileMjcf(BuildMjcf(WorldOptions(), v, {0.0, 0.0}, 0.0, dt), "servo");
    const int vehicle = mj_name2id(m.get(), mjOBJ_BODY, kVehicleBody);
    m->body_pos[3 * vehicle + 2] += 2.0;  // lift it into the air
    m->opt.gravity[2] = 0.0;             // and let it float, so heavy that the wheels' reaction does not move it
    m->body_mass[vehicle] *= 1e6;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * vehicle + k] *= 1e6;
    const int wheel = mj_name2id(m.get(), mjOBJ_BODY, kWheelNames[0]);
    // about the wheel's axis: the largest principal moment of the short cylinder
    const double I_wheel = m->dof_armature[m->jnt_dofadr[m->body_jntadr[wheel]]] +
                           Vec(m->body_inertia + 3 * wheel).maxCoeff();
    EXPECT_NEAR(I_wheel, inertia, 1e-6 * inertia);  // the inertia BuildMjcf's check assumes
    const double kv = ratio * I_wheel / dt;
    for (int a = 0; a < m->nu; ++a) {
      m->actuator_gainprm[a * mjNGAIN] = kv;
      m->actuator_biasprm[a * mjNBIAS + 2] = -kv;
    }
    DataPtr d(mj_makeData(m.get()));
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 3.0;
    for (int i = 0; i < 60; ++i) mj_step(m.get(), d.get());  // 0.12 s
    const int dof = m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, kWheelNames[0])];
    return std::fabs(d->qvel[dof] - 3.0);
  };
  const double stable = final_error(1.5), unstable = final_error(2.3);
  std::printf("wheel servo after 0.12 s: |speed error| %.3g rad/s at kv dt/I = 1.5, %.3g at 2.3\n", stable, unstable);
  EXPECT_LT(stable, 0.01);
  EXPECT_GT(unstable, 100.0);
}

}  // namespace
}  // namespace gvo::sim

namespace gvo::sim {
namespace {

// The urban_canyon layout against its description (docs/scenario.md): no
// building reaches into an 18 m street; each street face of a block is lined
// by facades over most of its length, 20 to 60 m tall, so a vertical ray cast
// down next to the facade line hits a roof; blocks cut by the extent are left
// out; and the layout compiles and its streets are clear for an mj_ray along them.
TEST(MjcfWorld, UrbanCanyonLinesNarrowStreetsWithTallFacades) {
  WorldOptions w;
  w.layout = "urban_canyon";
  w.terrain_amplitude_m = 0.0;
  w.min_ing = Eigen::Vector2d(-20.0, -20.0);
  w.max_ing = Eigen::Vector2d(300.0, 220.0);
  const auto b = w.EffectiveBuildings();
  ASSERT_FALSE(b.empty());
  double hmin = 1e9, hmax = 0.0;
  for (const auto& x : b) {
    hmin = std::min(hmin, x.size_m.z());
    hmax = std::max(hmax, x.size_m.z());
    const double x0 = x.centre_ing.x() - 0.5 * x.size_m.x(), x1 = x.centre_ing.x() + 0.5 * x.size_m.x();
    const double y0 = x.centre_ing.y() - 0.5 * x.size_m.y(), y1 = x.centre_ing.y() + 0.5 * x.size_m.y();
    EXPECT_GE(x0, -20.0);
    EXPECT_LE(x1, 300.0);
    for (int i = 0; i <= 2; ++i) EXPECT_TRUE(x1 <= 140.0 * i - 9.0 + 1e-9 || x0 >= 140.0 * i + 9.0 - 1e-9);
    for (int j = 0; j <= 2; ++j) EXPECT_TRUE(y1 <= 100.0 * j - 9.0 + 1e-9 || y0 >= 100.0 * j + 9.0 - 1e-9);
  }
  EXPECT_GE(hmin, 20.0);
  EXPECT_LE(hmax, 60.0);
  EXPECT_GT(hmax - hmin, 25.0);
  // the blocks inside the extent: x 9..131 and 149..271, y 9..91 and 109..191 (the third row is cut)
  const ModelPtr m = CompileMjcf(BuildMjcf(w, VehicleOptions{}, {-10.0, 0.0}, 0.0, 0.002), "urban");
  mjData* d = mj_makeData(m.get());
  mj_forward(m.get(), d);
  const mjtByte groups[6] = {1, 1, 1, 0, 1, 1};
  auto down_hits_roof = [&](double x, double y) {
    mjtNum p[3] = {x, y, 100.0}, v[3] = {0, 0, -1};
    int g = -1;
    const mjtNum dist = mj_ray(m.get(), d, p, v, groups, 1, -1, &g);
    const char* name = g >= 0 ? mj_id2name(m.get(), mjOBJ_GEOM, g) : nullptr;
    return dist > 0 && name && std::string(name).rfind("building_", 0) == 0 && 100.0 - dist >= 19.0;
  };
  // just inside each street face of the first block column
  for (double y_in : {9.5, 90.5, 109.5, 190.5}) {
    int lined = 0, n = 0;
    for (double x = 10.0; x < 131.0; x += 1.0, ++n) lined += down_hits_roof(x, y_in);
    EXPECT_GT(lined, 0.85 * n) << "the face next to y = " << y_in;
  }
  EXPECT_FALSE(down_hits_roof(60.0, 215.0)) << "the block cut by the extent is not built";
  // along the street y = 100 at 2 m height, nothing in the way for 250 m
  mjtNum p[3] = {5.0, 100.0, 2.0}, v[3] = {1, 0, 0};
  int g = -1;
  const mjtNum dist = mj_ray(m.get(), d, p, v, groups, 1, -1, &g);
  EXPECT_TRUE(dist < 0 || dist > 250.0) << dist;
  mj_deleteData(d);
}

// world.urban: a wider street keeps the centrelines and moves the facades to +-w/2;
// the lot heights span the given range.
TEST(MjcfWorld, UrbanCanyonStreetWidthAndHeights) {
  WorldOptions w;
  w.layout = "urban_canyon";
  w.min_ing = Eigen::Vector2d(-30.0, -30.0);
  w.max_ing = Eigen::Vector2d(300.0, 220.0);
  w.urban.street_width_m = 42.0;
  w.urban.height_min_m = 12.0;
  w.urban.height_max_m = 40.0;
  std::string why;
  ASSERT_TRUE(w.IsValid(&why)) << why;
  const auto b = w.EffectiveBuildings();
  ASSERT_FALSE(b.empty());
  double hmin = 1e9, hmax = 0.0, nearest_y = 1e9;
  for (const auto& x : b) {
    hmin = std::min(hmin, x.size_m.z());
    hmax = std::max(hmax, x.size_m.z());
    const double x0 = x.centre_ing.x() - 0.5 * x.size_m.x(), x1 = x.centre_ing.x() + 0.5 * x.size_m.x();
    const double y0 = x.centre_ing.y() - 0.5 * x.size_m.y(), y1 = x.centre_ing.y() + 0.5 * x.size_m.y();
    for (int i = 0; i <= 2; ++i) EXPECT_TRUE(x1 <= 140.0 * i - 21.0 + 1e-9 || x0 >= 140.0 * i + 21.0 - 1e-9);
    for (int j = 0; j <= 2; ++j) EXPECT_TRUE(y1 <= 100.0 * j - 21.0 + 1e-9 || y0 >= 100.0 * j + 21.0 - 1e-9);
    if (y0 >= 100.0) nearest_y = std::min(nearest_y, y0 - 100.0);
  }
  EXPECT_NEAR(nearest_y, 21.0, 1e-9);  // a facade on the street y = 100, 21 m from its centreline
  EXPECT_GE(hmin, 12.0);
  EXPECT_LE(hmax, 40.0);
  EXPECT_GT(hmax - hmin, 15.0);
  w.urban.street_width_m = 70.0;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_NE(why.find("world.urban.street_width_m"), std::string::npos);
  w.urban.street_width_m = 20.0;
  w.urban.height_min_m = 50.0;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_EQ(why, "world.urban.height_max_m: expected at least height_min_m");
}

}  // namespace
}  // namespace gvo::sim
