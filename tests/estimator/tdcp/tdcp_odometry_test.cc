// TDCP odometry on emulated drives: accuracy with white noise only, static
// stability, dropouts, injected slips and outliers, heading initialisation.
#include "estimator/tdcp/tdcp_odometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "estimator/gnss/baselines.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/constants.h"
#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/wgs84.h"
#include "tests/testing/synthetic_stereo.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace gvo::est {
namespace {

// A 250 m drive at 1 m/s with corners, after a 5 s standstill.
const char* kDrive =
    "vehicle: {dynamics: kinematic}\n"
    "path: {waypoints: [[0, 0], [70, 0], [70, 50], [10, 50], [10, 15], [50, 15]], speed_mps: 1.0}\n";

tools::Simulation Simulate(const std::string& extra) {
  return tools::RunSimulation(tools::ParseScenario(std::string(kDrive) + extra, "tdcp_test.yaml", ""));
}

// Truth antenna (ECEF) at time t, interpolated between the 4 Hz truth poses.
Eigen::Vector3d TruthAntenna(const tools::Simulation& sim, const gnss::GpsTime& t) {
  const auto& tr = sim.truth;
  const double dt = 1.0 / sim.scenario.truth_rate_hz;
  const double x = (t - tr.front().t) / dt;
  const size_t i = std::min(tr.size() - 2, static_cast<size_t>(std::max(0.0, std::floor(x))));
  const double f = std::clamp(x - i, 0.0, 1.0);
  auto ant = [&](size_t k) { return Eigen::Vector3d(tr[k].r_ve_ine + tr[k].q_ev.toRotationMatrix() * sim.scenario.vehicle.r_rv_inv); };
  return ant(i) + f * (ant(i + 1) - ant(i));
}

struct Drift {
  double mean_50m = 0, max_50m = 0;  // metres over 50 m segments started every 25 m
  double final_m = 0, length_m = 0;
  int segments = 0;
};

Drift Score(const tools::Simulation& sim, const Trajectory& traj) {
  std::vector<double> dist;
  std::vector<Eigen::Vector3d> est, tru;
  double d = 0;
  for (const auto& e : traj.epochs) {
    const Eigen::Vector3d t = TruthAntenna(sim, e.t);
    if (!tru.empty()) d += (t - tru.back()).norm();
    dist.push_back(d);
    tru.push_back(t);
    est.push_back(e.r_antenna_ecef);
  }
  Drift out;
  out.length_m = d;
  out.final_m = ((est.back() - est.front()) - (tru.back() - tru.front())).norm();
  for (double s0 = 0; s0 + 50.0 <= d; s0 += 25.0) {
    size_t i0 = 0, i1 = 0;
    while (dist[i0] < s0) ++i0;
    i1 = i0;
    while (i1 < dist.size() && dist[i1] < s0 + 50.0) ++i1;
    if (i1 >= dist.size()) break;
    const double e = ((est[i1] - est[i0]) - (tru[i1] - tru[i0])).norm();
    out.mean_50m += e;
    out.max_50m = std::max(out.max_50m, e);
    ++out.segments;
  }
  if (out.segments) out.mean_50m /= out.segments;
  return out;
}

Trajectory Estimate(const tools::Simulation& sim, const TdcpOptions& opt = TdcpOptions{}, TdcpStats* stats = nullptr,
               const gnss::ObsData* obs = nullptr) {
  return RunTdcpOdometry(SelectL1(obs ? *obs : sim.gnss.obs, {}), sim.nav, sim.scenario.vehicle.r_rv_inv, opt, stats);
}

TEST(TdcpOdometry, WhiteNoiseOnlyDriftIsBelowFiveHundredthsOfAPercent) {
  const auto sim = Simulate("gnss: {errors: {all_enabled: false, noise: {enabled: true}}}\n");
  TdcpOptions opt;
  opt.troposphere = false;  // the emulated sky has no atmosphere here
  opt.spp.troposphere = opt.spp.ionosphere = false;
  opt.ionosphere = false;
  TdcpStats stats;
  const Trajectory traj = Estimate(sim, opt, &stats);
  ASSERT_EQ(traj.epochs.size(), sim.gnss.obs.epochs.size());
  const Drift d = Score(sim, traj);
  std::printf("noise only: %d segments of 50 m, mean %.4f m (%.4f %%), max %.4f m; %.1f m path, final %.4f m\n",
              d.segments, d.mean_50m, 100 * d.mean_50m / 50, d.max_50m, d.length_m, d.final_m);
  EXPECT_GE(d.segments, 7);
  EXPECT_LT(d.mean_50m / 50.0, 0.0005);
  EXPECT_GT(stats.tdcp_factors, 2000);
}

TEST(TdcpOdometry, DefaultErrorBudgetBeatsDopplerIntegration) {
  const auto sim = Simulate("");
  const Trajectory tdcp = Estimate(sim);
  const Trajectory dopp = RunDopplerTrajectory(SelectL1(sim.gnss.obs, {}), sim.nav, sim.scenario.vehicle.r_rv_inv, SppOptions{});
  const Drift dt = Score(sim, tdcp), dd = Score(sim, dopp);
  std::printf("default errors: TDCP 50 m mean %.3f m (%.2f %%), final %.3f m; Doppler 50 m mean %.3f m, final %.3f m\n",
              dt.mean_50m, 100 * dt.mean_50m / 50, dt.final_m, dd.mean_50m, dd.final_m);
  EXPECT_LT(dt.mean_50m, dd.mean_50m);
  EXPECT_LT(dt.mean_50m / 50.0, 0.01);
}

TEST(TdcpOdometry, StaticReceiverStaysPut) {
  const auto sim = tools::RunSimulation(tools::ParseScenario(
      "vehicle: {dynamics: kinematic}\npath: {type: static, duration_s: 120}\ngnss: {errors: {all_enabled: false, noise: {enabled: true}}}\n", "s.yaml", ""));
  TdcpOptions opt;
  opt.troposphere = false;  // the emulated sky has no atmosphere here
  opt.spp.troposphere = opt.spp.ionosphere = false;
  opt.ionosphere = false;
  const Trajectory traj = Estimate(sim, opt);
  double worst = 0;
  for (const auto& e : traj.epochs) worst = std::max(worst, (e.r_antenna_ecef - traj.epochs.front().r_antenna_ecef).norm());
  std::printf("static, noise only: largest displacement over 120 s %.4f m\n", worst);
  EXPECT_LT(worst, 0.01);
}

TEST(TdcpOdometry, DropoutsYieldAContinuousEstimateThatRecovers) {
  for (int keep : {0, 2}) {
    const auto sim = Simulate("gnss: {dropouts: [{start_s: 20, duration_s: 15, keep: " + std::to_string(keep) + "}]}\n");
    TdcpStats stats;
    const Trajectory traj = Estimate(sim, TdcpOptions{}, &stats);
    // one estimate per epoch, through the dropout
    ASSERT_EQ(traj.epochs.size(), sim.gnss.obs.epochs.size());
    for (size_t k = 1; k < traj.epochs.size(); ++k) {
      const double step = (traj.epochs[k].r_antenna_ecef - traj.epochs[k - 1].r_antenna_ecef).norm();
      EXPECT_LT(step, 2.0) << "epoch " << k;
    }
    // the error added across the dropout is bounded, and afterwards the drift rate is back to normal
    auto err = [&](size_t k) {
      return ((traj.epochs[k].r_antenna_ecef - traj.epochs[0].r_antenna_ecef) -
              (TruthAntenna(sim, traj.epochs[k].t) - TruthAntenna(sim, traj.epochs[0].t))).norm();
    };
    const double before = err(19), after = err(36), later = err(96);
    std::printf("dropout keep %d: error at 19 s %.3f m, at 36 s %.3f m, at 96 s %.3f m\n", keep, before, after, later);
    EXPECT_LT(after - before, 3.0);
    EXPECT_LT(std::fabs(later - after), 0.5);
    for (size_t k = 21; k < 34; ++k) EXPECT_LE(traj.epochs[k].satellites, keep);
  }
}

// VO frames made from the truth at the truth rate: each step's motion stretched by
// scale_error and turned by a random rotation of sigma_rad, accumulated as a VO would.
// With landmarks, each frame also sees the world points within 3-30 m ahead of its
// camera through `rig`, with pixel noise of sigma_px (ids: the point index).
std::vector<VoFrame> VoFromTruth(const tools::Simulation& sim, double scale_error, double sigma_rad,
                                 const StereoRig* rig = nullptr, double sigma_px = 0.5) {
  Rng rng(77);
  std::vector<VoFrame> frames;
  std::vector<Eigen::Vector3d> points;  // in ECEF
  if (rig)
    for (size_t k = 0; k < sim.truth.size(); k += 2)
      for (int j = 0; j < 6; ++j) {
        const Eigen::Vector3d p_v(rng.Uniform(5, 25), rng.Uniform(-10, 10), rng.Uniform(0, 4));
        points.push_back(sim.truth[k].r_ve_ine + sim.truth[k].q_ev.toRotationMatrix() * p_v);
      }
  Eigen::Matrix4d T_prev_true = Eigen::Matrix4d::Identity(), T_vo = Eigen::Matrix4d::Identity();
  for (size_t k = 0; k < sim.truth.size(); ++k) {
    const auto& tr = sim.truth[k];
    const Eigen::Matrix4d T_ve = Se3Inverse(MakeTransform(tr.q_ev.toRotationMatrix(), tr.r_ve_ine));
    if (k > 0) {
      Vector6d xi = Se3Log(T_ve * Se3Inverse(T_prev_true));
      xi.head<3>() *= 1.0 + scale_error;
      for (int i = 3; i < 6; ++i) xi[i] += rng.Normal(0.0, sigma_rad);
      T_vo = Se3Exp(xi) * T_vo;
    }
    T_prev_true = T_ve;
    VoFrame f;
    f.t_s = tr.t.SecondsSinceEpoch();
    f.T_vg = T_vo;
    f.status = k == 0 ? VoStatus::kInitialised : VoStatus::kOk;
    if (rig) {
      const Eigen::Matrix4d T_ce = rig->T_cv * T_ve;
      for (size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector3d p_c = (T_ce * points[i].homogeneous()).head<3>();
        if (p_c.z() < 3.0 || p_c.z() > 30.0) continue;
        Eigen::Vector3d obs = rig->Project(p_c);
        if (obs[0] < 0 || obs[0] > rig->width_px || obs[1] < 0 || obs[1] > rig->height_px || obs[2] < 0) continue;
        for (int c = 0; c < 3; ++c) obs[c] += rng.Normal(0.0, sigma_px);
        f.observations.emplace_back(static_cast<int64_t>(i), obs);
      }
    }
    frames.push_back(f);
  }
  return frames;
}

TEST(TdcpOdometry, VoCarriesTheEstimateThroughAFullDropout) {
  // the dropout spans the first corner (at about 75 s): the motion model alone cannot know the turn
  const auto sim = Simulate("gnss: {dropouts: [{start_s: 68, duration_s: 15, keep: 0}]}\n");
  const StereoRig rig = testing::MastRig();
  // a VO 2 % long with 1 mrad per step of rotation noise (worse than the paper's 2.25 % VO)
  const std::vector<VoFrame> frames = VoFromTruth(sim, 0.02, 1e-3, &rig);
  auto err = [&](const Trajectory& traj, size_t k) {
    return ((traj.epochs[k].r_antenna_ecef - traj.epochs[0].r_antenna_ecef) -
            (TruthAntenna(sim, traj.epochs[k].t) - TruthAntenna(sim, traj.epochs[0].t))).norm();
  };
  std::map<std::string, double> added;
  for (const char* m : {"tdcp", "tdcp+vo", "tdcp+vo_tight"}) {
    VoFusion vo{&frames, rig, std::string(m) == "tdcp+vo_tight"};
    TdcpStats stats;
    const TdcpOptions o;
    const Trajectory traj = RunTdcpOdometry(SelectL1(sim.gnss.obs, {}), sim.nav, sim.scenario.vehicle.r_rv_inv,
                                            o, &stats, std::string(m) == "tdcp" ? nullptr : &vo);
    EXPECT_EQ(traj.method, m);
    ASSERT_EQ(traj.epochs.size(), sim.gnss.obs.epochs.size());
    added[m] = err(traj, 84) - err(traj, 67);
    std::printf("%s: error added across the 15 s dropout %.3f m (at 67 s %.3f m, 84 s %.3f m, end %.3f m); "
                "VO factors %ld, landmark factors %ld, gaps %ld\n",
                m, added[m], err(traj, 67), err(traj, 84), err(traj, traj.epochs.size() - 1), stats.vo_factors,
                stats.vo_landmark_factors, stats.vo_gaps);
    if (std::string(m) == "tdcp+vo") {
      EXPECT_GT(stats.vo_factors, 200);
    }
    if (std::string(m) == "tdcp+vo_tight") {
      EXPECT_GT(stats.vo_landmark_factors, 2000);
    }
  }
  // the paper: GPS-only suffers in the dropout, TDCP+VO is barely affected. Measured when
  // written: TDCP alone 3.21 m, loose 0.25 m (15 m at the VO's 2 % scale error is 0.3 m),
  // tight 0.02 m (its landmarks carry no scale error; only pixel noise)
  EXPECT_LT(added["tdcp+vo"], 0.35);
  EXPECT_LT(added["tdcp+vo_tight"], 0.1);
  EXPECT_LT(added["tdcp+vo"], 0.2 * added["tdcp"]);
  EXPECT_LT(added["tdcp+vo_tight"], 0.2 * added["tdcp"]);
}

TEST(TdcpOdometry, MillisecondClockJumpsKeepTheSatellites) {
  // a clock 10 ppm fast that the receiver steps back by 1 ms every ~100 s (u-blox style): at
  // each step the sampling interval is 1 ms short, and a Doppler slip test on the tag interval
  // would see every satellite slip by its range rate times 1 ms (up to ~4 cycles)
  const std::string clock = "  errors: {receiver_clock: {class: tcxo_jumps, initial_drift_sigma: 1.0e-5}}\n"
                            "  seeds: {receiver_clock: 2}\n";
  const auto jumps = Simulate("gnss:\n" + clock);
  const auto none = Simulate("gnss:\n" + std::regex_replace(clock, std::regex("tcxo_jumps"), "tcxo"));
  TdcpStats with, without;
  const Drift d_with = Score(jumps, Estimate(jumps, TdcpOptions{}, &with));
  const Drift d_without = Score(none, Estimate(none, TdcpOptions{}, &without));
  // the jumps are there: the tags' clock offset steps by 1 ms
  int steps = 0;
  for (size_t k = 1; k < jumps.gnss.truth.size(); ++k)
    steps += std::fabs(std::fabs(jumps.gnss.truth[k].clock_bias_s - jumps.gnss.truth[k - 1].clock_bias_s) - 1e-3) < 1e-5;
  std::printf("clock jumps: %d steps; slips detected %ld (no jumps: %ld); 50 m drift %.3f m (no jumps %.3f m)\n", steps,
              with.slips_detected, without.slips_detected, d_with.mean_50m, d_without.mean_50m);
  EXPECT_GE(steps, 1);
  EXPECT_LE(with.slips_detected, without.slips_detected + 2);
  EXPECT_LT(d_with.mean_50m, d_without.mean_50m + 0.02);
}

TEST(TdcpOdometry, InjectedOutliersAndUndetectedSlipsBarelyMoveTheDrift) {
  const auto sim = Simulate("");
  const Drift clean = Score(sim, Estimate(sim));
  // 5 % of phases off by 1-5 whole cycles for one epoch (outliers), and undetected slips (no LLI)
  gnss::ObsData obs = sim.gnss.obs;
  Rng rng(77);
  int outliers = 0, slips = 0;
  std::map<gnss::SatId, double> step;
  for (auto& e : obs.epochs)
    for (auto& s : e.sats) {
      auto& sig = s.signals.at(0);
      if (rng.Uniform() < 0.002) {
        step[s.sat] += static_cast<double>(rng.UniformInt(1, 5)) * (rng.Uniform() < 0.5 ? -1 : 1);
        ++slips;
      }
      sig.phase_cyc += step[s.sat];
      if (rng.Uniform() < 0.05) {
        sig.phase_cyc += static_cast<double>(rng.UniformInt(1, 5)) * (rng.Uniform() < 0.5 ? -1 : 1);
        ++outliers;
      }
    }
  TdcpStats stats;
  TdcpOptions opt;
  if (const char* th = std::getenv("GVO_TEST_SLIP_THRESHOLD")) opt.slip_threshold_cyc = std::atof(th);
  const Drift dirty = Score(sim, Estimate(sim, opt, &stats, &obs));
  std::printf("clean 50 m mean %.3f m; with %d outliers and %d undetected slips %.3f m (Doppler test caught %ld, "
              "residual test %ld)\n", clean.mean_50m, outliers, slips, dirty.mean_50m, stats.slips_detected, stats.rejected);
  EXPECT_GT(outliers, 100);
  EXPECT_LT(dirty.mean_50m, 1.5 * clean.mean_50m + 0.01);
}

TEST(TdcpOdometry, ResidualTestRejectsOutliersAfterTheWindowFills) {
  // single-epoch phase spikes of 0.6 m on one low satellite, well after the 10 s window
  // has filled: each spike spoils two double differences (into and out of the epoch).
  // The Doppler test and the epoch screening are switched off so that the residual test
  // must find them; then the screening alone.
  const auto sim = Simulate("gnss: {errors: {all_enabled: false, noise: {enabled: true}}}\n");
  gnss::ObsData obs = sim.gnss.obs;
  TdcpOptions opt;
  opt.troposphere = opt.ionosphere = false;
  opt.spp.troposphere = opt.spp.ionosphere = false;
  opt.slip_threshold_cyc = 1000.0;
  opt.prescreen_sigma = 0.0;
  // the satellite seen at every epoch with the lowest mean elevation proxy: the last
  // satellite listed at the first epoch that stays in view throughout
  std::map<gnss::SatId, int> seen;
  for (const auto& e : obs.epochs)
    for (const auto& s : e.sats) ++seen[s.sat];
  gnss::SatId victim{};
  bool found = false;
  for (const auto& s : obs.epochs.front().sats)
    if (seen[s.sat] == static_cast<int>(obs.epochs.size()) && s.sat.sys == gnss::System::kGps) {
      victim = s.sat;
      found = true;
    }
  ASSERT_TRUE(found);
  opt.dd_covariance = DdCovariance::kFull;
  TdcpStats clean_stats;
  Estimate(sim, opt, &clean_stats, &obs);
  int spikes = 0;
  for (size_t k = 30; k + 1 < obs.epochs.size(); k += 20) {
    for (auto& s : obs.epochs[k].sats)
      if (s.sat == victim) s.signals.at(0).phase_cyc += 0.6 / gnss::kLambdaL1_m;
    ++spikes;
  }
  TdcpStats stats;
  const Drift dirty = Score(sim, Estimate(sim, opt, &stats, &obs));
  std::printf("%d spikes on %s: %ld rejected by the residual test (clean run: %ld)\n", spikes,
              victim.ToString().c_str(), stats.rejected, clean_stats.rejected);
  ASSERT_GT(spikes, 8);
  // the correlated form rejects the spiked satellite in both epoch pairs of every spike, and
  // nothing else
  EXPECT_GE(stats.rejected, 2 * spikes);
  EXPECT_LE(stats.rejected, 2 * spikes + 2);
  EXPECT_LE(clean_stats.rejected, 2);
  EXPECT_LT(dirty.mean_50m, 0.05);
  // the diagonal form (the default): both double differences of every spike, except where the victim was
  // the reference (then the spike spoils every double difference of the epoch, and they are
  // rejected too)
  TdcpOptions diag = opt;
  diag.dd_covariance = DdCovariance::kDiagonal;
  TdcpStats diag_stats;
  const Drift diag_dirty = Score(sim, Estimate(sim, diag, &diag_stats, &obs));
  std::printf("diagonal: %ld rejected, 50 m drift %.3f m\n", diag_stats.rejected, diag_dirty.mean_50m);
  EXPECT_GE(diag_stats.rejected, 2 * spikes);
  EXPECT_LE(diag_stats.rejected, 2 * spikes * 12);
  EXPECT_LT(diag_dirty.mean_50m, 0.05);
  // the screening fit finds the spiked satellite in both epoch pairs before the solve
  opt = diag;
  opt.prescreen_sigma = TdcpOptions{}.prescreen_sigma;
  TdcpStats screened;
  const Drift with_screen = Score(sim, Estimate(sim, opt, &screened, &obs));
  std::printf("with screening: %ld dropped by the screen, %ld by the residual test, 50 m drift %.3f m\n",
              screened.prescreen_rejected, screened.rejected, with_screen.mean_50m);
  EXPECT_GE(screened.prescreen_rejected, 2 * spikes);
  EXPECT_LE(screened.prescreen_rejected, 2 * spikes + 2);
  EXPECT_LT(with_screen.mean_50m, 0.05);
}

TEST(TdcpOdometry, ChainSolverAndCeresGiveTheSameTrajectory) {
  // the window solved by the native chain solver and by Ceres' Dogleg (sparse Cholesky):
  // the same filter, two independent solvers
  const auto sim = Simulate("");
  TdcpOptions native, ceres_opt;
  ceres_opt.solver = WindowSolver::kCeres;
  native.function_tolerance = 1e-8;
  const Trajectory a = Estimate(sim, native), b = Estimate(sim, ceres_opt);
  ASSERT_EQ(a.epochs.size(), b.epochs.size());
  double worst = 0.0;
  for (size_t k = 0; k < a.epochs.size(); ++k)
    worst = std::max(worst, (a.epochs[k].r_antenna_ecef - b.epochs[k].r_antenna_ecef).norm());
  const Drift da = Score(sim, a), db = Score(sim, b);
  std::printf("native %.4f m, ceres %.4f m mean 50 m drift; largest antenna difference %.4f m\n", da.mean_50m,
              db.mean_50m, worst);
  EXPECT_LT(worst, 0.005);
  EXPECT_NEAR(da.mean_50m, db.mean_50m, 0.002);
}

TEST(TdcpOdometry, HeadingHalfATurnOutIsReinitialised) {
  // the Dopplers of the first 3 s of motion are changed so that they give the receiver
  // velocity reversed (range rate u.(v_s - v_r) becomes u.(v_s + v_r)): the heading starts
  // half a turn out and the filter drives backwards until reverse_reinit_s turns the window
  // round. Here, with 8 satellites and exact phases, the filter also recovers without the
  // re-initialisation (the lever arm and the corners tell the two headings apart), so this
  // test checks the trigger and its outcome; the benefit was measured on the UrbanNav drive,
  // where too few phases left the filter reversed after stops (docs/architecture.md).
  const auto sim = Simulate("gnss: {errors: {all_enabled: false, noise: {enabled: true}}}\n");
  gnss::ObsData obs = sim.gnss.obs;
  auto antenna = [&](const gnss::GpsTime& t) { return TruthAntenna(sim, t); };
  int changed = 0;
  for (auto& e : obs.epochs) {
    const Eigen::Vector3d v_r = (antenna(e.t + 0.1) - antenna(e.t - 0.1)) / 0.2;
    if (v_r.norm() < 0.5) continue;  // the standstill before the start
    if (changed >= 3 * 4) break;
    for (auto& sat : e.sats) {
      const gnss::KeplerEphemeris* eph = sim.nav.Find(sat.sat, e.t);
      if (!eph) continue;
      const Eigen::Vector3d u = (gnss::EvaluateEphemeris(*eph, e.t).r_ecef_m - antenna(e.t)).normalized();
      auto& sig = sat.signals.at(0);
      sig.doppler_hz -= 2.0 * u.dot(v_r) / gnss::kLambdaL1_m;
    }
    ++changed;
    if (changed == 3) break;
  }
  ASSERT_EQ(changed, 3);
  TdcpOptions opt;
  opt.troposphere = opt.ionosphere = false;
  opt.spp.troposphere = opt.spp.ionosphere = false;
  // the vehicle's x axis in g at the last epoch, estimated against the truth
  auto heading_error_deg = [&](const EstimatedEpoch& e) {
    const Eigen::Vector3d x_est = Se3Inverse(e.T_vg).topLeftCorner<3, 3>().col(0);
    // the truth sample nearest in time (4 Hz)
    const auto& tr = *std::min_element(sim.truth.begin(), sim.truth.end(), [&](const auto& a, const auto& b) {
      return std::fabs(a.t - e.t) < std::fabs(b.t - e.t);
    });
    const Eigen::Vector3d x_true = sim.frame.C_ge() * (tr.q_ev.toRotationMatrix().col(0));
    return std::acos(std::clamp(x_est.head<2>().normalized().dot(x_true.head<2>().normalized()), -1.0, 1.0)) * 180.0 /
           M_PI;
  };
  // epochs driven with the heading more than 90 degrees out
  auto reversed_epochs = [&](const Trajectory& traj) {
    int n = 0;
    for (const auto& e : traj.epochs)
      if (e.has_orientation && heading_error_deg(e) > 90.0) ++n;
    return n;
  };
  TdcpStats with_stats, without_stats;
  const Trajectory with = Estimate(sim, opt, &with_stats, &obs);
  opt.reverse_reinit_s = 0.0;
  const Trajectory without = Estimate(sim, opt, &without_stats, &obs);
  const Drift dw = Score(sim, with), dwo = Score(sim, without);
  std::printf("epochs with the heading half a turn out: %d with re-initialisation (%ld turns, 50 m drift %.3f m), "
              "%d without (50 m drift %.3f m); final heading error %.1f deg\n",
              reversed_epochs(with), with_stats.heading_reinit, dw.mean_50m, reversed_epochs(without), dwo.mean_50m,
              heading_error_deg(with.epochs.back()));
  EXPECT_GE(with_stats.heading_reinit, 1);
  EXPECT_LT(heading_error_deg(with.epochs.back()), 10.0);
  EXPECT_LE(reversed_epochs(with), 3);
  EXPECT_LT(dw.mean_50m, 0.7);  // measured 0.619 m with the defaults of 2026-12-20
}

TEST(TdcpOdometry, HeadingComesFromTheDataAndLateralVelocityIsSmall) {
  const auto sim = Simulate("gnss: {errors: {all_enabled: false, noise: {enabled: true}}}\n");
  TdcpOptions opt;
  opt.troposphere = false;  // the emulated sky has no atmosphere here
  opt.spp.troposphere = opt.spp.ionosphere = false;
  opt.ionosphere = false;
  const Trajectory traj = Estimate(sim, opt);
  int checked = 0;
  double worst_deg = 0.0, sum2 = 0.0;
  for (const auto& e : traj.epochs) {
    if (!e.has_orientation || e.t - traj.epochs.front().t < 10.0) continue;
    // truth heading in g from the 4 Hz truth (vehicle x axis)
    const auto& tr = sim.truth;
    const size_t i = std::min(tr.size() - 1, static_cast<size_t>(std::lround((e.t - tr.front().t) * sim.scenario.truth_rate_hz)));
    const Eigen::Matrix3d C_gv_true = sim.frame.C_ge() * tr[i].q_ev.toRotationMatrix();
    const Eigen::Matrix3d C_gv_est = e.T_vg.topLeftCorner<3, 3>().transpose();
    // the estimator's g has its own origin; at these distances the frames' rotation differs by < 1e-4 rad
    const double angle = So3Log(C_gv_est.transpose() * C_gv_true).norm();
    worst_deg = std::max(worst_deg, gnss::RadToDeg(angle));
    sum2 += gnss::RadToDeg(angle) * gnss::RadToDeg(angle);
    EXPECT_LT(std::fabs(e.velocity[1]), 0.1);
    ++checked;
  }
  EXPECT_GT(checked, 200);
  // the filter lags the corners (the kinematic path turns at 0.33 rad/s), so the worst is there
  std::printf("orientation error: RMS %.2f deg, max %.2f deg\n", std::sqrt(sum2 / checked), worst_deg);
  EXPECT_LT(std::sqrt(sum2 / checked), 1.5);
  EXPECT_LT(worst_deg, 6.0);
}

TEST(TdcpOdometry, BatchSmootherIsAtLeastAsGoodAsTheFilter) {
  const auto sim = Simulate("");
  TdcpOptions opt;
  const Drift filt = Score(sim, Estimate(sim, opt));
  opt.batch = true;
  const Trajectory b = Estimate(sim, opt);
  EXPECT_EQ(b.method, "tdcp_batch");
  const Drift bat = Score(sim, b);
  std::printf("filter 50 m mean %.3f m, batch %.3f m\n", filt.mean_50m, bat.mean_50m);
  EXPECT_LT(bat.mean_50m, filt.mean_50m * 1.2 + 0.005);
}

// The published implementation's two phase-model simplifications (PAPER.md: the released
// code takes no satellite clock change and no light time), each switched off alone on a
// noise-free drive. A second derivation predicts what each costs: per epoch pair, the
// least-squares displacement and clock change that fit the term the simplified model leaves
// out (-c d(dts) for the clock; the range change with the light time and Earth rotation minus
// the one at the reception time tag), with the unit lines of sight to the truth antenna,
// summed over the drive (one clock per system, as the filter's clock-free groups). With the
// correlated double differences, equal weights and no robust loss the filter's displacement
// error must follow that sum: it does to 0.5 % (the test allows 5 %).
TEST(TdcpOdometry, PublishedImplementationSimplificationsCostWhatTheGeometryPredicts) {
  const auto sim = Simulate("gnss: {errors: {all_enabled: false}}\n");
  const auto epochs = SelectL1(sim.gnss.obs, {});
  TdcpOptions opt;
  opt.troposphere = opt.ionosphere = false;  // the emulated sky has no atmosphere here
  opt.spp.troposphere = opt.spp.ionosphere = false;
  opt.dd_covariance = DdCovariance::kFull;
  opt.robust = RobustLoss::kNone;
  opt.cn0_ref_dbhz = 0;
  opt.zupt_speed_mps = 0;
  opt.prescreen_sigma = 0;
  const double mask = gnss::DegToRad(opt.elevation_mask_deg);
  // the predicted displacement errors, accumulated from the first epoch pair on
  std::vector<Eigen::Vector3d> pred_clock(1, Eigen::Vector3d::Zero()), pred_light(1, Eigen::Vector3d::Zero());
  for (size_t k = 1; k < epochs.size(); ++k) {
    const EpochMeasurements& a = epochs[k - 1];
    const EpochMeasurements& b = epochs[k];
    const Eigen::Vector3d ra = TruthAntenna(sim, a.t_rx), rb = TruthAntenna(sim, b.t_rx);
    // rows [-u^T, one clock change per system] (the filter's clock-free groups are per system)
    std::vector<Eigen::Vector3d> u;
    std::vector<int> sys;
    std::vector<double> y_clock, y_light;
    std::map<gnss::System, int> systems;
    for (const auto& mb : b.sats) {
      const auto it = std::find_if(a.sats.begin(), a.sats.end(), [&](const SatMeasurement& m) { return m.sat == mb.sat; });
      if (it == a.sats.end() || !std::isfinite(mb.phase_cyc) || !std::isfinite(it->phase_cyc)) continue;
      const gnss::KeplerEphemeris* eph = sim.nav.Find(mb.sat, a.t_rx);
      ASSERT_NE(eph, nullptr);
      const gnss::RangeSolution sa = gnss::SolveRange(*eph, ra, a.t_rx), sb = gnss::SolveRange(*eph, rb, b.t_rx);
      if (gnss::AzimuthElevation(ra, sa.sat.r_ecef_m).el_rad < mask || gnss::AzimuthElevation(rb, sb.sat.r_ecef_m).el_rad < mask)
        continue;
      const double dr_reception = (gnss::EvaluateEphemeris(*eph, b.t_rx).r_ecef_m - rb).norm() -
                                  (gnss::EvaluateEphemeris(*eph, a.t_rx).r_ecef_m - ra).norm();
      systems.emplace(mb.sat.sys, static_cast<int>(systems.size()));
      u.push_back(sb.u_rx_to_sat);
      sys.push_back(systems.at(mb.sat.sys));
      y_clock.push_back(-gnss::kSpeedOfLight_mps * (sb.sat.clock_s - sa.sat.clock_s));
      y_light.push_back((sb.range_m - sa.range_m) - dr_reception);
    }
    ASSERT_GE(u.size(), 5u) << "epoch " << k;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(static_cast<int>(u.size()), 3 + static_cast<int>(systems.size()));
    for (size_t i = 0; i < u.size(); ++i) {
      H.row(static_cast<int>(i)).head<3>() = -u[i].transpose();
      H(static_cast<int>(i), 3 + sys[i]) = 1.0;
    }
    const auto ls = (H.transpose() * H).ldlt();
    const Eigen::Map<const Eigen::VectorXd> yc(y_clock.data(), static_cast<int>(y_clock.size()));
    const Eigen::Map<const Eigen::VectorXd> yl(y_light.data(), static_cast<int>(y_light.size()));
    pred_clock.push_back(pred_clock.back() + ls.solve(H.transpose() * yc).head<3>());
    pred_light.push_back(pred_light.back() + ls.solve(H.transpose() * yl).head<3>());
  }
  // scored from the first epoch moving at 0.5 m/s (before it the filter holds the vehicle
  // still) to the end
  size_t i0 = 1;
  while (i0 + 1 < epochs.size() &&
         (TruthAntenna(sim, epochs[i0 + 1].t_rx) - TruthAntenna(sim, epochs[i0].t_rx)).norm() < 0.5)
    ++i0;
  const size_t i1 = epochs.size() - 1;
  ASSERT_GT(i1, i0 + 200);
  auto error = [&](const Trajectory& traj) {
    return Eigen::Vector3d((traj.epochs[i1].r_antenna_ecef - traj.epochs[i0].r_antenna_ecef) -
                           (TruthAntenna(sim, epochs[i1].t_rx) - TruthAntenna(sim, epochs[i0].t_rx)));
  };
  const Trajectory full = Estimate(sim, opt);
  ASSERT_EQ(full.epochs.size(), epochs.size());
  const Eigen::Vector3d e_full = error(full);
  TdcpOptions no_clock = opt, no_light = opt;
  no_clock.satellite_clock_drift = false;
  no_light.light_time = false;
  const Eigen::Vector3d e_clock = error(Estimate(sim, no_clock)), e_light = error(Estimate(sim, no_light));
  const Eigen::Vector3d p_clock = pred_clock[i1] - pred_clock[i0], p_light = pred_light[i1] - pred_light[i0];
  std::printf("over %.0f s: full model %.4f m; no satellite clock change %.3f m (predicted %.3f m); "
              "no light time %.3f m (predicted %.3f m)\n",
              epochs[i1].t_rx - epochs[i0].t_rx, e_full.norm(), e_clock.norm(), p_clock.norm(), e_light.norm(),
              p_light.norm());
  EXPECT_LT(e_full.norm(), 0.02);
  EXPECT_GT(p_clock.norm(), 0.1);
  EXPECT_GT(p_light.norm(), 0.1);
  EXPECT_LT((e_clock - p_clock).norm(), 0.05 * p_clock.norm()) << e_clock.transpose() << " vs " << p_clock.transpose();
  EXPECT_LT((e_light - p_light).norm(), 0.05 * p_light.norm()) << e_light.transpose() << " vs " << p_light.transpose();
}

TEST(TdcpOdometry, OptionsAreValidated) {
  TdcpOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.robust_k = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "tdcp.robust_k: value 0 is out of range (0, 100]");
  o = TdcpOptions();
  o.spp.max_pdop = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "spp.max_pdop: value 1 is out of range (1, 1000]");
  o = TdcpOptions();
  o.level_sigma_rad = -0.1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("tdcp.level_sigma_rad"), std::string::npos);
  o = TdcpOptions();
  o.window_s = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(RunTdcpOdometry({}, gnss::NavData{}, Eigen::Vector3d::Zero(), o, nullptr), InputError);
  EXPECT_THROW(RunTdcpOdometry({}, gnss::NavData{}, Eigen::Vector3d::Zero(), TdcpOptions{}, nullptr), InputError);
}

}  // namespace
}  // namespace gvo::est
