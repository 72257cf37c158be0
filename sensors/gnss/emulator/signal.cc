#include "sensors/gnss/emulator/signal.h"

#include <algorithm>
#include <cmath>

#include "sensors/gnss/constants.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::gnss::emulator {

double DbToRatio(double db) { return std::pow(10.0, db / 10.0); }

double DllJitterChips(double bn_hz, double spacing_chips, double t_s, double c_n0) {
  const double d = spacing_chips;
  return std::sqrt(bn_hz * d / (2.0 * c_n0) * (1.0 + 2.0 / (t_s * c_n0 * (2.0 - d))));
}

double PllJitterRad(double bn_hz, double t_s, double c_n0) {
  return std::sqrt(bn_hz / c_n0 * (1.0 + 1.0 / (2.0 * t_s * c_n0)));
}

double FllJitterHz(double bn_hz, double t_s, double c_n0, double f) {
  return 1.0 / (2.0 * M_PI * t_s) * std::sqrt(4.0 * f * bn_hz / c_n0 * (1.0 + 1.0 / (t_s * c_n0)));
}

SignalTerms Signal(const EmulatorOptions& opt, double el_rad, bool nlos, double fade_arg_s, SignalState* st,
                   double fading_scale, double loss_db) {
  const double el = el_rad;
  const double fn = opt.noise.Factor();
  // survey: the legacy shape, horizon + (zenith - horizon) sqrt(sin el).
  // Tracking model: linear in sin el, the first-order shape of a patch
  // antenna's gain pattern (a right-hand circularly polarised patch loses
  // about 10 to 15 dB from zenith to the horizon; e.g. the patch pattern
  // of Kaplan and Hegarty, "Understanding GPS/GNSS", 3rd ed., antenna
  // chapter), plus a fading process for shadowing by what the scene does
  // not model (trees, vehicles, diffraction at building edges). A line of
  // sight that the scene blocks is not tracked at all.
  const double cn0_nominal =
      opt.tracking.enabled
          ? opt.cn0_zenith_dbhz - (opt.cn0_zenith_dbhz - opt.cn0_horizon_dbhz) * (1.0 - std::sin(el)) +
                fading_scale * st->fading.Value(fade_arg_s)
          : opt.cn0_horizon_dbhz + (opt.cn0_zenith_dbhz - opt.cn0_horizon_dbhz) * std::sqrt(std::max(0.0, std::sin(el)));
  SignalTerms s;
  s.cn0_dbhz = cn0_nominal - loss_db - (nlos ? opt.nlos.reflection_loss_db : 0.0) + fn * opt.cn0_sigma_db * st->noise.Normal();
  const double cn0_ratio = DbToRatio(s.cn0_dbhz);
  const double T_int = opt.integration_time_s;
  const double sigma_code = kChipCa_m * DllJitterChips(opt.dll_bandwidth_hz, opt.correlator_spacing_chips, T_int, cn0_ratio);
  const double sigma_phase = kLambdaL1_m / (2.0 * M_PI) * PllJitterRad(opt.pll_bandwidth_hz, T_int, cn0_ratio);
  const double sigma_dopp = FllJitterHz(opt.fll_bandwidth_hz, T_int, cn0_ratio);
  s.code_m = fn * sigma_code * st->noise.Normal();
  s.phase_m = fn * sigma_phase * st->noise.Normal();
  s.doppler_hz = fn * sigma_dopp * st->noise.Normal();
  return s;
}

double CabinLossDb(const CabinOptions& c, const Eigen::Matrix3d& C_ev, const Eigen::Vector3d& u_ecef) {
  if (!c.enabled()) return 0.0;
  const Eigen::Vector3d u_v = C_ev.transpose() * u_ecef;  // in the vehicle's frame
  const double el_deg = RadToDeg(std::asin(std::clamp(u_v.z(), -1.0, 1.0)));
  const double az_deg = RadToDeg(std::atan2(u_v.y(), u_v.x()));  // from the forward axis
  const bool windshield = std::fabs(az_deg) <= c.windshield_half_width_deg && el_deg <= c.windshield_top_deg;
  return windshield || el_deg <= c.window_top_deg ? c.glass_loss_db : c.roof_loss_db;
}

bool Trackable(const EmulatorOptions& opt, double cn0_dbhz) {
  return !(opt.noise.Factor() > 0.0 && cn0_dbhz < opt.min_cn0_dbhz);
}

}  // namespace gvo::gnss::emulator
