// The TDCP filter's measurements: each epoch's carrier phases with their satellites' states
// (Prepare), and the time-differenced phase of a satellite between two epochs, the observable
// that the screening, the factors and the diagnostics share.
//
// The observable of satellite k between epochs a and b (FormObservable):
//   sd_k = lambda (L_kb - L_ka) + c (dts_kb - dts_ka) - (T_kb - T_ka) [+ (I_kb - I_ka)],
// the phase change with the satellite clocks' change added and the troposphere's (and the
// ionosphere's phase advance) removed, in metres, in that order of operations. Its geometry,
// the range change |s_kb - r_b| - |s_ka - r_a| with the satellites at their transmit times
// rotated into the ECEF frame of reception, is left to the caller, who knows the receiver
// positions: GeometryFreeResidual subtracts it at given positions. With the receiver at its
// true positions, what remains is the receiver clock change plus the errors; the difference
// between two satellites of a system (BetweenSatellites) cancels the clock.
//
// The reference-satellite rule (ReferenceOf), the one rule of the double differences: per
// system, the satellite with the highest elevation at epoch b, the first in b's order among
// equals.
//
// Pitfalls: an observable keeps pointers to the two epochs' PhaseSat (for the Doppler test),
// so the EpochData must outlive it. One ephemeris (a's) serves both epochs, so that a change
// of ephemeris set does not enter the difference.
#pragma once

#include <map>
#include <vector>

#include <Eigen/Core>

#include "estimator/gnss/observables.h"
#include "estimator/gnss/spp.h"
#include "sensors/gnss/ephemeris.h"
#include "sensors/gnss/gps_time.h"
#include "sensors/gnss/wgs84.h"

namespace gvo::est::tdcp {

// One satellite's carrier phase at an epoch, with its ephemeris and transmit-time state.
struct PhaseSat {
  gnss::SatId sat;
  double phase_cyc = 0.0, doppler_hz = gnss::kNaN, lambda_m = 0.0, cn0_dbhz = gnss::kNaN;
  bool lli = false, half_cycle = false;
  const gnss::KeplerEphemeris* eph = nullptr;
  gnss::GpsTime t_tx;
  gnss::SatState at_tx;  // eph at t_tx, not rotated (the SPP's when it has one)
};

// The phase of measurement s with ephemeris eph, transmitted at t_tx, where eph gives at_tx.
PhaseSat MakePhaseSat(const SatMeasurement& s, const gnss::KeplerEphemeris* eph, const gnss::GpsTime& t_tx,
                      const gnss::SatState& at_tx);

// The phases of one epoch, in the receiver's order.
struct EpochData {
  gnss::GpsTime t_rx;
  std::vector<PhaseSat> sats;
  const PhaseSat* Find(const gnss::SatId& id) const;
};

// The epoch's satellites with a phase and an ephemeris. spp: the epoch's single-point
// solution; when it lists the satellites (one per satellite of m with an ephemeris, in m's
// order), their ephemerides and transmit times are taken from it instead of being looked up
// and computed again.
EpochData Prepare(const EpochMeasurements& m, const gnss::NavData& nav, const SppSolution& spp);

// A satellite of an epoch at its transmit time, from ephemeris eph, in the ECEF frame of
// reception, and its clock: the epoch's own state when it came from the same ephemeris.
// Without light_time: at the receiver's time tag t_rx, in the ECEF frame of that instant.
Eigen::Vector3d SatAtReception(const gnss::KeplerEphemeris& eph, const PhaseSat& p, const gnss::GpsTime& t_rx,
                               const Eigen::Vector3d& r_rx, bool light_time, double* clock_s);

// The phase model's switches (TdcpOptions' of the same names) and the elevation mask.
struct PhaseModel {
  bool light_time = true;             // satellites at their transmit time, Earth rotation
  bool satellite_clock_drift = true;  // the satellite clocks' change on the difference
  bool troposphere = true;            // UNB3m + Niell
  bool ionosphere = true;             // Klobuchar (with the navigation data's GPS coefficients)
  double elevation_mask_rad = 0.0;    // at both epochs
};

// The time-differenced phase of one satellite between epochs a and b (see the top).
struct Observable {
  gnss::SatId sat;
  const PhaseSat* a = nullptr;       // the satellite's phase at a and at b
  const PhaseSat* b = nullptr;
  Eigen::Vector3d s_a, s_b;          // the satellite at its transmit times, ECEF of reception
  double el_a_rad = 0.0, el_b_rad = 0.0;  // seen from r_a and r_b
  double sd_m = 0.0;                 // lambda dL + c d(dts) - d(tropo) [+ d(iono)]
  double sigma_m = 0.0;              // its sigma (PhaseSigma; set by the caller)
};

// Forms observables between two epochs with the receiver near r_a and r_b (ECEF; they set the
// lines of sight, the elevations and the atmosphere).
class ObservableBuilder {
 public:
  ObservableBuilder(const gnss::GpsTime& t_a, const gnss::GpsTime& t_b, const Eigen::Vector3d& r_a,
                    const Eigen::Vector3d& r_b, const PhaseModel& model, const gnss::KlobucharParams& iono);
  // False when a's ephemeris is more than 4 h from b's time or the satellite is below the
  // mask at either epoch; *out.sigma_m is left 0.
  bool Form(const PhaseSat& pa, const PhaseSat& pb, Observable* out) const;

 private:
  gnss::GpsTime t_a_, t_b_;
  Eigen::Vector3d r_a_, r_b_;
  PhaseModel model_;
  const gnss::KlobucharParams& iono_;
  gnss::Geodetic geo_b_;
  double doy_;
};

// sd_m minus the range change with the receiver at r_a and r_b: the receiver clock change
// (m) and the errors.
double GeometryFreeResidual(const Observable& o, const Eigen::Vector3d& r_a, const Eigen::Vector3d& r_b);

// The reference of a list of one system's observables: the index of the highest elevation
// at b, the first of equals. The list must not be empty.
size_t ReferenceOf(const std::vector<const Observable*>& list);

// The observables of each system, in their order, and the reference of each.
struct SystemGroup {
  std::vector<const Observable*> list;
  size_t reference = 0;
};
std::map<gnss::System, SystemGroup> GroupBySystem(const std::vector<Observable>& obs);

// The between-satellite (double) difference of k against the reference r: the measured value
// of TdcpFactor, and its sigma (the root sum of squares: the correlation through r ignored).
double BetweenSatellites(const Observable& k, const Observable& r);
double BetweenSatellitesSigma(const Observable& k, const Observable& r);

// The sigma of one satellite's time-differenced phase (m): tdcp_sigma_m / sqrt(2) at or above
// cn0_ref_dbhz (so that a double difference of two such satellites has tdcp_sigma_m), growing
// as 10^(-C/N0 / 20) below it: the SIGMA-epsilon form, variance proportional to 10^(-C/N0 / 10)
// (Hartinger and Brunner, "Variances of GPS phase observations: the SIGMA-epsilon model", GPS
// Solutions 2(4), 1999). cn0_dbhz: the weaker of the two epochs' (NaN: no weighting); with
// elevation weighting, also times sqrt((1 + 1/sin^2 el) / 2) at the lower of el_a, el_b.
struct PhaseWeighting {
  double tdcp_sigma_m = 0.03;
  double cn0_ref_dbhz = 40.0;  // 0 = off
  bool elevation_weighting = false;
};
double PhaseSigma(const PhaseWeighting& w, const Observable& o);

}  // namespace gvo::est::tdcp
