// TDCP odometry: the paper's single-receiver GPS odometry as a sliding-window
// factor graph (Congram and Barfoot), solved with Ceres' Dogleg.
//
// State per epoch: the pose T_vg and the body-centric velocity (see
// factors.h). Factors: TDCP double differences between consecutive epochs
// (reference: the highest satellite of each system; satellites only while in
// lock: the receiver's loss-of-lock flag and a between-satellite Doppler
// prediction test reject slips), with a robust loss (Cauchy by default; DCS, Huber or none); the
// nonholonomic constraint on every velocity; the WNOA motion prior between
// consecutive states.
//
// The window holds `window_s` of epochs and runs forward only (a filter).
// The oldest state leaves the window by marginalisation: the factors that
// touch it are linearised at the current estimate (robust weights applied as
// IRLS weights) and their Schur complement becomes a Gaussian prior on the
// next state. With `batch`, every factor is kept and the whole run is solved
// once more at the end (a smoother, for comparison).
//
// Initialisation comes from the data alone: the ENU origin is the first valid
// SPP antenna position; the heading is set from the Doppler velocity (or,
// without Doppler, the SPP displacement) when the vehicle first moves. Before
// that the vehicle is held still by the motion prior.
// The TDCP geometry (lines of sight) is anchored at the filter's antenna
// position plus a running average of its offset from SPP: TDCP is sensitive
// to the absolute position at ~1e-4 m per metre, and the average brings the
// anchor from one epoch's SPP error down to SPP's bias.
// After each solve, the epoch's new TDCP factors whose whitened residual
// exceeds `reject_sigma` are removed and the window is solved again.
// Epochs with fewer than 2 satellites of a system contribute no TDCP factor
// for it; the motion prior carries the state through (0 satellites too).
#pragma once

#include <string>
#include <vector>

#include "estimator/gnss/observables.h"
#include "estimator/gnss/spp.h"
#include "estimator/graph/factors.h"
#include "estimator/graph/stereo_factors.h"
#include "estimator/trajectory.h"
#include "estimator/vo_frames.h"
#include "sensors/common/lie.h"
#include "sensors/common/validation.h"
#include "sensors/gnss/ephemeris.h"

