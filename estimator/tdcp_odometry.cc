#include "estimator/tdcp_odometry.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "estimator/chain_solver.h"
#include "estimator/factors.h"
#include "sensors/common/statistics.h"
#include "sensors/common/error.h"
#include "sensors/gnss/constants.h"
#include "sensors/gnss/ionosphere.h"
#include "sensors/gnss/range_model.h"
#include "sensors/gnss/troposphere.h"

namespace gvo::est {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;
using gnss::kSpeedOfLight_mps;

bool TdcpOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    *why = m;
    return false;
  };
  if (!(window_s >= 1.0 && window_s <= 600.0)) return fail("tdcp.window_s must be in [1, 600]");
  if (!(tdcp_sigma_m > 0.0 && tdcp_sigma_m <= 10.0)) return fail("tdcp.tdcp_sigma_m must be in (0, 10]");
  if (robust != "dcs" && robust != "cauchy" && robust != "huber" && robust != "none")
    return fail("tdcp.robust must be one of: dcs, cauchy, huber, none");
  if (!(robust_k > 0.0 && robust_k <= 100.0)) return fail("tdcp.robust_k must be in (0, 100]");
  if (!(elevation_mask_deg >= -5 && elevation_mask_deg <= 60)) return fail("tdcp.elevation_mask_deg must be in [-5, 60]");
  if (!(slip_threshold_cyc > 0.0 && slip_threshold_cyc <= 1000.0)) return fail("tdcp.slip_threshold_cyc must be in (0, 1000]");
  if (!(reject_sigma > 0.0 && reject_sigma <= 1e6)) return fail("tdcp.reject_sigma must be in (0, 1e6]");
  if (dd_covariance != "full" && dd_covariance != "diagonal") return fail("tdcp.dd_covariance must be one of: full, diagonal");
  if (!(anchor_time_constant_s >= 1.0 && anchor_time_constant_s <= 1e6))
    return fail("tdcp.anchor_time_constant_s must be in [1, 1e6]");
  for (double s : {nhc_sigma_y_mps, nhc_sigma_z_mps, nhc_sigma_roll_radps, nhc_sigma_pitch_radps})
    if (!(s > 0.0 && s <= 100.0)) return fail("tdcp nonholonomic sigmas must be in (0, 100]");
  if (!(level_sigma_rad >= 0.0 && level_sigma_rad <= 10.0)) return fail("tdcp.level_sigma_rad must be in [0, 10] (0 = off)");
  if (!(level_deadband >= 0.0 && level_deadband < 1.0)) return fail("tdcp.level_deadband must be in [0, 1)");
  for (int i = 0; i < 6; ++i)
    if (!(qc[i] > 0.0 && qc[i] <= 1e4)) return fail("tdcp.qc entries must be in (0, 1e4]");
  if (!(max_iterations >= 1 && max_iterations <= 100)) return fail("tdcp.max_iterations must be in [1, 100]");
  if (!(gnc_steps >= 0 && gnc_steps <= 10)) return fail("tdcp.gnc_steps must be in [0, 10]");
  if (solver != "native" && solver != "ceres") return fail("tdcp.solver must be one of: native, ceres");
  if (!(function_tolerance > 0.0 && function_tolerance < 1.0)) return fail("tdcp.function_tolerance must be in (0, 1)");
  if (!(reverse_reinit_s >= 0.0 && reverse_reinit_s <= 1e4)) return fail("tdcp.reverse_reinit_s must be in [0, 1e4]");
  if (!(reinit_sigma_pos_m > 0.0 && reinit_sigma_pos_m <= 100.0)) return fail("tdcp.reinit_sigma_pos_m must be in (0, 100]");
  if (!(cn0_ref_dbhz >= 0.0 && cn0_ref_dbhz <= 60.0)) return fail("tdcp.cn0_ref_dbhz must be in [0, 60]");
  if (!(prescreen_sigma >= 0.0 && prescreen_sigma <= 1e6)) return fail("tdcp.prescreen_sigma must be in [0, 1e6]");
  if (!(prescreen_along_m > 0.0 && prescreen_along_m <= 1e3 && prescreen_cross_m > 0.0 && prescreen_cross_m <= 1e3))
    return fail("tdcp.prescreen_along_m and tdcp.prescreen_cross_m must be in (0, 1000]");
  if (linear_solver != "dense_normal_cholesky" && linear_solver != "sparse_normal_cholesky" && linear_solver != "dense_qr")
    return fail("tdcp.linear_solver must be one of: dense_normal_cholesky, sparse_normal_cholesky, dense_qr");
  if (!(start_speed_mps > 0.0 && start_speed_mps <= 10.0)) return fail("tdcp.start_speed_mps must be in (0, 10]");
  if (!(zupt_speed_mps >= 0.0 && zupt_speed_mps <= 1.0)) return fail("tdcp.zupt_speed_mps must be in [0, 1]");
  if (!(doppler_sigma_mps >= 0.0 && doppler_sigma_mps <= 100.0)) return fail("tdcp.doppler_sigma_mps must be in [0, 100]");
  if (!(zupt_sigma_mps > 0.0 && zupt_sigma_mps <= 10.0 && zupt_sigma_radps > 0.0 && zupt_sigma_radps <= 10.0))
    return fail("tdcp.zupt_sigma_mps and tdcp.zupt_sigma_radps must be in (0, 10]");
  if (!(batch_iterations >= 1 && batch_iterations <= 1000)) return fail("tdcp.batch_iterations must be in [1, 1000]");
  if (!(vo_sigma_frac > 0.0 && vo_sigma_frac <= 10.0)) return fail("tdcp.vo_sigma_frac must be in (0, 10]");
  if (!(vo_sigma_min_m > 0.0 && vo_sigma_min_m <= 100.0)) return fail("tdcp.vo_sigma_min_m must be in (0, 100]");
  if (!(vo_sigma_rad > 0.0 && vo_sigma_rad <= 10.0)) return fail("tdcp.vo_sigma_rad must be in (0, 10]");
  if (!(vo_pixel_sigma > 0.0 && vo_pixel_sigma <= 100.0)) return fail("tdcp.vo_pixel_sigma must be in (0, 100]");
  if (!(vo_max_landmarks >= 1 && vo_max_landmarks <= 10000)) return fail("tdcp.vo_max_landmarks must be in [1, 10000]");
  return spp.IsValid(why);
}

