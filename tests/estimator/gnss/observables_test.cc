// SelectL1: which system and signal the estimators see, and which epochs and
// satellites are left out. Every ObsData here is written by hand.
#include "estimator/gnss/observables.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "sensors/gnss/constants.h"

namespace gvo::est {
namespace {

using gnss::System;

// A plausible pseudorange (m): 21 000 km plus a PRN-dependent part.
double Range(int prn) { return 2.1e7 + 1.0e5 * prn; }

gnss::SignalObs Signal(const std::string& code, double pseudorange_m, int lli = 0) {
  gnss::SignalObs s;
  s.code = code;
  s.pseudorange_m = pseudorange_m;
  s.phase_cyc = pseudorange_m / gnss::kLambdaL1_m;
  s.doppler_hz = -1234.5;
  s.cn0_dbhz = 45.0;
  s.phase_lli = lli;
  return s;
}

gnss::SatObs Sat(System sys, int prn, std::vector<gnss::SignalObs> signals) {
  gnss::SatObs s;
  s.sat = {sys, prn};
  s.signals = std::move(signals);
  return s;
}

gnss::ObsEpoch Epoch(double tow_s, int flag, std::vector<gnss::SatObs> sats) {
  gnss::ObsEpoch e;
  e.t = gnss::GpsTime(2135, tow_s);
  e.flag = flag;
  e.sats = std::move(sats);
  return e;
}

const SatMeasurement* FindSat(const EpochMeasurements& m, System sys, int prn) {
  for (const auto& s : m.sats)
    if (s.sat.sys == sys && s.sat.prn == prn) return &s;
  return nullptr;
}

TEST(SystemsOptions, AtLeastOneSystem) {
  std::string why;
  EXPECT_TRUE(SystemsOptions{}.IsValid(&why));
  SystemsOptions none;
  none.gps = none.galileo = none.beidou = false;
  EXPECT_FALSE(none.IsValid(&why));
  EXPECT_NE(why.find("gps"), std::string::npos) << why;
}

TEST(SelectL1, KeepsGpsGalileoAndBeidouOnlyAndCopiesTheValues) {
  gnss::ObsData obs;
  obs.epochs.push_back(Epoch(100.0, 0,
                             {Sat(System::kGps, 5, {Signal("1C", Range(5))}),
                              Sat(System::kGalileo, 11, {Signal("1C", Range(11))}),
                              Sat(System::kGlonass, 3, {Signal("1C", Range(3))}),
                              Sat(System::kBeidou, 7, {Signal("2I", Range(7))}),
                              Sat(System::kQzss, 193, {Signal("1C", Range(1))}),
                              Sat(System::kSbas, 120, {Signal("1C", Range(2))})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].t_rx, obs.epochs[0].t);
  ASSERT_EQ(out[0].sats.size(), 3u);
  const SatMeasurement* g = FindSat(out[0], System::kGps, 5);
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->code, "1C");
  EXPECT_EQ(g->pseudorange_m, Range(5));
  EXPECT_EQ(g->phase_cyc, Range(5) / gnss::kLambdaL1_m);
  EXPECT_EQ(g->doppler_hz, -1234.5);
  EXPECT_EQ(g->cn0_dbhz, 45.0);
  EXPECT_FALSE(g->lli);
  ASSERT_NE(FindSat(out[0], System::kGalileo, 11), nullptr);
  // BeiDou B1I at 1561.098 MHz (BDS-SIS-ICD-B1I-3.0)
  const SatMeasurement* c = FindSat(out[0], System::kBeidou, 7);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->code, "2I");
  EXPECT_NEAR(c->wavelength_m, 299792458.0 / 1561.098e6, 1e-15);
  SystemsOptions no_bds;
  no_bds.beidou = false;
  EXPECT_EQ(SelectL1(obs, no_bds)[0].sats.size(), 2u);
}

TEST(SelectL1, SystemsOptionsSwitchConstellationsOff) {
  gnss::ObsData obs;
  obs.epochs.push_back(Epoch(100.0, 0,
                             {Sat(System::kGps, 5, {Signal("1C", Range(5))}),
                              Sat(System::kGps, 6, {Signal("1C", Range(6))}),
                              Sat(System::kGalileo, 11, {Signal("1C", Range(11))})}));
  SystemsOptions gps_only;
  gps_only.galileo = false;
  auto out = SelectL1(obs, gps_only);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].sats.size(), 2u);
  for (const auto& s : out[0].sats) EXPECT_EQ(s.sat.sys, System::kGps);
  SystemsOptions gal_only;
  gal_only.gps = false;
  out = SelectL1(obs, gal_only);
  ASSERT_EQ(out[0].sats.size(), 1u);
  EXPECT_EQ(out[0].sats[0].sat.sys, System::kGalileo);
}

