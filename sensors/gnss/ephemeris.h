// Broadcast ephemeris: Keplerian elements to satellite position, velocity and
// clock, per IS-GPS-200N 20.3.3.4.3 (Table 20-IV) and 20.3.3.3.3 (clock),
// and the Galileo OS SIS ICD 5.1.1 (same algorithm, its own mu).
//
// Position and velocity are in the ECEF frame at the time of evaluation t
// (the satellite's transmit time). A receiver that uses the position at
// reception time must still rotate it by the Earth rotation during the signal
// transit (see SatelliteRangeModel in range_model.h).
// The clock offset includes the relativistic term and, for single-frequency
// L1/E1 users, the group delay (TGD for GPS, BGD E1/E5b for Galileo).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/observation.h"

namespace gvo::gnss {

struct KeplerEphemeris {
  SatId sat;
  GpsTime toc;  // clock reference time
  double af0_s = 0.0, af1_sps = 0.0, af2_sps2 = 0.0;
  GpsTime toe;  // ephemeris reference time
  double sqrt_a = 0.0;       // sqrt(m)
  double e = 0.0;            // eccentricity
  double i0_rad = 0.0;
  double omega0_rad = 0.0;   // longitude of ascending node at the weekly epoch
  double omega_rad = 0.0;    // argument of perigee
  double m0_rad = 0.0;
  double delta_n_radps = 0.0;
  double omega_dot_radps = 0.0;
  double idot_radps = 0.0;
  double cuc_rad = 0.0, cus_rad = 0.0;
  double crc_m = 0.0, crs_m = 0.0;
  double cic_rad = 0.0, cis_rad = 0.0;
  double tgd_s = 0.0;        // GPS TGD, or Galileo BGD E1/E5b
  double bgd_e5a_s = 0.0;    // Galileo BGD E1/E5a
  int iode = 0, iodc = 0;
  int health = 0;
  double accuracy_m = 2.0;   // URA (GPS) or SISA (Galileo)
  double fit_interval_h = 4.0;
  double transmit_tow_s = 0.0;  // transmission time of message, seconds of week
  int codes_on_l2 = 1;
  int l2p_flag = 0;
  double data_sources = 517;    // Galileo: I/NAV E1-B, E5b (bits 0 and 9)
};

struct SatState {
  Eigen::Vector3d r_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ecef_mps = Eigen::Vector3d::Zero();
  double clock_s = 0.0;       // satellite clock offset for L1/E1 single-frequency users
  double clock_drift_sps = 0.0;
};

// Gravitational constant used for this satellite's system.
double GravitationalConstant(System sys);
// Evaluates the ephemeris at GPS time t (no validity check).
SatState EvaluateEphemeris(const KeplerEphemeris& eph, const GpsTime& t);
// EvaluateEphemeris(eph, t).clock_s alone (the same arithmetic, without the orbit): what the
// transmit time from a pseudorange needs.
double SatelliteClockOffset(const KeplerEphemeris& eph, const GpsTime& t);
// Solves Kepler's equation M = E - e sin E (Newton, |dE| < 1e-15).
double SolveKepler(double mean_anomaly_rad, double e);

// A continuous orbit and clock through one satellite's broadcast sets (the
// emulator's true orbit with a navigation file, OrbitTruth::kBlend). Between
// consecutive toes t_a < t_b it is w S_a(t) + (1 - w) S_b(t) with the C1
// weight w = 1 - (3 s^2 - 2 s^3), s = (t - t_a) / (t_b - t_a), whose rate
// enters the velocity and the clock drift: position, velocity and clock are
// continuous and equal to each set at its own toe, and a receiver that uses
// the nearest set (NavData::Find) sees a smooth broadcast error that grows to
// half the set-to-set difference between toes. Before the first toe, after
// the last and across a gap longer than 2 max_age_s (where one of the two
// sets would be used beyond its validity) it is the nearest set alone.
// `sets`: one satellite's sets, sorted by toe and spaced (SetsByToe).
SatState BlendedBroadcastState(const std::vector<const KeplerEphemeris*>& sets, const GpsTime& t, double max_age_s);
// Sorts one satellite's sets by toe and keeps a set only if its toe is at
// least min_spacing_s after the last one kept: real files repeat a toe, carry
// sets 16 s apart after an upload, or (Galileo) a set every 10 minutes, and a
// blend over seconds would give the true orbit a spurious velocity (1 m
// between two sets over 16 s is 6 cm/s). The receiver still uses every set.
std::vector<const KeplerEphemeris*> SetsByToe(std::vector<const KeplerEphemeris*> sets, double min_spacing_s = 3600.0);

struct KlobucharParams {
  std::array<double, 4> alpha{};  // s, s/semicircle, s/semicircle^2, s/semicircle^3
  std::array<double, 4> beta{};   // s, s/semicircle, ...
  bool valid = false;
};

// A broadcast navigation data set: ephemerides of every system plus the
// ionosphere coefficients of the navigation header.
struct NavData {
  std::vector<KeplerEphemeris> ephemerides;
  KlobucharParams gps_iono;
  int leap_seconds = -1;  // -1 when the file does not say

  // The healthy ephemeris of sat whose toe is nearest to t and within the
  // system's validity (GPS 2 h, Galileo 3 h); std::nullopt if none.
  std::optional<KeplerEphemeris> Select(const SatId& sat, const GpsTime& t) const;
  // Pointer form of Select (valid while the NavData lives).
  const KeplerEphemeris* Find(const SatId& sat, const GpsTime& t) const;
  // Indexes the ephemerides by satellite, so that Find looks at that satellite's only
  // (the same result as the full scan). Call it again after changing `ephemerides`: an
  // index made for another list (another size or buffer, as after a copy) is ignored and
  // Find scans the whole list.
  void BuildIndex();

 private:
  std::vector<uint32_t> by_sat_;              // positions in ephemerides, by satellite then position
  const KeplerEphemeris* indexed_data_ = nullptr;
  size_t indexed_size_ = 0;
};

}  // namespace gvo::gnss