namespace {

struct PhaseSat {
  gnss::SatId sat;
  double phase_cyc = 0.0, doppler_hz = gnss::kNaN, lambda_m = 0.0, cn0_dbhz = gnss::kNaN;
  bool lli = false, half_cycle = false;
  const gnss::KeplerEphemeris* eph = nullptr;
  gnss::GpsTime t_tx;
  gnss::SatState at_tx;  // eph at t_tx, not rotated (the SPP's when it has one)
};

struct EpochData {
  gnss::GpsTime t_rx;
  std::vector<PhaseSat> sats;
  const PhaseSat* Find(const gnss::SatId& id) const {
    for (const auto& s : sats)
      if (s.sat == id) return &s;
    return nullptr;
  }
};

// spp: the epoch's single-point solution; when it lists the satellites (one per satellite of
// m with an ephemeris, in m's order), their ephemerides and transmit times are taken from it
// instead of being looked up and computed again.
EpochData Prepare(const EpochMeasurements& m, const gnss::NavData& nav, const SppSolution& spp) {
  EpochData d;
  d.t_rx = m.t_rx;
  size_t next = 0;  // spp.sats follows m.sats' order
  for (const auto& s : m.sats) {
    const SatGeometry* g = nullptr;
    if (!spp.sats.empty() && next < spp.sats.size() && spp.sats[next].sat == s.sat) g = &spp.sats[next++];
    if (!std::isfinite(s.phase_cyc) || s.phase_cyc == 0.0) continue;
    const gnss::KeplerEphemeris* eph = !spp.sats.empty() ? (g ? g->eph : nullptr) : nav.Find(s.sat, m.t_rx);
    if (!eph) continue;
    PhaseSat p;
    p.sat = s.sat;
    p.phase_cyc = s.phase_cyc;
    p.doppler_hz = s.doppler_hz;
    p.lambda_m = s.wavelength_m;
    p.lli = s.lli;
    p.half_cycle = s.half_cycle;
    p.cn0_dbhz = s.cn0_dbhz;
    p.eph = eph;
    p.t_tx = g ? g->t_tx : gnss::TransmitTimeFromPseudorange(*eph, m.t_rx, s.pseudorange_m);
    p.at_tx = g ? g->at_tx : gnss::EvaluateEphemeris(*eph, p.t_tx);
    d.sats.push_back(p);
  }
  return d;
}

// A satellite of an epoch at its transmit time, from ephemeris eph, in the ECEF frame of
// reception, and its clock: the epoch's own state when it came from the same ephemeris.
// Without light_time: at the receiver's time tag t_rx, in the ECEF frame of that instant.
Vector3d SatAtReception(const gnss::KeplerEphemeris& eph, const PhaseSat& p, const gnss::GpsTime& t_rx,
                        const Vector3d& r_rx, bool light_time, double* clock_s) {
  if (!light_time) {
    const gnss::SatState s = gnss::EvaluateEphemeris(eph, t_rx);
    *clock_s = s.clock_s;
    return s.r_ecef_m;
  }
  const gnss::SatState s = p.eph == &eph ? p.at_tx : gnss::EvaluateEphemeris(eph, p.t_tx);
  *clock_s = s.clock_s;
  return gnss::AtReception(s, r_rx).r_ecef_m;
}

struct State {
  long id = 0;
  gnss::GpsTime t;
  double pose[kPoseSize];
  double vel[kVelocitySize];
};

struct WindowFactor {
  std::shared_ptr<const Factor> f;
  std::vector<std::pair<long, bool>> blocks;  // (state id, is pose)
  bool robust = false;
  ceres::ResidualBlockId rid = nullptr;       // in the window's problem
  // the chain solver's last evaluation of f (shared by the copies of this factor)
  std::shared_ptr<ChainEvaluationCache> cache = std::make_shared<ChainEvaluationCache>();
};

Matrix4d TvgFromVehicle(const Matrix3d& C_gv, const Vector3d& r_vg_ing) {
  return Se3Inverse(MakeTransform(C_gv, r_vg_ing));
}

Matrix3d Yaw(double yaw) { return So3Exp(Vector3d(0, 0, yaw)); }

class Filter {
 public:
  Filter(const gnss::NavData& nav, const Vector3d& r_rv_inv, const TdcpOptions& opt, const VoFusion* vo)
      : nav_(nav), opt_(opt), r_rv_inv_(r_rv_inv), vo_(vo && vo->frames ? vo : nullptr) {
    if (opt_.robust != "none") loss_.reset(new ceres::LossFunctionWrapper(MakeLoss(opt_.robust_k), ceres::TAKE_OWNERSHIP));
    // one problem for the life of the filter: states and factors come and go
    // with the window instead of being rebuilt every epoch
    use_ceres_ = opt_.solver == "ceres";
    if (use_ceres_) problem_ = std::make_unique<ceres::Problem>(ProblemOptions(true));
  }

  Trajectory Run(const std::vector<EpochMeasurements>& epochs, TdcpStats* stats) {
    Trajectory traj;
    traj.method = opt_.batch ? "tdcp_batch" : "tdcp";
    if (vo_) traj.method = vo_->tight ? "tdcp+vo_tight" : "tdcp+vo";
    traj.r_rv_inv = r_rv_inv_;
    traj.has_velocity = true;
    std::vector<double> update_us;
    Vector3d guess = Vector3d::Zero();
    bool have_guess = false;
    EpochData prev;
    for (const auto& m : epochs) {
      const auto t0 = std::chrono::steady_clock::now();
      SppSolution spp = SolveSpp(m, nav_, opt_.spp, have_guess ? &guess : nullptr);
      if (spp.valid) {
        SolveVelocity(m, opt_.spp, &spp);
        guess = spp.r_ecef_m;
        have_guess = true;
      } else if (initialized_) {
        // no fix: the Doppler velocity at the filter's antenna
        SolveVelocityAt(m, nav_, opt_.spp, AntennaEcef(PoseFromBlock(states_.back().pose)) + anchor_offset_, &spp);
      }
      EpochData cur = Prepare(m, nav_, spp);
      int used = 0;
      if (!initialized_) {
        if (!spp.valid) continue;
        Initialize(spp, cur);
      } else {
        const double dt = cur.t_rx - prev.t_rx;
        if (!(dt > 1e-3)) continue;
        used = AddEpoch(prev, cur, spp, dt, stats);
      }
      prev = cur;
      prev_bias_s_ = spp.valid ? m.t_rx - spp.ReceptionTime() : gnss::kNaN;
      const State& s = states_.back();
      if (spp.valid) UpdateAnchor(spp.r_ecef_m - AntennaEcef(PoseFromBlock(s.pose)));
      EstimatedEpoch e;
      // without a fix, the last fix's clock offset still converts the tag to GPS time
      if (spp.valid) clock_offset_s_ = m.t_rx - spp.ReceptionTime();
      e.t = m.t_rx - clock_offset_s_;
      e.T_vg = PoseFromBlock(s.pose);
      e.has_orientation = yaw_initialized_;
      e.r_antenna_ecef = AntennaEcef(e.T_vg);
      e.velocity = Eigen::Map<const Vector6d>(s.vel);
      e.satellites = used;
      e.update_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      update_us.push_back(e.update_us);
      traj.epochs.push_back(e);
      if (stats) ++stats->epochs;
    }
    if (!initialized_)
      throw InputError("tdcp: no epoch has a valid single-point solution to start from; expected at least "
                       "4 satellites with pseudoranges and ephemerides");
    traj.frame = frame_;
    if (opt_.batch) Smooth(&traj);
    if (stats) {
      stats->median_update_us = update_us.empty() ? 0.0 : Quantile(update_us, 0.5);
      stats->window_solves = solves_;
      stats->solver_iterations = solver_iterations_;
      stats->p95_update_us = update_us.empty() ? 0.0 : Quantile(update_us, 0.95);
    }
    return traj;
  }