TEST(SelectL1, GpsUsesOnlyCaCodeOnL1) {
  gnss::ObsData obs;
  // L1 P(Y) "1W", L2C "2L" and L5 "5Q" alone are not L1 C/A: the satellite is dropped
  obs.epochs.push_back(Epoch(100.0, 0,
                             {Sat(System::kGps, 1, {Signal("1W", Range(1)), Signal("2L", Range(1) + 3)}),
                              Sat(System::kGps, 2, {Signal("5Q", Range(2)), Signal("1C", Range(2) + 7),
                                                    Signal("1W", Range(2) + 9)})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out[0].sats.size(), 1u);
  EXPECT_EQ(out[0].sats[0].sat.prn, 2);
  EXPECT_EQ(out[0].sats[0].code, "1C");
  EXPECT_EQ(out[0].sats[0].pseudorange_m, Range(2) + 7);
}

TEST(SelectL1, GalileoPrefers1CThen1XThen1B) {
  gnss::ObsData obs;
  obs.epochs.push_back(Epoch(
      100.0, 0,
      {// all three: 1C wins, whatever the order in the file
       Sat(System::kGalileo, 1, {Signal("1B", Range(1) + 1), Signal("1X", Range(1) + 2), Signal("1C", Range(1) + 3)}),
       // 1X before 1B
       Sat(System::kGalileo, 2, {Signal("1B", Range(2) + 1), Signal("1X", Range(2) + 2)}),
       // 1B alone
       Sat(System::kGalileo, 3, {Signal("1B", Range(3) + 1)}),
       // E5a "5Q" and E1 "1A" (PRS) are not used
       Sat(System::kGalileo, 4, {Signal("5Q", Range(4)), Signal("1A", Range(4))})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out[0].sats.size(), 3u);
  const SatMeasurement* e1 = FindSat(out[0], System::kGalileo, 1);
  const SatMeasurement* e2 = FindSat(out[0], System::kGalileo, 2);
  const SatMeasurement* e3 = FindSat(out[0], System::kGalileo, 3);
  ASSERT_TRUE(e1 && e2 && e3);
  EXPECT_EQ(e1->code, "1C");
  EXPECT_EQ(e1->pseudorange_m, Range(1) + 3);
  EXPECT_EQ(e2->code, "1X");
  EXPECT_EQ(e2->pseudorange_m, Range(2) + 2);
  EXPECT_EQ(e3->code, "1B");
  EXPECT_EQ(e3->pseudorange_m, Range(3) + 1);
  EXPECT_EQ(FindSat(out[0], System::kGalileo, 4), nullptr);
}

TEST(SelectL1, PreferredSignalWithoutPseudorangeFallsBackToTheNext) {
  // a file listing both C1C and C1X: a satellite tracked on 1X only may still
  // carry a 1C entry with C/N0 but no code
  gnss::ObsData obs;
  gnss::SignalObs c_no_code = Signal("1C", gnss::kNaN);
  obs.epochs.push_back(
      Epoch(100.0, 0, {Sat(System::kGalileo, 7, {c_no_code, Signal("1X", Range(7))})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out[0].sats.size(), 1u);
  EXPECT_EQ(out[0].sats[0].code, "1X");
  EXPECT_EQ(out[0].sats[0].pseudorange_m, Range(7));
}

TEST(SelectL1, EventEpochsAreSkippedAndPowerFailureEpochsKept) {
  // RINEX 3.03 table A13: 0 OK, 1 power failure since the previous epoch,
  // 2 antenna moving, 3 new site, 4 header information, 5 external event,
  // 6 cycle-slip records
  gnss::ObsData obs;
  for (int flag = 0; flag <= 6; ++flag)
    obs.epochs.push_back(Epoch(100.0 + flag, flag, {Sat(System::kGps, 5, {Signal("1C", Range(5))})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].t_rx, gnss::GpsTime(2135, 100.0));
  EXPECT_EQ(out[1].t_rx, gnss::GpsTime(2135, 101.0));
}

TEST(SelectL1, EpochsWithoutUsableSatellitesAreStillReturned) {
  // one EpochMeasurements per observation epoch (flag 0 or 1), even if empty
  gnss::ObsData obs;
  obs.epochs.push_back(Epoch(100.0, 0, {}));
  obs.epochs.push_back(Epoch(101.0, 0, {Sat(System::kGlonass, 1, {Signal("1C", Range(1))})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].sats.empty());
  EXPECT_TRUE(out[1].sats.empty());
}

TEST(SelectL1, SatellitesWithoutPseudorangeAreDropped) {
  gnss::ObsData obs;
  gnss::SignalObs phase_only = Signal("1C", gnss::kNaN);
  gnss::SignalObs inf_code = Signal("1C", std::numeric_limits<double>::infinity());
  obs.epochs.push_back(Epoch(100.0, 0,
                             {Sat(System::kGps, 5, {phase_only}), Sat(System::kGps, 6, {inf_code}),
                              Sat(System::kGps, 7, {Signal("1C", Range(7))}), Sat(System::kGps, 8, {})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out[0].sats.size(), 1u);
  EXPECT_EQ(out[0].sats[0].sat.prn, 7);
}

TEST(SelectL1, ImplausiblePseudorangesAreDropped) {
  // GPS ranges are about 20 000 to 26 000 km and Galileo 23 000 to 29 000 km,
  // plus up to 300 km of receiver clock (1 ms): 15 000 to 45 000 km is kept
  gnss::ObsData obs;
  obs.epochs.push_back(Epoch(100.0, 0,
                             {Sat(System::kGps, 1, {Signal("1C", 0.0)}), Sat(System::kGps, 2, {Signal("1C", -2.2e7)}),
                              Sat(System::kGps, 3, {Signal("1C", 1.4e7)}), Sat(System::kGps, 4, {Signal("1C", 4.6e7)}),
                              Sat(System::kGps, 5, {Signal("1C", 1.51e7)}), Sat(System::kGps, 6, {Signal("1C", 4.49e7)}),
                              Sat(System::kGalileo, 7, {Signal("1C", 2.9e7)})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out[0].sats.size(), 3u);
  EXPECT_NE(FindSat(out[0], System::kGps, 5), nullptr);
  EXPECT_NE(FindSat(out[0], System::kGps, 6), nullptr);
  EXPECT_NE(FindSat(out[0], System::kGalileo, 7), nullptr);
}

TEST(SelectL1, LossOfLockIsBitZeroOfThePhaseLli) {
  // RINEX 3.03 5.7: bit 0 lost lock (slip possible), bit 1 half-cycle
  // ambiguity, bit 2 Galileo BOC tracking; only bit 0 means a possible slip
  gnss::ObsData obs;
  obs.epochs.push_back(Epoch(100.0, 0,
                             {Sat(System::kGps, 1, {Signal("1C", Range(1), 0)}),
                              Sat(System::kGps, 2, {Signal("1C", Range(2), gnss::kLliSlip)}),
                              Sat(System::kGps, 3, {Signal("1C", Range(3), gnss::kLliHalfCycle)}),
                              Sat(System::kGps, 4, {Signal("1C", Range(4), gnss::kLliSlip | gnss::kLliHalfCycle)}),
                              Sat(System::kGalileo, 5, {Signal("1C", Range(5), gnss::kLliBoc)}),
                              Sat(System::kGalileo, 6, {Signal("1C", Range(6), gnss::kLliBoc | gnss::kLliSlip)})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out[0].sats.size(), 6u);
  EXPECT_FALSE(FindSat(out[0], System::kGps, 1)->lli);
  EXPECT_TRUE(FindSat(out[0], System::kGps, 2)->lli);
  EXPECT_FALSE(FindSat(out[0], System::kGps, 3)->lli);
  EXPECT_TRUE(FindSat(out[0], System::kGps, 4)->lli);
  EXPECT_FALSE(FindSat(out[0], System::kGalileo, 5)->lli);
  EXPECT_TRUE(FindSat(out[0], System::kGalileo, 6)->lli);
}

TEST(SelectL1, WavelengthIsL1ForBothSystems) {
  // GPS L1 and Galileo E1 share 1575.42 MHz (IS-GPS-200, Galileo OS SIS ICD):
  // lambda = 299792458 / 1575.42e6 = 0.190293672798 m
  gnss::ObsData obs;
  obs.epochs.push_back(Epoch(100.0, 0,
                             {Sat(System::kGps, 1, {Signal("1C", Range(1))}),
                              Sat(System::kGalileo, 2, {Signal("1X", Range(2))})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out[0].sats.size(), 2u);
  for (const auto& s : out[0].sats) EXPECT_NEAR(s.wavelength_m, 0.190293672798, 1e-12) << s.sat.ToString();
}

TEST(SelectL1, KeepsEpochOrderAndTimeTags) {
  gnss::ObsData obs;
  for (int k = 0; k < 5; ++k)
    obs.epochs.push_back(Epoch(200.0 + 0.5 * k, 0, {Sat(System::kGps, 9, {Signal("1C", Range(9) + k)})}));
  const auto out = SelectL1(obs, SystemsOptions{});
  ASSERT_EQ(out.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(out[k].t_rx, obs.epochs[k].t);
    EXPECT_EQ(out[k].sats[0].pseudorange_m, Range(9) + k);
  }
}

}  // namespace
}  // namespace gvo::est
