// RunTdcpOdometry and the options' check; the filter itself is estimator/tdcp/ (filter.h:
// the policy; measurements.h, screening.h, window.h: its modules).
#include "estimator/tdcp_odometry.h"

#include <string>

#include "estimator/tdcp/filter.h"
#include "sensors/common/error.h"

namespace gvo::est {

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

Trajectory RunTdcpOdometry(const std::vector<EpochMeasurements>& epochs, const gnss::NavData& nav,
                           const Eigen::Vector3d& r_rv_inv, const TdcpOptions& opt, TdcpStats* stats, const VoFusion* vo) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError(why);
  tdcp::Filter f(nav, r_rv_inv, opt, vo);
  return f.Run(epochs, stats);
}

}  // namespace gvo::est