 private:
  Vector3d AntennaEcef(const Matrix4d& T_vg) const {
    const Matrix4d T_gv = Se3Inverse(T_vg);
    return frame_.EcefFromEnu(T_gv.topLeftCorner<3, 3>() * r_rv_inv_ + T_gv.topRightCorner<3, 1>());
  }

  // running average of SPP minus the filter's antenna
  void UpdateAnchor(const Vector3d& offset) {
    ++anchor_count_;
    const double w = std::max(1.0 / anchor_count_, 1.0 / opt_.anchor_time_constant_s);
    anchor_offset_ += w * (offset - anchor_offset_);
  }

  // the horizontal Doppler velocity in g, if valid
  bool DopplerHeading(const SppSolution& spp, double* yaw, double* speed) const {
    if (!spp.valid_velocity) return false;
    const Vector3d v = frame_.C_ge() * spp.v_ecef_mps;
    *speed = v.head<2>().norm();
    *yaw = std::atan2(v.y(), v.x());
    return *speed > opt_.start_speed_mps;
  }

  void SetPrior(const State& s, double sigma_yaw, double sigma_pos_m = 5.0) {
    Vector12d inv_sigma;
    inv_sigma << Vector3d::Constant(1.0 / sigma_pos_m), 1.0 / 0.05, 1.0 / 0.05, 1.0 / sigma_yaw, Vector3d::Constant(1.0 / 0.5),
        Vector3d::Constant(1.0 / 0.5);
    ReplacePrior(std::make_shared<PoseVelocityPriorFactor>(PoseFromBlock(s.pose), Eigen::Map<const Vector6d>(s.vel),
                                                           Matrix12d(inv_sigma.asDiagonal()), Vector12d::Zero()),
                 s.id);
    if (opt_.batch) batch_priors_.push_back({prior_, {{s.id, true}, {s.id, false}}, false});
  }

  // The prior on the window's first state, in place of the previous one.
  void ReplacePrior(std::shared_ptr<const Factor> prior, long id) {
    if (prior_rid_) problem_->RemoveResidualBlock(prior_rid_);
    prior_ = std::move(prior);
    prior_id_ = id;
    if (use_ceres_) prior_rid_ = AddResidual(problem_.get(), states_, {prior_, {{id, true}, {id, false}}, false});
  }

  // Appends a state to the window and its blocks to the problem.
  void PushState(const State& s) {
    states_.push_back(s);
    if (!use_ceres_) return;
    problem_->AddParameterBlock(states_.back().pose, kPoseSize, &manifold_);
    problem_->AddParameterBlock(states_.back().vel, kVelocitySize);
  }

  void Initialize(const SppSolution& spp, const EpochData&) {
    frame_ = gnss::LocalFrame(gnss::EcefToGeodetic(spp.r_ecef_m));
    geo_.r_origin_ecef = frame_.r_origin_ecef();
    geo_.C_eg = frame_.C_ge().transpose();
    geo_.r_rv_inv = r_rv_inv_;
    double yaw = 0.0, speed = 0.0;
    yaw_initialized_ = DopplerHeading(spp, &yaw, &speed);
    still_before_ = spp.valid_velocity && spp.v_ecef_mps.norm() < opt_.zupt_speed_mps;
    start_antenna_g_ = frame_.EnuFromEcef(spp.r_ecef_m);
    State s;
    s.id = next_id_++;
    s.t = spp.t_rx;
    const Matrix3d C_gv = Yaw(yaw);
    PoseToBlock(TvgFromVehicle(C_gv, start_antenna_g_ - C_gv * r_rv_inv_), s.pose);
    Eigen::Map<Vector6d>(s.vel) = Vector6d::Zero();
    if (yaw_initialized_) s.vel[0] = speed;
    PushState(s);
    SetPrior(s, yaw_initialized_ ? 0.2 : 3.0);
    initialized_ = true;
  }

  // Turns every state of the window to a heading about its antenna, the point the
  // phase has measured; the vehicle centre moves with the lever arm.
  // sigma_pos_m: the new prior's position sigma (loose when the heading is first set; tight
  // when a running filter turns, so that the window's position is not lost with its heading).
  void Reorient(double yaw, double speed, double sigma_pos_m = 5.0) {
    const Matrix3d C_gv = Yaw(yaw);
    for (auto& s : states_) {
      const Matrix4d T_gv = Se3Inverse(PoseFromBlock(s.pose));
      const Vector3d antenna_g = T_gv.topLeftCorner<3, 3>() * r_rv_inv_ + T_gv.topRightCorner<3, 1>();
      PoseToBlock(TvgFromVehicle(C_gv, antenna_g - C_gv * r_rv_inv_), s.pose);
    }
    states_.back().vel[0] = speed;
    SetPrior(states_.front(), 0.2, sigma_pos_m);
    yaw_initialized_ = true;
  }

  void AddFactor(std::shared_ptr<const Factor> f, std::vector<std::pair<long, bool>> blocks, bool robust) {
    factors_.push_back({std::move(f), std::move(blocks), robust});
    if (use_ceres_) factors_.back().rid = AddResidual(problem_.get(), states_, factors_.back());
  }

