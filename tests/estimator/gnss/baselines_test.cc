// The SPP and Doppler baselines on simulated drives: the integrated Doppler
// follows the true displacement, SPP is noisier epoch to epoch than Doppler
// drifts, the trajectories' frames, times, poses and lever arm are
// consistent, and unusable data is an InputError.
#include "estimator/gnss/baselines.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "sensors/gnss/constants.h"
#include "sim/path_trajectory.h"
#include "tests/testing/simulated.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace gvo::est {
namespace {

// The default scenario's 232 m drive at 1 m/s (scenarios/default.yaml) with
// thermal noise and a free-running receiver clock only. During the standstill
// at the start, an outage (epochs 1 to 3) leaves three satellites: no SPP
// fix, and Doppler carries the (zero) velocity.
constexpr const char* kNoiseDrive =
    "name: baselines-drive\nseed: 11\n"
    "path: {waypoints: [[0, 0], [60, 0], [60, 40], [10, 40], [10, 10], [45, 10], [45, 33]], speed_mps: 1.0}\n"
    "gnss:\n"
    "  errors: {all_enabled: false, noise: {enabled: true}, receiver_clock: {enabled: true}}\n"
    "  dropouts: [{start_s: 1, duration_s: 2.5, keep: 3}]\n";
// A shorter drive without any error but the receiver clock.
constexpr const char* kExactDrive =
    "name: baselines-exact\nseed: 12\n"
    "path: {waypoints: [[0, 0], [40, 0], [40, 25], [5, 25]], speed_mps: 1.0}\n"
    "gnss: {errors: {all_enabled: false, receiver_clock: {enabled: true}}}\n";

using testing::NoAtmosphere;
using testing::SimData;
using testing::Simulated;

// The truth epoch whose true reception time is nearest to t (epochs are 1 s apart).
const gnss::EpochTruth& TruthAt(const SimData& d, const gnss::GpsTime& t) {
  const gnss::EpochTruth* best = &d.sim.gnss.truth.front();
  for (const auto& e : d.sim.gnss.truth)
    if (std::abs(e.t_rx_true - t) < std::abs(best->t_rx_true - t)) best = &e;
  EXPECT_LT(std::abs(best->t_rx_true - t), 1e-3);
  return *best;
}

// The antenna in g according to an epoch's pose: T_vg^-1 applied to the lever arm.
Eigen::Vector3d AntennaFromPose(const EstimatedEpoch& e, const Eigen::Vector3d& r_rv_inv) {
  const Eigen::Matrix4d T_gv = Se3Inverse(e.T_vg);
  return T_gv.topLeftCorner<3, 3>() * r_rv_inv + T_gv.topRightCorner<3, 1>();
}

int CountValid(const SimData& d, const SppOptions& opt) {
  int n = 0;
  for (const auto& m : d.epochs) n += SolveSpp(m, d.sim.nav, opt, nullptr).valid;
  return n;
}

TEST(Baselines, DopplerFollowsTheTrueDisplacement) {
  const SimData& d = Simulated(kNoiseDrive);
  const SppOptions opt = NoAtmosphere();
  const Trajectory traj = RunDopplerTrajectory(d.epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, opt);
  ASSERT_GT(traj.epochs.size(), 100u);
  const Eigen::Vector3d r0_true = TruthAt(d, traj.epochs.front().t).r_antenna_ecef;
  const Eigen::Vector3d r0_est = traj.epochs.front().r_antenna_ecef;
  // distance travelled by the antenna, epoch by epoch
  double travelled = 0.0, worst_excess = 0.0;
  Eigen::Vector3d r_prev = r0_true;
  Eigen::Vector3d last_error = Eigen::Vector3d::Zero();
  for (const auto& e : traj.epochs) {
    const Eigen::Vector3d r_true = TruthAt(d, e.t).r_antenna_ecef;
    travelled += (r_true - r_prev).norm();
    r_prev = r_true;
    last_error = (e.r_antenna_ecef - r0_est) - (r_true - r0_true);
    worst_excess = std::max(worst_excess, last_error.norm() - 0.005 * travelled);
  }
  std::printf("Doppler: %.1f m travelled, final displacement error %.3f m (%.3f %%), worst excess over 0.5 %% %.3f m\n",
              travelled, last_error.norm(), 100.0 * last_error.norm() / travelled, worst_excess);
  EXPECT_GT(travelled, 0.9 * d.sim.path_length_m);
  // white Doppler noise of about 4 cm/s per epoch random-walks to about
  // 0.04 * sqrt(250) = 0.6 m (0.3 %) at the end
  EXPECT_LT(last_error.norm(), 0.005 * travelled);
  // and on the way, where the random walk is larger than 0.5 % of the (short) distance
  EXPECT_LT(worst_excess, 0.5);
}

TEST(Baselines, DopplerOnExactDataHasOnlyTheTrapezoidError) {
  // The trapezoidal rule is exact while the velocity is linear in time. In a
  // 3 m turn at 1 m/s (1/3 rad per epoch) a step falls short of the chord by
  // v dt (sin(th/2) / (th/2) - cos(th/2)) = 9 mm, about 4 cm per 90 deg turn;
  // where the acceleration switches on or off, by up to a dt^2 / 8 = 6 cm.
  const SimData& d = Simulated(kExactDrive);
  const Trajectory traj = RunDopplerTrajectory(d.epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, NoAtmosphere());
  ASSERT_EQ(traj.epochs.size(), d.epochs.size());
  const Eigen::Vector3d r0_true = d.sim.gnss.truth.front().r_antenna_ecef;
  const Eigen::Vector3d r0_est = traj.epochs.front().r_antenna_ecef;
  EXPECT_LT((r0_est - r0_true).norm(), 1e-3);
  double worst = 0.0;
  for (size_t k = 0; k < traj.epochs.size(); ++k) {
    const Eigen::Vector3d r_true = d.sim.gnss.truth[k].r_antenna_ecef;
    const Eigen::Vector3d e = (traj.epochs[k].r_antenna_ecef - r0_est) - (r_true - r0_true);
    worst = std::max(worst, e.norm());
    // two steps of the time tag's resolution (about 6e-11 s at this time of week)
    EXPECT_NEAR(traj.epochs[k].t - d.sim.gnss.truth[k].t_rx_true, 0.0, 2e-10);
  }
  std::printf("Doppler on exact data: worst displacement error %.4f m over %.0f m\n", worst, d.sim.path_length_m);
  EXPECT_LT(worst, 0.2);
  // SPP on the same data is exact
  const Trajectory spp = RunSppTrajectory(d.epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, NoAtmosphere());
  ASSERT_EQ(spp.epochs.size(), d.epochs.size());
  for (size_t k = 0; k < spp.epochs.size(); ++k)
    EXPECT_LT((spp.epochs[k].r_antenna_ecef - d.sim.gnss.truth[k].r_antenna_ecef).norm(), 1e-3);
}

TEST(Baselines, SppScattersMoreThanDopplerDriftsOverShortSegments) {
  const SimData& d = Simulated(kNoiseDrive);
  const SppOptions opt = NoAtmosphere();
  const Trajectory spp = RunSppTrajectory(d.epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, opt);
  const Trajectory dop = RunDopplerTrajectory(d.epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, opt);
  // SPP: per-epoch error against the truth
  double spp2 = 0.0;
  for (const auto& e : spp.epochs) spp2 += (e.r_antenna_ecef - TruthAt(d, e.t).r_antenna_ecef).squaredNorm();
  const double spp_rms = std::sqrt(spp2 / spp.epochs.size());
  // Doppler: drift over 10-epoch segments
  constexpr size_t kSegment = 10;
  double dop2 = 0.0;
  int n = 0;
  for (size_t k = 0; k + kSegment < dop.epochs.size(); ++k) {
    const auto& a = dop.epochs[k];
    const auto& b = dop.epochs[k + kSegment];
    const Eigen::Vector3d est = b.r_antenna_ecef - a.r_antenna_ecef;
    const Eigen::Vector3d tru = TruthAt(d, b.t).r_antenna_ecef - TruthAt(d, a.t).r_antenna_ecef;
    dop2 += (est - tru).squaredNorm();
    ++n;
  }
  const double dop_rms = std::sqrt(dop2 / n);
  std::printf("SPP per-epoch RMS %.3f m; Doppler 10 s drift RMS %.3f m\n", spp_rms, dop_rms);
  EXPECT_GT(spp_rms, 3.0 * dop_rms);
  EXPECT_LT(dop_rms, 0.2);
  EXPECT_LT(spp_rms, 1.5);
}

TEST(Baselines, OneEpochPerSolvableEpoch) {
  const SimData& d = Simulated(kNoiseDrive);
  const SppOptions opt = NoAtmosphere();
  const int valid = CountValid(d, opt);
  const int total = static_cast<int>(d.epochs.size());
  ASSERT_EQ(valid, total - 3);  // the outage is there
  const Trajectory spp = RunSppTrajectory(d.epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, opt);
  EXPECT_EQ(static_cast<int>(spp.epochs.size()), valid);
  for (const auto& e : spp.epochs) EXPECT_GE(e.satellites, 5);
  // Doppler: one epoch per epoch from the first fix on; epochs without a
  // velocity carry the last one and report no satellites
  const Trajectory dop = RunDopplerTrajectory(d.epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, opt);
  EXPECT_EQ(static_cast<int>(dop.epochs.size()), total);
  int carried = 0;
  for (const auto& e : dop.epochs) carried += e.satellites == 0;
  EXPECT_EQ(carried, total - valid);
  // times increase strictly, 1 s apart, on the true time scale
  for (const Trajectory* t : {&spp, &dop}) {
    for (size_t k = 1; k < t->epochs.size(); ++k) EXPECT_GT(t->epochs[k].t - t->epochs[k - 1].t, 0.5) << t->method;
    for (const auto& e : t->epochs)
      EXPECT_NEAR(e.t - TruthAt(d, e.t).t_rx_true, 0.0, 1e-7) << t->method << " " << e.t.ToString();
  }
  EXPECT_EQ(spp.method, "spp");
  EXPECT_EQ(dop.method, "doppler");
}

TEST(Baselines, FrameOriginAtTheFirstFixAndPosesMatchTheLeverArm) {
  const SimData& d = Simulated(kNoiseDrive);
  const SppOptions opt = NoAtmosphere();
  const Eigen::Vector3d r_rv_inv = d.sim.scenario.vehicle.r_rv_inv;
  ASSERT_GT(r_rv_inv.norm(), 0.5);
  const SppSolution first = SolveSpp(d.epochs.front(), d.sim.nav, opt, nullptr);
  ASSERT_TRUE(first.valid);
  const sim::PathTrajectory path(d.sim.scenario.path);
  for (const Trajectory& t : {RunSppTrajectory(d.epochs, d.sim.nav, r_rv_inv, opt),
                              RunDopplerTrajectory(d.epochs, d.sim.nav, r_rv_inv, opt)}) {
    EXPECT_EQ(t.r_rv_inv, r_rv_inv) << t.method;
    EXPECT_LT((t.frame.r_origin_ecef() - first.r_ecef_m).norm(), 1e-6) << t.method;
    EXPECT_LT((t.epochs.front().r_antenna_ecef - first.r_ecef_m).norm(), 1e-6) << t.method;
    int heading_checked = 0;
    for (const auto& e : t.epochs) {
      // antenna = T_vg^-1 * r_rv_inv in g, then to ECEF
      const Eigen::Vector3d antenna_g = AntennaFromPose(e, r_rv_inv);
      EXPECT_LT((t.frame.EcefFromEnu(antenna_g) - e.r_antenna_ecef).norm(), 1e-6) << t.method;
      // the pose is a rigid transform with zero roll and pitch
      const Eigen::Matrix3d C_vg = e.T_vg.topLeftCorner<3, 3>();
      EXPECT_LT((C_vg * C_vg.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
      EXPECT_NEAR(C_vg(2, 2), 1.0, 1e-9) << t.method;
      EXPECT_FALSE(e.has_orientation);
      // on the straights, the yaw follows the true heading (in the turns the
      // antenna's velocity is not along the vehicle's x: the lever arm)
      const double t_s = TruthAt(d, e.t).t_rx_true - d.sim.scenario.start;
      const Eigen::Vector3d x_true = path.PoseAt(t_s).C_gv.col(0);
      const bool straight = path.PoseAt(t_s - 1.0).C_gv.col(0).dot(path.PoseAt(t_s + 1.0).C_gv.col(0)) > 0.99999;
      if (path.VelocityIng(t_s).norm() > 0.8 && straight && e.satellites > 0) {
        const Eigen::Vector3d x_est = C_vg.transpose().col(0);
        EXPECT_LT(std::acos(std::clamp(x_true.dot(x_est), -1.0, 1.0)), gnss::DegToRad(5.0))
            << t.method << " at " << t_s << " s";
        ++heading_checked;
      }
    }
    EXPECT_GT(heading_checked, 80) << t.method;
  }
}

TEST(Baselines, DopplerNeedsDopplerObservations) {
  const SimData& d = Simulated(kNoiseDrive);
  gnss::ObsData stripped = d.sim.gnss.obs;
  for (auto& e : stripped.epochs)
    for (auto& s : e.sats)
      for (auto& sig : s.signals) sig.doppler_hz = gnss::kNaN;
  const auto epochs = SelectL1(stripped, SystemsOptions{});
  EXPECT_THROW(RunDopplerTrajectory(epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, NoAtmosphere()), InputError);
  // SPP does not need them
  const Trajectory spp = RunSppTrajectory(epochs, d.sim.nav, d.sim.scenario.vehicle.r_rv_inv, NoAtmosphere());
  EXPECT_FALSE(spp.epochs.empty());
}

TEST(Baselines, NothingSolvableIsAnInputError) {
  const SimData& d = Simulated(kNoiseDrive);
  const Eigen::Vector3d lever = d.sim.scenario.vehicle.r_rv_inv;
  const SppOptions opt = NoAtmosphere();
  // no epochs
  EXPECT_THROW(RunSppTrajectory({}, d.sim.nav, lever, opt), InputError);
  EXPECT_THROW(RunDopplerTrajectory({}, d.sim.nav, lever, opt), InputError);
  // three satellites per epoch
  std::vector<EpochMeasurements> three = d.epochs;
  for (auto& m : three) m.sats.resize(std::min<size_t>(m.sats.size(), 3));
  EXPECT_THROW(RunSppTrajectory(three, d.sim.nav, lever, opt), InputError);
  EXPECT_THROW(RunDopplerTrajectory(three, d.sim.nav, lever, opt), InputError);
  // no navigation data
  EXPECT_THROW(RunSppTrajectory(d.epochs, gnss::NavData{}, lever, opt), InputError);
  EXPECT_THROW(RunDopplerTrajectory(d.epochs, gnss::NavData{}, lever, opt), InputError);
}

}  // namespace
}  // namespace gvo::est