namespace gvo::est {

// The robust loss on the TDCP (and Doppler and VO) factors.
enum class RobustLoss { kDcs, kCauchy, kHuber, kNone };
const std::vector<std::string>& RobustLossNames();  // dcs, cauchy, huber, none
// The double differences' covariance (TdcpOptions::dd_covariance).
enum class DdCovariance { kFull, kDiagonal };
const std::vector<std::string>& DdCovarianceNames();  // full, diagonal
// The window's solver and, with Ceres, its linear solver.
enum class WindowSolver { kNative, kCeres };
const std::vector<std::string>& WindowSolverNames();  // native, ceres
enum class LinearSolver { kDenseNormalCholesky, kSparseNormalCholesky, kDenseQr };
const std::vector<std::string>& LinearSolverNames();  // dense_normal_cholesky, sparse_normal_cholesky, dense_qr

struct TdcpOptions {
  double window_s = 10.0;            // sliding window length
  double tdcp_sigma_m = 0.03;        // double-difference sigma
  RobustLoss robust = RobustLoss::kCauchy;  // Cauchy(2): the authors' later choice
  // kernel width, in sigmas: 1 ranks first of 21 variants on the simulated ublox drives and on
  // UrbanNav, and changes nothing on the survey drives (docs/field.md, Cauchy k = 1)
  double robust_k = 1.0;
  double elevation_mask_deg = 10.0;
  double slip_threshold_cyc = 0.8;   // between-satellite Doppler prediction test (cycles)
  double reject_sigma = 5.0;         // after the solve, new TDCP factors beyond this are dropped
  // The double differences' covariance: diagonal (one TdcpFactor per satellite against the
  // highest one, sigmas root-sum-squared, the correlation through the reference ignored) or
  // full (the correlation kept, as the receiver clock change eliminated per system and epoch
  // pair, with the robust loss on each satellite: TdcpClockFreeFactor). Full is not the
  // default: on the simulated field drives and the Nagoya log it was worse (docs/field.md).
  DdCovariance dd_covariance = DdCovariance::kDiagonal;
  // C/N0 weighting: below this C/N0 a satellite's phase sigma grows as 10^((ref - C/N0)/20)
  // (0 = off, every satellite tdcp_sigma_m / sqrt 2)
  double cn0_ref_dbhz = 40.0;
  // Elevation weighting on top of C/N0: the sigma also grows as sqrt((1 + 1/sin^2 el) / 2),
  // the a = b case of sigma^2 = a^2 + b^2 / sin^2 el (RTKLIB manual 2.4.2, E.6), 1 at the zenith
  bool elevation_weighting = false;
  // Screening of each epoch's phases before they enter the graph (0 = off): a satellite
  // whose normalised residual in a least-squares fit of the epoch's displacement and clock
  // change exceeds this is dropped. The fit's prior on the predicted displacement has
  // these sigmas along and across the vehicle.
  double prescreen_sigma = 4.0;
  double prescreen_along_m = 3.0, prescreen_cross_m = 0.5;
  double anchor_time_constant_s = 120.0;  // averaging of the SPP offset that anchors the geometry
  bool troposphere = true;           // UNB3m + Niell
  // Fidelity of the phase model. Off, each reproduces a simplification of the paper's released
  // implementation (PAPER.md: utiasASRL/cpo), so that its cost can be measured against truth:
  // the satellite clocks' change between the epochs on the phase difference (off: none), and
  // the satellites at their transmit time rotated into the ECEF frame of reception (off: at the
  // receiver's time tag, no light time and no Earth rotation).
  bool satellite_clock_drift = true;
  bool light_time = true;
  bool ionosphere = true;            // Klobuchar, jump-free day term (the paper omitted it)
  // nonholonomic sigmas: lateral, vertical (m/s), roll and pitch rates (rad/s)
  double nhc_sigma_y_mps = 0.1, nhc_sigma_z_mps = 0.1;
  double nhc_sigma_roll_radps = 0.1, nhc_sigma_pitch_radps = 0.1;
  // Level-ground prior on the pitch and roll of every state after the first (beyond the paper;
  // LevelGroundFactor): its sigma (rad, on the sine of the grade; 0 = off, as the paper) and its
  // deadband (the sine of the grade it leaves free). The default bounds the grade softly beyond
  // 10 degrees (sin = 0.17): on no simulated drive of scenarios/field or scenarios/hilly (grades
  // up to 14 %) did it cost more than 2 %, and it keeps a street canyon's weak vertical from
  // tilting the window (UrbanNav GPS only: 50 m drift 11.2 -> 7.4 m; docs/field.md). A vehicle
  // that climbs steeper than 10 degrees needs level_sigma_rad: 0, or a larger deadband.
  double level_sigma_rad = 0.02;
  double level_deadband = 0.17;
  // WNOA power spectral densities, linear (x, y, z) and angular (x, y, z). The forward 2
  // m^2/s^3 (the paper's UGV config ships 0.5, its authors' code default is 1.0) admits a
  // car's braking and starts: at 0.5 the prior lags them and TDCP ends worse than plain
  // Doppler integration on the car-like ublox and phone drives (docs/field.md).
  Vector6d qc = (Vector6d() << 2.0, 0.01, 0.1, 0.01, 0.01, 0.1).finished();
  int max_iterations = 20;           // Dogleg iterations per epoch (at most; converged solves stop early)
  // Graduated robust kernel: before the final solve, the window is solved with the kernel
  // width at robust_k * 2^n for n = gnc_steps .. 1 (0 = one solve at robust_k), so that a poor
  // initial guess cannot leave every phase in the kernel's flat tail
  int gnc_steps = 0;
  // The window's solver: native (Dogleg on the block-tridiagonal chain, estimator/graph/chain_solver.h)
  // or ceres (Ceres' Dogleg with linear_solver); the batch smoother always uses Ceres
  WindowSolver solver = WindowSolver::kNative;
  // native solver: stop when the cost changes by less than this fraction (the 50 m drift on
  // the UrbanNav drive moved by 4 mm from 1e-6, with 43 % fewer iterations)
  double function_tolerance = 1e-4;
  LinearSolver linear_solver = LinearSolver::kSparseNormalCholesky;  // solver: ceres
  double start_speed_mps = 0.3;      // Doppler speed that marks the start of motion
  // Heading re-initialisation: after this long driving backwards faster than start_speed_mps,
  // the window is turned half a turn and driven forwards (0 = reversing is allowed)
  double reverse_reinit_s = 2.0;
  double reinit_sigma_pos_m = 0.05;  // position sigma of the window's prior after such a turn
  // Standstill: while the Doppler speed stays below zupt_speed_mps (0 = off), zero-velocity
  // and zero-motion factors with these sigmas hold the vehicle. Satellite-side errors of
  // ~1 mm/s in the double differences otherwise accumulate into the position of a parked
  // vehicle.
  double zupt_speed_mps = 0.05;
  // or while the epoch pair's phases put the antenna's displacement within zupt_phase_m, from
  // at least 5 satellites that pass the prescreen over this epoch interval and the one before
  // (screening.h, PhaseStandstill; 0 = off; zupt_speed_mps 0 turns both off). 0.05 holds a
  // receiver parked in a street canyon, where a single epoch's Doppler speed scatters by more
  // than zupt_speed_mps (docs/field.md, "Standstill from the phases")
  double zupt_phase_m = 0.05;
  // Doppler velocity factors (beyond the paper; 0 = off, as the paper): the epoch's least-squares antenna
  // velocity, under the robust loss. They carry the state through epochs with too few
  // phase-locked satellites. doppler_sigma_mps is the sigma of one zenith range rate at or
  // above spp.cn0_ref_dbhz as the filter weighs it (with doppler_geometry; 0.3: docs/field.md),
  // or of each velocity axis (without).
  double doppler_sigma_mps = 0.3;
  // true: the factor's covariance is doppler_sigma_mps^2 times the velocity solution's cofactor
  // matrix (SppSolution::velocity_cofactor_ecef: geometry, elevation and C/N0), so that an
  // epoch of four satellites in a street canyon weighs less than one of ten in the open;
  // false: doppler_sigma_mps on each axis
  bool doppler_geometry = true;
  double zupt_sigma_mps = 0.002, zupt_sigma_radps = 0.002;
  // Fusion with stereo VO (when RunTdcpOdometry is given VO frames). Loose: the VO motion
  // between consecutive epochs as a RelativePoseFactor, with a translation sigma of
  // vo_sigma_frac of the distance (at least vo_sigma_min_m) and a rotation sigma of
  // vo_sigma_rad. Tight: up to vo_max_landmarks stereo landmarks seen at both epochs as
  // StereoPairFactors with vo_pixel_sigma. Both under the robust loss; the VO motion also
  // gives the new state's initial guess. The defaults were chosen on emulated drives with a
  // VO 2 % long (tdcp_odometry_test): tighter sigmas let the VO's bias pull TDCP when GNSS is
  // good (0.02 / 0.005: 0.35 m before a dropout against 0.02 m for TDCP alone).
  double vo_sigma_frac = 0.1;
  double vo_sigma_min_m = 0.01;
  double vo_sigma_rad = 0.01;
  double vo_pixel_sigma = 1.0;
  int vo_max_landmarks = 40;
  bool batch = false;                // also solve the whole run at the end
  int batch_iterations = 50;
  SppOptions spp;
  // The ranges, each key by name (sensors/common/validation.h).
  void Check(Checker c) const;
  bool IsValid(std::string* why) const;
};

struct TdcpStats {
  long epochs = 0;
  long tdcp_factors = 0;
  long slips_flagged = 0;            // by LLI
  long slips_detected = 0;           // by the Doppler test
  long rejected = 0;                 // by the residual test after the solve
  long prescreen_rejected = 0;       // by the epoch's screening fit
  long half_cycle_skipped = 0;       // half-cycle flag changed between the epochs
  long heading_reinit = 0;           // heading turned by reverse_reinit_s
  long window_solves = 0, solver_iterations = 0;  // chain solver (solver: native)
  long zupt_epochs = 0;              // epochs held by the zero-velocity factor
  long vo_factors = 0;               // VO relative-pose factors (loose fusion)
  long vo_landmark_factors = 0;      // VO landmark factors (tight fusion)
  long vo_gaps = 0;                  // epoch pairs without a VO measurement (VO failed or absent)
  double median_update_us = 0.0, p95_update_us = 0.0;
};

// VO output to fuse: frames timed in GPS seconds since the GPS epoch, and the rig
// (for the tight landmark factors, whose frames need keep_observations).
struct VoFusion {
  const std::vector<VoFrame>* frames = nullptr;
  StereoRig rig;
  bool tight = false;
};

// Runs the filter over every epoch. Throws InputError when no epoch has a
// valid SPP solution to start from. With `vo`, the method is tdcp+vo (loose)
// or tdcp+vo_tight.
Trajectory RunTdcpOdometry(const std::vector<EpochMeasurements>& epochs, const gnss::NavData& nav,
                           const Eigen::Vector3d& r_rv_inv, const TdcpOptions& opt, TdcpStats* stats,
                           const VoFusion* vo = nullptr);

}  // namespace gvo::est