  int AddEpoch(const EpochData& a, const EpochData& b, const SppSolution& spp, double dt, TdcpStats* stats) {
    const State& last = states_.back();
    // predict with the motion prior's mean: constant body velocity
    State s;
    s.id = next_id_++;
    s.t = b.t_rx;
    // the initial guess: constant velocity, or the Doppler velocity when there is one. A
    // guess far from the truth leaves every TDCP residual in the robust loss's flat tail
    // (a car at 10 m/s predicted at rest is 300 sigma off), and nothing would pull it back.
    Vector6d w = Eigen::Map<const Vector6d>(last.vel);
    Vector6d w_new = w;
    if (yaw_initialized_ && spp.valid_velocity) {
      const Matrix3d C_vg = PoseFromBlock(last.pose).topLeftCorner<3, 3>();
      w_new.head<3>() = C_vg * (frame_.C_ge() * spp.v_ecef_mps);
    }
    PoseToBlock(Se3Exp(-dt * 0.5 * (w + w_new)) * PoseFromBlock(last.pose), s.pose);
    // with VO, its measured motion is the better guess (it holds through GNSS outages)
    Matrix4d T_ba_vo;
    const bool have_vo = vo_ && VoRelativeMotion(*vo_->frames, GpsSeconds(a.t_rx), GpsSeconds(b.t_rx), &T_ba_vo);
    if (have_vo) {
      PoseToBlock(T_ba_vo * PoseFromBlock(last.pose), s.pose);
      if (!(yaw_initialized_ && spp.valid_velocity)) w_new = -Se3Log(T_ba_vo) / dt;
    }
    std::copy(w_new.data(), w_new.data() + 6, s.vel);
    PushState(s);
    const long ia = last.id, ib = s.id;
    double yaw, speed;
    if (!yaw_initialized_) {
      if (DopplerHeading(spp, &yaw, &speed)) {
        Reorient(yaw, speed);
      } else if (spp.valid && !spp.valid_velocity) {
        // no Doppler: the SPP displacement from the start, once it is well above the SPP noise
        const Vector3d d = frame_.EnuFromEcef(spp.r_ecef_m) - start_antenna_g_;
        if (d.head<2>().norm() > 15.0) Reorient(std::atan2(d.y(), d.x()), opt_.start_speed_mps);
      }
    }
    AddFactor(std::make_shared<WnoaFactor>(dt, opt_.qc), {{ia, true}, {ia, false}, {ib, true}, {ib, false}}, false);
    AddFactor(std::make_shared<NonholonomicFactor>(opt_.nhc_sigma_y_mps, opt_.nhc_sigma_z_mps,
                                                   opt_.nhc_sigma_roll_radps, opt_.nhc_sigma_pitch_radps),
              {{ib, false}}, false);
    if (opt_.level_sigma_rad > 0.0)
      AddFactor(std::make_shared<LevelGroundFactor>(opt_.level_sigma_rad, opt_.level_deadband), {{ib, true}}, false);
    // standing still at both ends of the interval: Doppler speeds below the threshold
    const bool still_now = spp.valid_velocity && spp.v_ecef_mps.norm() < opt_.zupt_speed_mps;
    const bool standstill = opt_.zupt_speed_mps > 0.0 && still_now && still_before_;
    still_before_ = still_now;
    if (standstill) {
      AddFactor(std::make_shared<ZeroVelocityFactor>(opt_.zupt_sigma_mps, opt_.zupt_sigma_radps), {{ib, false}}, false);
      AddFactor(std::make_shared<ZeroMotionFactor>(opt_.zupt_sigma_mps * dt, opt_.zupt_sigma_radps * dt),
                {{ia, true}, {ib, true}}, false);
      std::fill(states_.back().vel, states_.back().vel + 6, 0.0);
      PoseToBlock(PoseFromBlock(states_[states_.size() - 2].pose), states_.back().pose);
      if (stats) ++stats->zupt_epochs;
    }
    if (opt_.doppler_sigma_mps > 0.0 && spp.valid_velocity && yaw_initialized_)
      AddFactor(opt_.doppler_geometry
                    ? std::make_shared<DopplerVelocityFactor>(
                          frame_.C_ge() * spp.v_ecef_mps, r_rv_inv_,
                          Eigen::Matrix3d(opt_.doppler_sigma_mps * opt_.doppler_sigma_mps * frame_.C_ge() *
                                          spp.velocity_cofactor_ecef * frame_.C_ge().transpose()))
                    : std::make_shared<DopplerVelocityFactor>(frame_.C_ge() * spp.v_ecef_mps, r_rv_inv_,
                                                              opt_.doppler_sigma_mps),
                {{ib, true}, {ib, false}}, true);
    if (vo_) AddVo(a, b, ia, ib, have_vo ? &T_ba_vo : nullptr, stats);
    const size_t first_new = factors_.size();
    // the sampling interval in true time: a receiver clock that steps (u-blox receivers keep
    // their bias within +-1 ms by millisecond jumps) samples dt minus the step apart, and each
    // satellite's phase change then differs from its Doppler prediction by its range rate
    // times the step (up to ~4 cycles per ms): the slip test needs the true interval
    const double bias_b = spp.valid ? spp.t_rx - spp.ReceptionTime() : gnss::kNaN;
    const double dt_true = std::isfinite(prev_bias_s_) && std::isfinite(bias_b) ? dt - (bias_b - prev_bias_s_) : dt;
    const int used = AddTdcp(a, b, ia, ib, dt, dt_true, stats);
    // counted before marginalising, which removes older factors: the new TDCP factors
    // touch only the last two states, which stay, so they remain the last n_new in order
    size_t n_new = factors_.size() - first_new;
    while (states_.size() > 2 && (states_.back().t - states_.front().t) > opt_.window_s + 1e-6) Marginalize();
    SolveWindow();
    // a clock-free group loses one satellite per pass: up to three passes
    const int passes = opt_.dd_covariance == "full" ? 3 : 1;
    for (int pass = 0; pass < passes && RejectOutliers(&n_new, stats); ++pass) SolveWindow();
    CheckReversing(dt, stats);
    return used;
  }

  // GPS seconds of a receiver time tag (the last fix's clock offset removed): VO's time base.
  double GpsSeconds(const gnss::GpsTime& t_rx) const { return (t_rx - clock_offset_s_).SecondsSinceEpoch(); }

  // The VO factors between epochs a and b: the relative pose (loose) or the landmarks seen at
  // both epochs (tight).
  void AddVo(const EpochData& a, const EpochData& b, long ia, long ib, const Matrix4d* T_ba, TdcpStats* stats) {
    if (!T_ba) {
      if (stats) ++stats->vo_gaps;
      return;
    }
    if (!vo_->tight) {
      const double sigma_t = std::max(opt_.vo_sigma_min_m, opt_.vo_sigma_frac * T_ba->topRightCorner<3, 1>().norm());
      Vector6d inv;
      inv << Vector3d::Constant(1.0 / sigma_t), Vector3d::Constant(1.0 / opt_.vo_sigma_rad);
      AddFactor(std::make_shared<RelativePoseFactor>(*T_ba, Matrix6d(inv.asDiagonal())), {{ia, true}, {ib, true}}, true);
      if (stats) ++stats->vo_factors;
      return;
    }
    const auto& frames = *vo_->frames;
    const int fa = NearestVoFrame(frames, GpsSeconds(a.t_rx), 0.02), fb = NearestVoFrame(frames, GpsSeconds(b.t_rx), 0.02);
    if (fa < 0 || fb < 0) {
      if (stats) ++stats->vo_gaps;
      return;
    }
    // the tracks seen in stereo at both frames (ids increase along each list)
    std::vector<std::pair<Vector3d, Vector3d>> both;
    const auto& oa = frames[fa].observations;
    const auto& ob = frames[fb].observations;
    for (size_t i = 0, j = 0; i < oa.size() && j < ob.size();) {
      if (oa[i].first < ob[j].first) {
        ++i;
      } else if (ob[j].first < oa[i].first) {
        ++j;
      } else {
        both.emplace_back(oa[i].second, ob[j].second);
        ++i, ++j;
      }
    }
    if (both.empty()) {
      if (stats) ++stats->vo_gaps;
      return;
    }
    const size_t n = std::min(both.size(), static_cast<size_t>(opt_.vo_max_landmarks));
    for (size_t k = 0; k < n; ++k) {
      const auto& [obs_a, obs_b] = both[k * both.size() / n];
      AddFactor(std::make_shared<StereoPairFactor>(vo_->rig, obs_a, obs_b, opt_.vo_pixel_sigma), {{ia, true}, {ib, true}},
                true);
      if (stats) ++stats->vo_landmark_factors;
    }
  }

  // A heading wrong by half a turn explains the phases and Dopplers as well as the right
  // one, with the vehicle driving backwards. When the estimate has driven backwards for
  // reverse_reinit_s, the window is turned about its antennas to the direction of its
  // velocity and driven forwards.
  void CheckReversing(double dt, TdcpStats* stats) {
    if (opt_.reverse_reinit_s <= 0.0 || !yaw_initialized_) return;
    const State& s = states_.back();
    reverse_s_ = s.vel[0] < -opt_.start_speed_mps ? reverse_s_ + dt : 0.0;
    if (reverse_s_ < opt_.reverse_reinit_s) return;
    const Matrix3d C_gv = PoseFromBlock(s.pose).topLeftCorner<3, 3>().transpose();
    const Vector3d v_g = C_gv * Vector3d(s.vel[0], s.vel[1], s.vel[2]);
    const double speed = v_g.head<2>().norm();
    // forwards first: Reorient's new prior takes the first state's velocity as its mean
    for (auto& st : states_) {
      const double omega_z = st.vel[5];
      const double nu = std::fabs(st.vel[0]);
      std::fill(st.vel, st.vel + 6, 0.0);
      st.vel[0] = nu;
      st.vel[5] = omega_z;
    }
    Reorient(std::atan2(v_g.y(), v_g.x()), speed, opt_.reinit_sigma_pos_m);
    reverse_s_ = 0.0;
    if (stats) ++stats->heading_reinit;
    SolveWindow();
  }

  // One factor per satellite of a clock-free group (dd_covariance: full).
  void AddClockFreeGroup(const std::shared_ptr<const TdcpClockFreeGroup>& grp, long ia, long ib, TdcpStats* stats) {
    for (size_t k = 0; k < grp->sats().size(); ++k) {
      AddFactor(std::make_shared<TdcpClockFreeFactor>(grp, static_cast<int>(k)), {{ia, true}, {ib, true}}, true);
      if (stats) ++stats->tdcp_factors;
    }
  }

  // Drops the newest epoch's TDCP factors whose whitened residual is beyond reject_sigma.
  // A clock-free group loses only its worst satellite per pass (the others' residuals
  // include it through the clock estimate) and is rebuilt without it; a group left with one
  // satellite goes.
  // *n_new: the number of the newest factors, updated.
  bool RejectOutliers(size_t* n_new_io, TdcpStats* stats) {
    const size_t n_new = *n_new_io;
    if (n_new == 0) return false;
    std::vector<WindowFactor> kept(factors_.begin(), factors_.end() - static_cast<long>(n_new));
    std::vector<WindowFactor> fresh(factors_.end() - static_cast<long>(n_new), factors_.end());
    // the worst satellite of each group beyond the threshold
    std::map<const TdcpClockFreeGroup*, std::pair<int, double>> worst;
    auto residual = [&](const WindowFactor& f) {
      std::vector<const double*> ptrs;
      for (const auto& b : f.blocks) ptrs.push_back(BlockPtr(states_, b));
      double r = 0.0;
      f.f->Evaluate(ptrs.data(), &r, nullptr);
      return std::fabs(r);
    };
    for (const WindowFactor& f : fresh) {
      const auto* cf = dynamic_cast<const TdcpClockFreeFactor*>(f.f.get());
      if (!f.robust || !cf) continue;
      const double r = residual(f);
      auto& w = worst.try_emplace(cf->group().get(), -1, opt_.reject_sigma).first->second;
      if (r > w.second) w = {cf->index(), r};
    }
    bool removed = false;
    struct Rebuilt {
      std::shared_ptr<const TdcpClockFreeGroup> grp;
      long ia, ib;
    };
    std::vector<Rebuilt> rebuilt;  // in the factors' order
    for (const WindowFactor& f : fresh) {
      const auto* cf = dynamic_cast<const TdcpClockFreeFactor*>(f.f.get());
      if (cf) {
        const auto w = worst.find(cf->group().get());
        if (w == worst.end() || w->second.first < 0) {
          kept.push_back(f);
          continue;
        }
        removed = true;
        if (use_ceres_) problem_->RemoveResidualBlock(f.rid);
        if (cf->index() == w->second.first) {
          if (stats) ++stats->rejected;
          if (cf->group()->sats().size() > 2)
            rebuilt.push_back({cf->group()->Without(cf->index()), f.blocks[0].first, f.blocks[1].first});
        }
        continue;
      }
      if (f.robust && residual(f) > opt_.reject_sigma) {
        removed = true;
        if (use_ceres_) problem_->RemoveResidualBlock(f.rid);
        if (stats) ++stats->rejected;
        continue;
      }
      kept.push_back(f);
    }
    if (!removed) return false;
    const size_t n_old = factors_.size() - n_new;
    factors_.swap(kept);
    for (const Rebuilt& r : rebuilt) AddClockFreeGroup(r.grp, r.ia, r.ib, nullptr);  // counted when first added
    *n_new_io = factors_.size() - n_old;
    return true;
  }

  // The sigma of one satellite's time-differenced phase: tdcp_sigma_m / sqrt(2) at or above
  // cn0_ref_dbhz (so that a double difference of two such satellites has tdcp_sigma_m),
  // growing as 10^(-C/N0 / 20) below it: the SIGMA-epsilon form, variance proportional to
  // 10^(-C/N0 / 10) (Hartinger and Brunner, "Variances of GPS phase observations: the
  // SIGMA-epsilon model", GPS Solutions 2(4), 1999).
  double SatSigma(double cn0_dbhz) const {
    double f = 1.0;
    if (opt_.cn0_ref_dbhz > 0.0 && std::isfinite(cn0_dbhz))
      f = std::max(1.0, std::pow(10.0, (opt_.cn0_ref_dbhz - cn0_dbhz) / 20.0));
    return opt_.tdcp_sigma_m / std::sqrt(2.0) * f;
  }

  struct ScreenRow {
    Vector3d u_b;    // receiver to satellite at b (ECEF)
    double y_m;      // measured minus predicted range change
    double sigma_m;
  };

  // Weighted least squares of y = -u_b . delta + c dt_clock over the epoch's satellites, with
  // delta (ECEF) the correction to the predicted antenna displacement under a prior that is
  // loose along the vehicle's x axis (prescreen_along_m) and tight across it
  // (prescreen_cross_m): the nonholonomic motion. While the largest normalised residual
  // exceeds prescreen_sigma, that satellite is dropped (a slip, a non-line-of-sight or
  // multipath-hit phase). Returns the inlier flags; *delta is the last fit's correction.
  std::vector<bool> Screen(const std::vector<ScreenRow>& rows, const Matrix4d& T_vg_pred, Vector3d* delta) const {
    std::vector<bool> in(rows.size(), true);
    const Matrix3d C_ev = geo_.C_eg * T_vg_pred.topLeftCorner<3, 3>().transpose();
    Vector3d prior_inv_var;
    const double cross = yaw_initialized_ ? opt_.prescreen_cross_m : opt_.prescreen_along_m;
    prior_inv_var << 1.0 / (opt_.prescreen_along_m * opt_.prescreen_along_m), 1.0 / (cross * cross),
        1.0 / (cross * cross);
    const Eigen::Matrix4d N_prior = [&] {
      Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
      N.topLeftCorner<3, 3>() = C_ev * prior_inv_var.asDiagonal() * C_ev.transpose();
      N(3, 3) = 1e-12;  // the clock is free
      return N;
    }();
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    for (size_t iter = 0; iter <= rows.size(); ++iter) {
      Eigen::Matrix4d N = N_prior;
      Eigen::Vector4d g = Eigen::Vector4d::Zero();
      int n = 0;
      for (size_t i = 0; i < rows.size(); ++i) {
        if (!in[i]) continue;
        Eigen::Vector4d h;
        h << -rows[i].u_b, 1.0;
        const double w = 1.0 / (rows[i].sigma_m * rows[i].sigma_m);
        N += w * h * h.transpose();
        g += w * rows[i].y_m * h;
        ++n;
      }
      if (n == 0) break;
      x = N.ldlt().solve(g);
      double worst = 0.0;
      size_t wi = 0;
      for (size_t i = 0; i < rows.size(); ++i) {
        if (!in[i]) continue;
        const double r = std::fabs(rows[i].y_m - (-rows[i].u_b.dot(x.head<3>()) + x[3])) / rows[i].sigma_m;
        if (r > worst) {
          worst = r;
          wi = i;
        }
      }
      if (worst <= opt_.prescreen_sigma) break;
      in[wi] = false;
    }
    *delta = x.head<3>();
    return in;
  }

  // Moves a state so that its antenna moves by d_g (in g), keeping its attitude.
  void MoveAntenna(State* s, const Vector3d& d_g) const {
    Matrix4d T_gv = Se3Inverse(PoseFromBlock(s->pose));
    T_gv.topRightCorner<3, 1>() += d_g;
    PoseToBlock(Se3Inverse(T_gv), s->pose);
  }

  int AddTdcp(const EpochData& a, const EpochData& b, long ia, long ib, double dt, double dt_true, TdcpStats* stats) {
    const State& sa = states_[states_.size() - 2];
    const State& sb = states_.back();
    const Vector3d ra = AntennaEcef(PoseFromBlock(sa.pose)) + anchor_offset_;
    const Vector3d rb = AntennaEcef(PoseFromBlock(sb.pose)) + anchor_offset_;
    const gnss::Geodetic geo_b = gnss::EcefToGeodetic(rb);
    const double doy = gnss::FractionalDayOfYear(b.t_rx);
    const double mask = gnss::DegToRad(opt_.elevation_mask_deg);
    struct Cand {
      gnss::SatId sat;
      Vector3d s_a, s_b;
      double sd_m;     // lambda dL + c d(dts) - d(tropo) [+ d(iono)]
      double el;
      double q_cyc;    // Doppler test statistic
      bool has_q;
      double sigma_m;  // of sd_m (C/N0 weighting)
    };
    std::vector<Cand> cands;
    for (const PhaseSat& pb : b.sats) {
      const PhaseSat* pa = a.Find(pb.sat);
      if (!pa) continue;
      if (pb.lli) {
        if (stats) ++stats->slips_flagged;
        continue;
      }
      // a half-cycle ambiguity resolved (or lost) between the epochs can step the phase by half a cycle
      if (pa->half_cycle != pb.half_cycle) {
        if (stats) ++stats->half_cycle_skipped;
        continue;
      }
      // one ephemeris for both epochs: a set change must not enter the difference
      const gnss::KeplerEphemeris* eph = pa->eph;
      if (std::fabs(b.t_rx - eph->toe) > 4 * 3600.0) continue;
      Cand c;
      c.sat = pb.sat;
      double clk_a, clk_b;
      c.s_a = SatAtReception(*eph, *pa, a.t_rx, ra, opt_.light_time, &clk_a);
      c.s_b = SatAtReception(*eph, pb, b.t_rx, rb, opt_.light_time, &clk_b);
      const gnss::AzEl azel_a = gnss::AzimuthElevation(ra, c.s_a);
      const gnss::AzEl azel_b = gnss::AzimuthElevation(rb, c.s_b);
      c.el = azel_b.el_rad;
      if (azel_a.el_rad < mask || azel_b.el_rad < mask) continue;
      c.sd_m = pb.lambda_m * (pb.phase_cyc - pa->phase_cyc);
      if (opt_.satellite_clock_drift) c.sd_m += kSpeedOfLight_mps * (clk_b - clk_a);
      if (opt_.troposphere)
        c.sd_m -= gnss::SlantTroposphereDelay(azel_b.el_rad, geo_b.lat_rad, geo_b.h_m, doy) -
                  gnss::SlantTroposphereDelay(azel_a.el_rad, geo_b.lat_rad, geo_b.h_m, doy);
      if (opt_.ionosphere && nav_.gps_iono.valid)
        // the ICD form jumps where its day term ends: a step no phase difference has
        c.sd_m += gnss::IonoScaleFromL1(pb.lambda_m) * kSpeedOfLight_mps *
                  (gnss::KlobucharDelay(nav_.gps_iono, geo_b, azel_b, b.t_rx.tow_s(), true).delay_s -
                   gnss::KlobucharDelay(nav_.gps_iono, geo_b, azel_a, a.t_rx.tow_s(), true).delay_s);
      c.sigma_m = SatSigma(std::fmin(pa->cn0_dbhz, pb.cn0_dbhz));
      if (opt_.elevation_weighting) {
        const double sin_el = std::sin(std::fmin(azel_a.el_rad, azel_b.el_rad));
        c.sigma_m *= std::sqrt(0.5 * (1.0 + 1.0 / (sin_el * sin_el)));
      }
      c.has_q = std::isfinite(pa->doppler_hz) && std::isfinite(pb.doppler_hz);
      c.q_cyc = c.has_q ? (pb.phase_cyc - pa->phase_cyc) + 0.5 * (pa->doppler_hz + pb.doppler_hz) * dt_true : 0.0;
      cands.push_back(c);
    }
    // between-satellite Doppler test: the receiver clock is common, a slip is not
    std::vector<double> qs;
    for (const auto& c : cands)
      if (c.has_q) qs.push_back(c.q_cyc);
    if (qs.size() >= 3) {
      const double med = NearestQuantile(qs, 0.5);
      std::vector<Cand> kept;
      for (const auto& c : cands) {
        if (c.has_q && std::fabs(c.q_cyc - med) > opt_.slip_threshold_cyc) {
          if (stats) ++stats->slips_detected;
          continue;
        }
        kept.push_back(c);
      }
      cands.swap(kept);
    }
    // robust screening of the epoch's phases against each other and the motion prediction
    if (opt_.prescreen_sigma > 0.0 && !cands.empty()) {
      std::vector<ScreenRow> rows;
      for (const auto& c : cands) {
        const Vector3d d_a = c.s_a - ra, d_b = c.s_b - rb;
        ScreenRow r;
        r.u_b = d_b / d_b.norm();
        r.y_m = c.sd_m - gnss::RangeChange(d_a, d_b, c.s_b - c.s_a, rb - ra);
        r.sigma_m = c.sigma_m;
        rows.push_back(r);
      }
      Vector3d delta;
      const std::vector<bool> inlier = Screen(rows, PoseFromBlock(sb.pose), &delta);
      std::vector<Cand> kept;
      for (size_t i = 0; i < cands.size(); ++i) {
        if (inlier[i]) kept.push_back(cands[i]);
        else if (stats) ++stats->prescreen_rejected;
      }
      cands.swap(kept);
      // the screened displacement is the new state's initial guess
      if (cands.size() >= 2) MoveAntenna(&states_.back(), frame_.C_ge() * delta);
    }
    // per system: the highest satellite is the reference
    std::map<gnss::System, std::vector<const Cand*>> by_sys;
    for (const auto& c : cands) by_sys[c.sat.sys].push_back(&c);
    int used = 0;
    for (auto& [sys, list] : by_sys) {
      if (list.size() < 2) continue;
      if (opt_.dd_covariance == "full") {
        std::vector<TdcpPhaseChange> sats;
        for (const Cand* c : list) sats.push_back({c->s_a, c->s_b, c->sd_m, c->sigma_m});
        AddClockFreeGroup(std::make_shared<TdcpClockFreeGroup>(geo_, ra, std::move(sats), loss_.get()), ia, ib, stats);
        used += static_cast<int>(list.size());
        continue;
      }
      const Cand* ref = *std::max_element(list.begin(), list.end(), [](const Cand* x, const Cand* y) { return x->el < y->el; });
      for (const Cand* c : list) {
        if (c == ref) continue;
        AddFactor(std::make_shared<TdcpFactor>(geo_, ra, c->s_a, c->s_b, ref->s_a, ref->s_b, c->sd_m - ref->sd_m,
                                               std::hypot(c->sigma_m, ref->sigma_m)),
                  {{ia, true}, {ib, true}}, true);
        if (stats) ++stats->tdcp_factors;
      }
      used += static_cast<int>(list.size());
    }
    return used;
  }

  State* Find(std::deque<State>& states, long id) {
    const long i = id - states.front().id;
    return (i >= 0 && i < static_cast<long>(states.size())) ? &states[i] : nullptr;
  }

  double* BlockPtr(std::deque<State>& states, const std::pair<long, bool>& b) {
    State* s = Find(states, b.first);
    return b.second ? s->pose : s->vel;
  }

  static ceres::Problem::Options ProblemOptions(bool fast_removal) {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.enable_fast_removal = fast_removal;
    return po;
  }

  ceres::ResidualBlockId AddResidual(ceres::Problem* problem, std::deque<State>& states, const WindowFactor& f) {
    std::vector<double*> blocks;
    for (const auto& b : f.blocks) blocks.push_back(BlockPtr(states, b));
    return problem->AddResidualBlock(MakeCeresCost(f.f), f.robust ? loss_.get() : nullptr, blocks);
  }

  void Solve(int iterations, ceres::Problem* problem) const {
    ceres::Solver::Options so;
    so.trust_region_strategy_type = ceres::DOGLEG;
    so.linear_solver_type = opt_.linear_solver == "dense_qr"                 ? ceres::DENSE_QR
                            : opt_.linear_solver == "sparse_normal_cholesky" ? ceres::SPARSE_NORMAL_CHOLESKY
                                                                             : ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, problem, &summary);
  }

  ceres::LossFunction* MakeLoss(double k) const {
    if (opt_.robust == "dcs") return new DcsLoss(k);
    if (opt_.robust == "cauchy") return new ceres::CauchyLoss(k);
    return new ceres::HuberLoss(k);
  }

  void SolveWindow() {
    if (loss_ && opt_.gnc_steps > 0) {
      for (int n = opt_.gnc_steps; n >= 1; --n) {
        loss_->Reset(MakeLoss(opt_.robust_k * std::ldexp(1.0, n)), ceres::TAKE_OWNERSHIP);
        for (auto& f : factors_) f.cache->valid = false;
        SolveWindowOnce();
      }
      loss_->Reset(MakeLoss(opt_.robust_k), ceres::TAKE_OWNERSHIP);
      // the clock-free factors' own values depend on the loss: the chain solver's copies go
      for (auto& f : factors_) f.cache->valid = false;
    }
    SolveWindowOnce();
  }

  void SolveWindowOnce() {
    if (use_ceres_) {
      Solve(opt_.max_iterations, problem_.get());
      return;
    }
    // the window as a chain: state i is states_[i], factors by state index
    chain_states_.clear();
    for (auto& st : states_) chain_states_.push_back({st.pose, st.vel});
    const long id0 = states_.front().id;
    chain_factors_.resize(factors_.size() + (prior_ ? 1 : 0));
    size_t k = 0;
    auto add = [&](const Factor* f, const std::vector<std::pair<long, bool>>& blocks, bool robust,
                   ChainEvaluationCache* cache) {
      ChainFactor& cf = chain_factors_[k++];
      cf.factor = f;
      cf.blocks.clear();
      for (const auto& b : blocks) cf.blocks.push_back({static_cast<int>(b.first - id0), b.second});
      cf.loss = robust ? loss_.get() : nullptr;
      cf.cache = cache;
    };
    // a new prior has no evaluation yet
    if (prior_ != cached_prior_) {
      prior_cache_ = ChainEvaluationCache{};
      cached_prior_ = prior_;
    }
    if (prior_) add(prior_.get(), {{prior_id_, true}, {prior_id_, false}}, false, &prior_cache_);
    // (the cache holds the factor's own residual and Jacobians: the robust weight is applied after)
    for (const auto& f : factors_) add(f.f.get(), f.blocks, f.robust, f.cache.get());
    ChainSolverOptions co;
    co.max_iterations = opt_.max_iterations;
    co.function_tolerance = opt_.function_tolerance;
    const ChainSolverSummary sum = SolveChain(chain_states_, chain_factors_, co);
    solver_iterations_ += sum.iterations;
    ++solves_;
  }

  // A problem of its own for the given states and factors (the smoother).
  void SolveOnce(int iterations, std::deque<State>& states, const std::vector<WindowFactor>& factors,
                 const std::shared_ptr<const Factor>& prior) {
    ceres::Problem problem(ProblemOptions(false));
    for (auto& s : states) {
      problem.AddParameterBlock(s.pose, kPoseSize, &manifold_);
      problem.AddParameterBlock(s.vel, kVelocitySize);
    }
    if (prior) AddResidual(&problem, states, {prior, {{prior_id_, true}, {prior_id_, false}}, false});
    for (const auto& f : factors) AddResidual(&problem, states, f);
    Solve(iterations, &problem);
  }

  // Linearises what touches the oldest state and folds it into a prior on the next.
  void Marginalize() {
    const long id0 = states_.front().id, id1 = states_[1].id;
    auto col = [&](const std::pair<long, bool>& b) { return (b.first == id0 ? 0 : 12) + (b.second ? 0 : 6); };
    Eigen::Matrix<double, 24, 24> H = Eigen::Matrix<double, 24, 24>::Zero();
    Eigen::Matrix<double, 24, 1> g = Eigen::Matrix<double, 24, 1>::Zero();
    // fixed-capacity buffers: no factor has more than 12 rows or 4 blocks
    constexpr int kMaxRows = 12;
    using Rows6 = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor, kMaxRows, 6>;
    auto accumulate = [&](const WindowFactor& f) {
      const int m = f.f->ResidualSize();
      const size_t n = f.blocks.size();
      if (m > kMaxRows || n > 4) throw std::logic_error("tdcp: a factor beyond the marginalisation buffers");
      std::array<const double*, 4> ptrs{};
      std::array<Rows6, 4> J;
      std::array<double*, 4> jp{};
      for (size_t i = 0; i < n; ++i) {
        ptrs[i] = BlockPtr(states_, f.blocks[i]);
        J[i].setZero(m, 6);
        jp[i] = J[i].data();
      }
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1> r(m);
      f.f->Evaluate(ptrs.data(), r.data(), jp.data());
      double w = 1.0;
      if (f.robust && loss_) {
        double rho[3];
        loss_->Evaluate(r.squaredNorm(), rho);
        w = std::sqrt(std::max(rho[1], 0.0));
      }
      // block by block (a factor's blocks are distinct): H(a, b) += w^2 J_a^T J_b, g(a) += w^2 J_a^T r
      const double w2 = w * w;
      for (size_t i = 0; i < n; ++i) {
        const int ci = col(f.blocks[i]);
        g.segment<6>(ci).noalias() += w2 * J[i].transpose().lazyProduct(r);
        for (size_t k = 0; k < n; ++k)
          H.block<6, 6>(ci, col(f.blocks[k])).noalias() += w2 * J[i].transpose().lazyProduct(J[k]);
      }
    };
    if (prior_ && prior_id_ == id0) accumulate({prior_, {{id0, true}, {id0, false}}, false});
    std::vector<WindowFactor> keep;
    keep.reserve(factors_.size());
    for (auto& f : factors_) {
      bool touches = false;
      for (const auto& b : f.blocks) touches |= b.first == id0;
      if (touches) {
        accumulate(f);
        if (use_ceres_) problem_->RemoveResidualBlock(f.rid);
        if (opt_.batch) {
          batch_factors_.push_back(f);  // the smoother keeps what the filter folds away
          batch_factors_.back().cache.reset();  // (it solves with Ceres: the chain solver's products go)
        }
      } else {
        keep.push_back(std::move(f));  // factors_ is replaced by keep below
      }
    }
    const Matrix12d H00 = H.topLeftCorner<12, 12>() + 1e-9 * Matrix12d::Identity();
    const Eigen::LDLT<Matrix12d> H00inv(H00);
    const Matrix12d Hs = H.bottomRightCorner<12, 12>() - H.bottomLeftCorner<12, 12>() * H00inv.solve(H.topRightCorner<12, 12>());
    const Vector12d gs = g.tail<12>() - H.bottomLeftCorner<12, 12>() * H00inv.solve(g.head<12>());
    const Eigen::LLT<Matrix12d> llt(0.5 * (Hs + Hs.transpose()) + 1e-9 * Matrix12d::Identity());
    const Matrix12d L = llt.matrixL();
    const Matrix12d R = L.transpose();
    const Vector12d b = L.triangularView<Eigen::Lower>().solve(gs);
    const State& s1 = states_[1];
    auto prior = std::make_shared<PoseVelocityPriorFactor>(PoseFromBlock(s1.pose), Eigen::Map<const Vector6d>(s1.vel), R, b);
    factors_.swap(keep);
    if (opt_.batch) batch_states_.push_back(states_.front());
    if (prior_rid_) problem_->RemoveResidualBlock(prior_rid_);
    prior_rid_ = nullptr;
    if (use_ceres_) {
      problem_->RemoveParameterBlock(states_.front().pose);
      problem_->RemoveParameterBlock(states_.front().vel);
    }
    states_.pop_front();
    ReplacePrior(prior, id1);
  }

  // The whole run at once, from the filter's estimates.
  void Smooth(Trajectory* traj) {
    for (const auto& s : states_) batch_states_.push_back(s);
    batch_factors_.insert(batch_factors_.end(), factors_.begin(), factors_.end());
    std::deque<State> all(batch_states_.begin(), batch_states_.end());
    // the first prior only: later ones summarise factors that are all here
    const std::shared_ptr<const Factor> first_prior = batch_priors_.empty() ? nullptr : batch_priors_.front().f;
    const long saved = prior_id_;
    prior_id_ = batch_priors_.empty() ? all.front().id : batch_priors_.front().blocks[0].first;
    SolveOnce(opt_.batch_iterations, all, batch_factors_, first_prior);
    prior_id_ = saved;
    // states and output epochs are one to one, in order
    size_t i = 0;
    for (auto& e : traj->epochs) {
      if (i >= all.size()) break;
      e.T_vg = PoseFromBlock(all[i].pose);
      e.velocity = Eigen::Map<const Vector6d>(all[i].vel);
      e.r_antenna_ecef = AntennaEcef(e.T_vg);
      ++i;
    }
  }

  const gnss::NavData& nav_;
  TdcpOptions opt_;
  Vector3d r_rv_inv_;
  std::unique_ptr<ceres::LossFunctionWrapper> loss_;
  PoseManifold manifold_;
  gnss::LocalFrame frame_;
  TdcpGeometry geo_;
  bool initialized_ = false, yaw_initialized_ = false;
  Vector3d start_antenna_g_ = Vector3d::Zero();
  Vector3d anchor_offset_ = Vector3d::Zero();
  bool still_before_ = false;
  double reverse_s_ = 0.0;  // how long the estimate has driven backwards
  double clock_offset_s_ = 0.0;
  double prev_bias_s_ = gnss::kNaN;  // the previous epoch's receiver clock bias from SPP (s), NaN without a fix
  const VoFusion* vo_ = nullptr;
  long anchor_count_ = 0;
  long next_id_ = 0;
  std::deque<State> states_;
  std::vector<WindowFactor> factors_;
  std::shared_ptr<const Factor> prior_;
  long prior_id_ = 0;
  std::unique_ptr<ceres::Problem> problem_;  // the window: states_, factors_ and prior_ (solver: ceres)
  bool use_ceres_ = false;
  long solver_iterations_ = 0, solves_ = 0;  // chain solver, for the statistics
  std::vector<ChainState> chain_states_;     // the window for the chain solver (solver: native)
  std::vector<ChainFactor> chain_factors_;
  ceres::ResidualBlockId prior_rid_ = nullptr;
  std::shared_ptr<const Factor> cached_prior_;  // the prior whose evaluation prior_cache_ holds
  ChainEvaluationCache prior_cache_;
  // batch mode: everything, kept
  std::vector<State> batch_states_;
  std::vector<WindowFactor> batch_factors_, batch_priors_;
};

}  // namespace

Trajectory RunTdcpOdometry(const std::vector<EpochMeasurements>& epochs, const gnss::NavData& nav,
                           const Vector3d& r_rv_inv, const TdcpOptions& opt, TdcpStats* stats, const VoFusion* vo) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError(why);
  Filter f(nav, r_rv_inv, opt, vo);
  return f.Run(epochs, stats);
}

}  // namespace gvo::est
