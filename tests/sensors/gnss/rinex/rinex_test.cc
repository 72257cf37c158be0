// Tests of the RINEX readers and writers: hand-written snippets of RINEX
// 2.11, 3.03 and 3.04, round trips through the writers, error messages, the
// real recorded files (when present) and RTKLIB reading what we write.
#include "sensors/gnss/rinex/rinex.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tests/testing/scratch.h"

namespace gvo::gnss {
namespace {

// ---------------------------------------------------------------------------
// hand-written files (columns as in the RINEX 2.11 / 3.03 specifications)

const char* const kRinex303 = R"(     3.03           OBSERVATION DATA    M: Mixed            RINEX VERSION / TYPE
handmade            tester              20240624 120000 UTC PGM / RUN BY / DATE
a comment line                                              COMMENT
NAGOYA TEST                                                 MARKER NAME
3604480             SEPT MOSAIC-X5      4.14.4              REC # / TYPE / VERS
12345               TRM59800.00     NONE                    ANT # / TYPE
 -3817680.9841  3562840.0688  3650158.4543                  APPROX POSITION XYZ
G   14 C1C L1C D1C S1C C2W L2W D2W S2W C2L L2L D2L S2L C5Q  SYS / # / OBS TYPES
       L5Q                                                  SYS / # / OBS TYPES
E    5 X1  C1C L1C D1C S1C                                  SYS / # / OBS TYPES
     1.000                                                  INTERVAL
  2024     6    24     8    20    0.0000000     GPS         TIME OF FIRST OBS
                                                            END OF HEADER
> 2024 06 24 08 20  0.0000000  0  3
G05  20590792.555 7 108205345.409 7      -105.331          46.938    20590787.352 8  84315832.84518                        49.531
G07  26127502.600 4              1      -2796.587          29.875
E11        12.000    24654283.565 6 129559148.87626      2159.371          41.656
> 2024 06 24 08 20  0.5000000  4  2
event: new site occupation                                  COMMENT
MARKER MOVED                                                MARKER NAME
> 2024 06 24 08 20  1.0000000  0  1
G05  20590792.001   108205345.001        -105.001          46.001    20590787.002    84315832.002         -82.002          49.002    20590787.003    84315830.003         -82.003          45.003    20590787.005    80805830.0055 
> 2024 06 24 08 20  2.0000000  1  1
E11                  24654283.111
)";

const char* const kRinex211 = R"(     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE
handmade            tester              20190428 120000UTC  PGM / RUN BY / DATE
HKSC                                                        MARKER NAME
                    LEICA GR50          4.30                REC # / TYPE / VERS
                    LEIAR25.R4      LEIT                    ANT # / TYPE
 -2414266.9197  5386768.9868  2407460.0314                  APPROX POSITION XYZ
    10    C1    L1    D1    S1    P1    P2    L2    D2    S2# / TYPES OF OBSERV
          C5                                                # / TYPES OF OBSERV
    30.000                                                  INTERVAL
  2019     4    28    12     0    0.0000000     GPS         TIME OF FIRST OBS
                                                            END OF HEADER
 19  4 28 12  0  0.0000000  0 13G01G02G03G05G06G07G09G12G13G15G17R19
                                 24
  20000001.125   105100000.25016     -1234.500          45.250    20000000.500
  20000003.750    81896103.500 5      -961.900          39.000    21000000.000
  21000001.000                1

  21000002.000                1

  21000003.000                1

  21000004.000                1

  21000005.000                1

  21000006.000                1

  21000007.000                1

  21000008.000                1

  21000009.000                1

  21000010.000                1

  19000000.000   101600000.000

  24000000.024

                            4  1
an event comment                                            COMMENT
 19  4 28 12  0 30.0000000  0  2G01E11
  20000011.125   105100052.750 7

  22222222.222
                                                                  22222211.500  
)";

const char* const kNav304 = R"(     3.04           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE
handmade            tester              20240624 104231 UTC PGM / RUN BY / DATE
GPSA   1.8626E-08  2.2352E-08 -1.1921E-07 -5.9605E-08       IONOSPHERIC CORR
GPSB   1.2902E+05  1.6384E+05 -1.9661E+05 -2.6214E+05       IONOSPHERIC CORR
GAL    1.6175E+02  6.6016E-01  1.9379E-02  0.0000E+00       IONOSPHERIC CORR
GPUT -9.3132257462E-10-7.993605777E-15 319488 2320          TIME SYSTEM CORR
    18                                                      LEAP SECONDS
                                                            END OF HEADER
G06 2024 06 24 08 00 00 2.008653245866E-04-2.171418600483E-11 0.000000000000E+00
     1.900000000000E+01 1.018125000000E+02 3.929449391625E-09-1.661095616717E+00
     5.310401320457E-06 2.935697324574E-03 2.404674887657E-06 5.153643602371E+03
     1.152000000000E+05-5.029141902924E-08 1.536018328483E+00-1.117587089539E-08
     9.894631385856E-01 3.493125000000E+02-6.956208031472E-01-8.083908155794E-09
     1.885792836555E-10 1.000000000000E+00 2.320000000000E+03 0.000000000000E+00
     2.000000000000E+00 0.000000000000E+00 3.725290298462E-09 1.900000000000E+01
     1.128360000000E+05 4.000000000000E+00
R01 2024 06 24 08 15 00 1.000000000000E-05 0.000000000000E+00 1.152000000000E+05
     1.000000000000E+04-1.000000000000E+00 0.000000000000E+00 0.000000000000E+00
     2.000000000000E+04 2.000000000000E+00 0.000000000000E+00 1.000000000000E+00
    -5.000000000000E+03 3.000000000000E+00 0.000000000000E+00 0.000000000000E+00
E04 2024 06 24 08 10 00-5.000000000000E-04-2.171418600483E-11 0.000000000000E+00
     7.700000000000E+01 1.018125000000E+02 3.929449391625E-09-1.661095616717E+00
     5.310401320457E-06 2.935697324574E-03 2.404674887657E-06 5.440612319946E+03
     1.158000000000E+05-5.029141902924E-08 1.536018328483E+00-1.117587089539E-08
     9.894631385856E-01 3.493125000000E+02-6.956208031472E-01-8.083908155794E-09
     1.885792836555E-10 5.170000000000E+02 2.320000000000E+03 0.000000000000E+00
     3.120000000000E+00 0.000000000000E+00-1.862645149231E-09-2.095475792885E-09
     1.160000000000E+05 0.000000000000E+00
C01 2024 06 24 08 00 00 2.008653245866E-04-2.171418600483E-11 0.000000000000E+00
     1.900000000000E+01 1.018125000000E+02 3.929449391625E-09-1.661095616717E+00
     5.310401320457E-06 2.935697324574E-03 2.404674887657E-06 5.153643602371E+03
     1.152000000000E+05-5.029141902924E-08 1.536018328483E+00-1.117587089539E-08
     9.894631385856E-01 3.493125000000E+02-6.956208031472E-01-8.083908155794E-09
     1.885792836555E-10 1.000000000000E+00 9.640000000000E+02 0.000000000000E+00
     2.000000000000E+00 0.000000000000E+00 3.725290298462E-09 1.900000000000E+01
     1.128360000000E+05 4.000000000000E+00
J02 2024 06 24 08 00 00 2.008653245866E-04-2.171418600483E-11 0.000000000000E+00
     1.900000000000E+01 1.018125000000E+02 3.929449391625E-09-1.661095616717E+00
     5.310401320457E-06 2.935697324574E-03 2.404674887657E-06 5.153643602371E+03
     1.152000000000E+05-5.029141902924E-08 1.536018328483E+00-1.117587089539E-08
     9.894631385856E-01 3.493125000000E+02-6.956208031472E-01-8.083908155794E-09
     1.885792836555E-10 1.000000000000E+00 2.320000000000E+03 0.000000000000E+00
     2.000000000000E+00 0.000000000000E+00 3.725290298462E-09 1.900000000000E+01
     1.128360000000E+05 4.000000000000E+00
S20 2024 06 24 08 19 12 1.000000000000E-05 0.000000000000E+00 1.152000000000E+05
     1.000000000000E+04-1.000000000000E+00 0.000000000000E+00 0.000000000000E+00
     2.000000000000E+04 2.000000000000E+00 0.000000000000E+00 1.000000000000E+00
    -5.000000000000E+03 3.000000000000E+00 0.000000000000E+00 0.000000000000E+00
G30 2024 06 24 10 00 00-1.234567890123E-04-5.678901234567E-12 0.000000000000E+00
     1.900000000000E+01 1.018125000000E+02 3.929449391625E-09-1.661095616717E+00
     5.310401320457E-06 2.935697324574E-03 2.404674887657E-06 5.153643602371E+03
     1.152000000000E+05-5.029141902924E-08 1.536018328483E+00-1.117587089539E-08
     9.894631385856E-01 3.493125000000E+02-6.956208031472E-01-8.083908155794E-09
     1.885792836555E-10 1.000000000000E+00 2.320000000000E+03 0.000000000000E+00
     2.000000000000E+00 0.000000000000E+00 3.725290298462E-09 1.900000000000E+01
     1.128360000000E+05
)";

const char* const kNav211 = R"(     2.11           N: GPS NAV DATA                         RINEX VERSION / TYPE
handmade            tester              28-APR-19 12:00     PGM / RUN BY / DATE
    0.9313D-08  0.1490D-07 -0.5960D-07 -0.1192D-06          ION ALPHA
    0.8806D+05  0.4915D+05 -0.1311D+06 -0.3277D+06          ION BETA
    0.931322574615D-09 0.888178419700D-14   233472     2051 DELTA-UTC: A0,A1,T,W
    18                                                      LEAP SECONDS
                                                            END OF HEADER
 1 19  4 27 12  0  0.0-3.328546881676D-06-8.526512829121D-12 0.000000000000D+00
    1.100000000000D+02-4.709375000000D+01 4.164458999867D-09 2.214944693794D+00
   -2.458691596985D-06 8.707020082511D-03 4.800036549568D-06 5.153657373428D+03
    5.616000000000D+05-9.685754776001D-08-2.355786246810D+00-8.568167686462D-08
    9.752761803733D-01 2.955312500000D+02 6.931059621197D-01-8.031048714940D-09
    1.025042689617D-10 1.000000000000D+00 2.050000000000D+03 0.000000000000D+00
    2.000000000000D+00 0.000000000000D+00 5.587935447693D-09 1.100000000000D+02
    5.543400000000D+05 4.000000000000D+00
 2 19  4 28  0  0  0.0 -.332854688168D-05-8.526512829121D-12 0.000000000000D+00
    1.100000000000D+02-4.709375000000D+01 4.164458999867D-09 2.214944693794D+00
   -2.458691596985D-06 8.707020082511D-03 4.800036549568D-06 5.153657373428D+03
    0.000000000000D+00-9.685754776001D-08-2.355786246810D+00-8.568167686462D-08
    9.752761803733D-01 2.955312500000D+02 6.931059621197D-01-8.031048714940D-09
    1.025042689617D-10 1.000000000000D+00 2.050000000000D+03 0.000000000000D+00
    2.000000000000D+00 0.000000000000D+00 5.587935447693D-09 1.100000000000D+02
    5.543400000000D+05 4.000000000000D+00
)";

// ---------------------------------------------------------------------------
// helpers

// a header line: content in columns 1-60, label in 61-80
std::string Hdr(const std::string& content, const std::string& label) {
  std::string s = content;
  s.resize(60, ' ');
  std::string l = label;
  l.resize(20, ' ');
  return s + l + "\n";
}

// a fresh directory for one test, removed at the end
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::string(GVO_BINARY_DIR) + "/test_tmp/rinex_" + std::to_string(::getpid()) + "_" +
            info->test_suite_name() + "_" + info->name();
    std::filesystem::remove_all(path_);
    MakeDirectories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// the message of the InputError thrown by f, or "" if none
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

GpsTime Gpst(int y, int mo, int d, int h, int mi, double s) {
  return GpsTime::FromCalendar(Calendar{y, mo, d, h, mi, s});
}

const SatObs* FindSat(const ObsEpoch& ep, const std::string& id) {
  for (const auto& s : ep.sats)
    if (s.sat.ToString() == id) return &s;
  return nullptr;
}

const std::vector<std::string>* TypesOf(const ObsHeader& h, char sys) {
  for (const auto& [s, types] : h.obs_types)
    if (s == sys) return &types;
  return nullptr;
}

bool SameValue(double a, double b, double tol) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::fabs(a - b) <= tol;
}

// every epoch, satellite and signal of b equals a within tol
void ExpectSameObs(const ObsData& a, const ObsData& b, double tol) {
  ASSERT_EQ(a.epochs.size(), b.epochs.size());
  for (size_t i = 0; i < a.epochs.size(); ++i) {
    const ObsEpoch& ea = a.epochs[i];
    const ObsEpoch& eb = b.epochs[i];
    ASSERT_NEAR(eb.t - ea.t, 0.0, 1e-7) << "epoch " << i;
    ASSERT_EQ(ea.flag, eb.flag) << "epoch " << i;
    ASSERT_EQ(ea.sats.size(), eb.sats.size()) << "epoch " << i;
    for (size_t k = 0; k < ea.sats.size(); ++k) {
      const SatObs& sa = ea.sats[k];
      const SatObs& sb = eb.sats[k];
      ASSERT_EQ(sa.sat, sb.sat) << "epoch " << i;
      ASSERT_EQ(sa.signals.size(), sb.signals.size()) << "epoch " << i << " " << sa.sat.ToString();
      for (const auto& s : sa.signals) {
        const SignalObs* o = sb.Find(s.code);
        ASSERT_NE(o, nullptr) << "epoch " << i << " " << sa.sat.ToString() << " " << s.code;
        const std::string what = "epoch " + std::to_string(i) + " " + sa.sat.ToString() + " " + s.code;
        EXPECT_TRUE(SameValue(s.pseudorange_m, o->pseudorange_m, tol)) << what << " C";
        EXPECT_TRUE(SameValue(s.phase_cyc, o->phase_cyc, tol)) << what << " L";
        EXPECT_TRUE(SameValue(s.doppler_hz, o->doppler_hz, tol)) << what << " D";
        EXPECT_TRUE(SameValue(s.cn0_dbhz, o->cn0_dbhz, tol)) << what << " S";
        EXPECT_EQ(s.phase_lli, o->phase_lli) << what;
      }
    }
  }
}

bool NearRel(double a, double b, double rel) {
  return std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b)) + 1e-300;
}

void ExpectSameEphemeris(const KeplerEphemeris& a, const KeplerEphemeris& b, double rel) {
  const std::string who = a.sat.ToString();
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.toc, b.toc) << who;
  EXPECT_EQ(a.toe.week(), b.toe.week()) << who;
  EXPECT_NEAR(a.toe.tow_s(), b.toe.tow_s(), 1e-9) << who;
  const double va[] = {a.af0_s, a.af1_sps, a.af2_sps2, a.sqrt_a, a.e, a.i0_rad, a.omega0_rad,
                       a.omega_rad, a.m0_rad, a.delta_n_radps, a.omega_dot_radps, a.idot_radps,
                       a.cuc_rad, a.cus_rad, a.crc_m, a.crs_m, a.cic_rad, a.cis_rad, a.tgd_s,
                       a.bgd_e5a_s, a.accuracy_m, a.fit_interval_h, a.transmit_tow_s, a.data_sources};
  const double vb[] = {b.af0_s, b.af1_sps, b.af2_sps2, b.sqrt_a, b.e, b.i0_rad, b.omega0_rad,
                       b.omega_rad, b.m0_rad, b.delta_n_radps, b.omega_dot_radps, b.idot_radps,
                       b.cuc_rad, b.cus_rad, b.crc_m, b.crs_m, b.cic_rad, b.cis_rad, b.tgd_s,
                       b.bgd_e5a_s, b.accuracy_m, b.fit_interval_h, b.transmit_tow_s, b.data_sources};
  for (size_t k = 0; k < sizeof(va) / sizeof(va[0]); ++k)
    EXPECT_TRUE(NearRel(va[k], vb[k], rel)) << who << " field " << k << ": " << va[k] << " vs " << vb[k];
  EXPECT_EQ(a.iode, b.iode) << who;
  EXPECT_EQ(a.iodc, b.iodc) << who;
  EXPECT_EQ(a.health, b.health) << who;
  EXPECT_EQ(a.codes_on_l2, b.codes_on_l2) << who;
  EXPECT_EQ(a.l2p_flag, b.l2p_flag) << who;
}

using gvo::testing::RealDataDir;

#define REQUIRE_REAL_FILE(var, relative)                                                 \
  const std::string var = RealDataDir() + "/" + (relative);                              \
  if (!std::filesystem::exists(var)) GTEST_SKIP() << "real data not found at " << var;

// ---------------------------------------------------------------------------
// readers on hand-written snippets

TEST(RinexObs, Reads303Snippet) {
  const ObsData d = ParseRinexObs(kRinex303, "snippet303.obs");
  EXPECT_EQ(d.header.version, "3.03");
  EXPECT_EQ(d.header.marker_name, "NAGOYA TEST");  // the event's MARKER NAME is not applied
  EXPECT_EQ(d.header.receiver_type, "SEPT MOSAIC-X5");
  EXPECT_EQ(d.header.antenna_type, "TRM59800.00     NONE");
  EXPECT_DOUBLE_EQ(d.header.approx_x_m, -3817680.9841);
  EXPECT_DOUBLE_EQ(d.header.approx_y_m, 3562840.0688);
  EXPECT_DOUBLE_EQ(d.header.approx_z_m, 3650158.4543);
  EXPECT_DOUBLE_EQ(d.header.interval_s, 1.0);
  ASSERT_EQ(d.header.obs_types.size(), 2u);
  const auto* g = TypesOf(d.header, 'G');
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(g->size(), 14u);  // 13 + 1 on the continuation line
  EXPECT_EQ(g->back(), "L5Q");
  const auto* e = TypesOf(d.header, 'E');
  ASSERT_NE(e, nullptr);
  EXPECT_EQ((*e)[0], "X1");

  ASSERT_EQ(d.epochs.size(), 3u);  // the flag-4 event is skipped
  const ObsEpoch& e0 = d.epochs[0];
  EXPECT_EQ(e0.t, Gpst(2024, 6, 24, 8, 20, 0.0));
  EXPECT_EQ(e0.flag, 0);
  ASSERT_EQ(e0.sats.size(), 3u);
  const SatObs* g05 = FindSat(e0, "G05");
  ASSERT_NE(g05, nullptr);
  ASSERT_EQ(g05->signals.size(), 2u);  // 1C and 2W; 2L 5Q are blank
  const SignalObs* l1 = g05->Find("1C");
  ASSERT_NE(l1, nullptr);
  EXPECT_DOUBLE_EQ(l1->pseudorange_m, 20590792.555);
  EXPECT_DOUBLE_EQ(l1->phase_cyc, 108205345.409);
  EXPECT_EQ(l1->phase_lli, 0);
  EXPECT_DOUBLE_EQ(l1->doppler_hz, -105.331);
  EXPECT_DOUBLE_EQ(l1->cn0_dbhz, 46.938);
  const SignalObs* l2 = g05->Find("2W");
  ASSERT_NE(l2, nullptr);
  EXPECT_DOUBLE_EQ(l2->pseudorange_m, 20590787.352);
  EXPECT_DOUBLE_EQ(l2->phase_cyc, 84315832.845);
  EXPECT_EQ(l2->phase_lli, kLliSlip);
  EXPECT_TRUE(std::isnan(l2->doppler_hz));
  EXPECT_DOUBLE_EQ(l2->cn0_dbhz, 49.531);
  EXPECT_EQ(g05->Find("2L"), nullptr);

  // an LLI with a blank phase value: phase missing, LLI dropped
  const SatObs* g07 = FindSat(e0, "G07");
  ASSERT_NE(g07, nullptr);
  const SignalObs* g07l1 = g07->Find("1C");
  ASSERT_NE(g07l1, nullptr);
  EXPECT_DOUBLE_EQ(g07l1->pseudorange_m, 26127502.600);
  EXPECT_TRUE(std::isnan(g07l1->phase_cyc));
  EXPECT_EQ(g07l1->phase_lli, 0);
  EXPECT_DOUBLE_EQ(g07l1->doppler_hz, -2796.587);

  const SatObs* e11 = FindSat(e0, "E11");
  ASSERT_NE(e11, nullptr);
  ASSERT_EQ(e11->signals.size(), 1u);  // X1 is not stored
  EXPECT_DOUBLE_EQ(e11->signals[0].phase_cyc, 129559148.876);
  EXPECT_EQ(e11->signals[0].phase_lli, kLliHalfCycle);

  // a line with all 14 fields, the last at columns 212-227
  const ObsEpoch& e1 = d.epochs[1];
  EXPECT_EQ(e1.t, Gpst(2024, 6, 24, 8, 20, 1.0));
  ASSERT_EQ(e1.sats.size(), 1u);
  ASSERT_EQ(e1.sats[0].signals.size(), 4u);
  const SignalObs* l5 = e1.sats[0].Find("5Q");
  ASSERT_NE(l5, nullptr);
  EXPECT_DOUBLE_EQ(l5->pseudorange_m, 20590787.005);
  EXPECT_DOUBLE_EQ(l5->phase_cyc, 80805830.005);
  EXPECT_EQ(l5->phase_lli, 5);
  EXPECT_DOUBLE_EQ(e1.sats[0].Find("2L")->doppler_hz, -82.003);

  // power failure epoch (flag 1) is kept
  const ObsEpoch& e2 = d.epochs[2];
  EXPECT_EQ(e2.flag, 1);
  ASSERT_EQ(e2.sats.size(), 1u);
  EXPECT_DOUBLE_EQ(e2.sats[0].Find("1C")->pseudorange_m, 24654283.111);
  EXPECT_TRUE(std::isnan(e2.sats[0].Find("1C")->phase_cyc));
}

TEST(RinexObs, Reads211Snippet) {
  const ObsData d = ParseRinexObs(kRinex211, "snippet211.obs");
  EXPECT_EQ(d.header.version, "2.11");
  EXPECT_EQ(d.header.marker_name, "HKSC");
  EXPECT_EQ(d.header.receiver_type, "LEICA GR50");
  EXPECT_EQ(d.header.antenna_type, "LEIAR25.R4      LEIT");
  EXPECT_DOUBLE_EQ(d.header.interval_s, 30.0);
  // mixed file: the systems seen in the data, each with the translated list
  ASSERT_EQ(d.header.obs_types.size(), 3u);
  EXPECT_EQ(d.header.obs_types[0].first, 'G');
  EXPECT_EQ(d.header.obs_types[1].first, 'R');
  EXPECT_EQ(d.header.obs_types[2].first, 'E');
  const std::vector<std::string> expected = {"C1C", "L1C", "D1C", "S1C", "C1P",
                                             "C2P", "L2P", "D2P", "S2P", "C5X"};
  EXPECT_EQ(d.header.obs_types[0].second, expected);

  ASSERT_EQ(d.epochs.size(), 2u);  // the flag-4 event is skipped
  const ObsEpoch& e0 = d.epochs[0];
  EXPECT_EQ(e0.t, Gpst(2019, 4, 28, 12, 0, 0.0));
  ASSERT_EQ(e0.sats.size(), 13u);  // 12 on the epoch line + 1 on its continuation
  const SatObs* g01 = FindSat(e0, "G01");
  ASSERT_NE(g01, nullptr);
  ASSERT_EQ(g01->signals.size(), 4u);
  const SignalObs* c = g01->Find("1C");
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->pseudorange_m, 20000001.125);
  EXPECT_DOUBLE_EQ(c->phase_cyc, 105100000.250);
  EXPECT_EQ(c->phase_lli, 1);
  EXPECT_DOUBLE_EQ(c->doppler_hz, -1234.5);
  EXPECT_DOUBLE_EQ(c->cn0_dbhz, 45.25);
  EXPECT_DOUBLE_EQ(g01->Find("1P")->pseudorange_m, 20000000.5);
  const SignalObs* p = g01->Find("2P");
  ASSERT_NE(p, nullptr);
  EXPECT_DOUBLE_EQ(p->pseudorange_m, 20000003.75);  // P2 on the second line of the record
  EXPECT_DOUBLE_EQ(p->phase_cyc, 81896103.5);
  EXPECT_DOUBLE_EQ(p->doppler_hz, -961.9);
  EXPECT_DOUBLE_EQ(p->cn0_dbhz, 39.0);
  EXPECT_DOUBLE_EQ(g01->Find("5X")->pseudorange_m, 21000000.0);

  const SatObs* g02 = FindSat(e0, "G02");
  ASSERT_NE(g02, nullptr);
  EXPECT_DOUBLE_EQ(g02->Find("1C")->pseudorange_m, 21000001.0);
  EXPECT_TRUE(std::isnan(g02->Find("1C")->phase_cyc));  // LLI without a value
  EXPECT_EQ(g02->Find("1C")->phase_lli, 0);

  const SatObs* r19 = FindSat(e0, "R19");
  ASSERT_NE(r19, nullptr);
  EXPECT_DOUBLE_EQ(r19->Find("1C")->phase_cyc, 101600000.0);
  const SatObs* g24 = FindSat(e0, "G24");  // blank system letter is GPS
  ASSERT_NE(g24, nullptr);
  EXPECT_DOUBLE_EQ(g24->Find("1C")->pseudorange_m, 24000000.024);

  const ObsEpoch& e1 = d.epochs[1];
  EXPECT_EQ(e1.t, Gpst(2019, 4, 28, 12, 0, 30.0));
  ASSERT_EQ(e1.sats.size(), 2u);
  EXPECT_DOUBLE_EQ(FindSat(e1, "G01")->Find("1C")->phase_cyc, 105100052.750);
  const SatObs* e11 = FindSat(e1, "E11");
  ASSERT_NE(e11, nullptr);
  EXPECT_DOUBLE_EQ(e11->Find("1C")->pseudorange_m, 22222222.222);
  EXPECT_DOUBLE_EQ(e11->Find("5X")->pseudorange_m, 22222211.5);
}

TEST(RinexObs, CrLfLineEndsReadTheSame) {
  std::string crlf;
  for (char ch : std::string(kRinex211)) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  const ObsData a = ParseRinexObs(kRinex211, "a.obs");
  const ObsData b = ParseRinexObs(crlf, "b.obs");
  ExpectSameObs(a, b, 0.0);
}

TEST(RinexObs, Rinex2TypesMapToRinex3Codes) {
  // C2 without P2: the L2 phase is the civil L2C signal
  std::string text = kRinex211;
  const std::string from = "    10    C1    L1    D1    S1    P1    P2    L2    D2    S2";
  const std::string to = "    10    C1    L1    D1    S1    P1    C2    L2    D2    S2";
  text.replace(text.find(from), from.size(), to);
  const ObsData d = ParseRinexObs(text, "c2.obs");
  const SatObs* g01 = FindSat(d.epochs[0], "G01");
  ASSERT_NE(g01, nullptr);
  const SignalObs* l2c = g01->Find("2C");
  ASSERT_NE(l2c, nullptr);
  EXPECT_DOUBLE_EQ(l2c->pseudorange_m, 20000003.75);
  EXPECT_DOUBLE_EQ(l2c->phase_cyc, 81896103.5);
  EXPECT_EQ(g01->Find("2P"), nullptr);
}

TEST(RinexNav, Reads304MixedSnippet) {
  const NavData nav = ParseRinexNav(kNav304, "snippet304.nav");
  EXPECT_TRUE(nav.gps_iono.valid);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[0], 1.8626e-08);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[3], -5.9605e-08);
  EXPECT_DOUBLE_EQ(nav.gps_iono.beta[0], 1.2902e+05);
  EXPECT_DOUBLE_EQ(nav.gps_iono.beta[3], -2.6214e+05);
  EXPECT_EQ(nav.leap_seconds, 18);
  // R (4 lines), J (8 lines) and S (4 lines) records are skipped; C (BeiDou) is kept
  ASSERT_EQ(nav.ephemerides.size(), 4u);
  for (const auto& e : nav.ephemerides) {
    if (e.sat.sys != System::kBeidou) continue;
    // BeiDou times are BDT: GPST = BDT + 14 s, GPS week = BDT week (964) + 1356
    EXPECT_EQ(e.sat.ToString(), "C01");
    EXPECT_EQ(e.toc, Gpst(2024, 6, 24, 8, 0, 14.0));
    EXPECT_EQ(e.toe, GpsTime(2320, 115214.0));
    EXPECT_DOUBLE_EQ(e.tgd_s, 3.725290298462E-09);  // TGD1, for B1I
  }
  const KeplerEphemeris& g06 = nav.ephemerides[0];
  EXPECT_EQ(g06.sat.ToString(), "G06");
  EXPECT_EQ(g06.toc, Gpst(2024, 6, 24, 8, 0, 0.0));
  EXPECT_DOUBLE_EQ(g06.af0_s, 2.008653245866E-04);
  EXPECT_DOUBLE_EQ(g06.af1_sps, -2.171418600483E-11);
  EXPECT_EQ(g06.iode, 19);
  EXPECT_DOUBLE_EQ(g06.crs_m, 1.018125000000E+02);
  EXPECT_DOUBLE_EQ(g06.delta_n_radps, 3.929449391625E-09);
  EXPECT_DOUBLE_EQ(g06.m0_rad, -1.661095616717E+00);
  EXPECT_DOUBLE_EQ(g06.cuc_rad, 5.310401320457E-06);
  EXPECT_DOUBLE_EQ(g06.e, 2.935697324574E-03);
  EXPECT_DOUBLE_EQ(g06.cus_rad, 2.404674887657E-06);
  EXPECT_DOUBLE_EQ(g06.sqrt_a, 5.153643602371E+03);
  EXPECT_EQ(g06.toe.week(), 2320);
  EXPECT_DOUBLE_EQ(g06.toe.tow_s(), 115200.0);
  EXPECT_DOUBLE_EQ(g06.cic_rad, -5.029141902924E-08);
  EXPECT_DOUBLE_EQ(g06.omega0_rad, 1.536018328483E+00);
  EXPECT_DOUBLE_EQ(g06.cis_rad, -1.117587089539E-08);
  EXPECT_DOUBLE_EQ(g06.i0_rad, 9.894631385856E-01);
  EXPECT_DOUBLE_EQ(g06.crc_m, 3.493125000000E+02);
  EXPECT_DOUBLE_EQ(g06.omega_rad, -6.956208031472E-01);
  EXPECT_DOUBLE_EQ(g06.omega_dot_radps, -8.083908155794E-09);
  EXPECT_DOUBLE_EQ(g06.idot_radps, 1.885792836555E-10);
  EXPECT_EQ(g06.codes_on_l2, 1);
  EXPECT_EQ(g06.l2p_flag, 0);
  EXPECT_DOUBLE_EQ(g06.accuracy_m, 2.0);
  EXPECT_EQ(g06.health, 0);
  EXPECT_DOUBLE_EQ(g06.tgd_s, 3.725290298462E-09);
  EXPECT_EQ(g06.iodc, 19);
  EXPECT_DOUBLE_EQ(g06.transmit_tow_s, 112836.0);
  EXPECT_DOUBLE_EQ(g06.fit_interval_h, 4.0);

  const KeplerEphemeris& e04 = nav.ephemerides[1];
  EXPECT_EQ(e04.sat.ToString(), "E04");
  EXPECT_EQ(e04.toc, Gpst(2024, 6, 24, 8, 10, 0.0));
  EXPECT_DOUBLE_EQ(e04.af0_s, -5.0e-4);
  EXPECT_EQ(e04.iode, 77);
  EXPECT_EQ(e04.iodc, 77);
  EXPECT_DOUBLE_EQ(e04.sqrt_a, 5.440612319946E+03);
  EXPECT_EQ(e04.toe.week(), 2320);
  EXPECT_DOUBLE_EQ(e04.toe.tow_s(), 115800.0);
  EXPECT_DOUBLE_EQ(e04.data_sources, 517.0);
  EXPECT_DOUBLE_EQ(e04.accuracy_m, 3.12);
  EXPECT_DOUBLE_EQ(e04.bgd_e5a_s, -1.862645149231E-09);
  EXPECT_DOUBLE_EQ(e04.tgd_s, -2.095475792885E-09);  // BGD E5b/E1
  EXPECT_DOUBLE_EQ(e04.transmit_tow_s, 116000.0);

  // values that touch each other, and a last line with one value
  const KeplerEphemeris* g30p = nullptr;
  for (const auto& e : nav.ephemerides)
    if (e.sat.ToString() == "G30") g30p = &e;
  ASSERT_NE(g30p, nullptr);
  const KeplerEphemeris& g30 = *g30p;
  EXPECT_EQ(g30.sat.ToString(), "G30");
  EXPECT_DOUBLE_EQ(g30.af0_s, -1.234567890123E-04);
  EXPECT_DOUBLE_EQ(g30.af1_sps, -5.678901234567E-12);
  EXPECT_DOUBLE_EQ(g30.transmit_tow_s, 112836.0);
  EXPECT_DOUBLE_EQ(g30.fit_interval_h, 4.0);  // blank
}

TEST(RinexNav, Reads211Snippet) {
  const NavData nav = ParseRinexNav(kNav211, "snippet211.nav");
  EXPECT_TRUE(nav.gps_iono.valid);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[0], 0.9313e-08);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[3], -0.1192e-06);
  EXPECT_DOUBLE_EQ(nav.gps_iono.beta[1], 0.4915e+05);
  EXPECT_EQ(nav.leap_seconds, 18);
  ASSERT_EQ(nav.ephemerides.size(), 2u);
  const KeplerEphemeris& g01 = nav.ephemerides[0];
  EXPECT_EQ(g01.sat.ToString(), "G01");
  EXPECT_EQ(g01.toc, Gpst(2019, 4, 27, 12, 0, 0.0));
  EXPECT_DOUBLE_EQ(g01.af0_s, -3.328546881676E-06);
  EXPECT_DOUBLE_EQ(g01.af1_sps, -8.526512829121E-12);
  EXPECT_EQ(g01.iode, 110);
  EXPECT_DOUBLE_EQ(g01.cuc_rad, -2.458691596985E-06);
  EXPECT_DOUBLE_EQ(g01.sqrt_a, 5.153657373428E+03);
  EXPECT_EQ(g01.toe.week(), 2050);
  EXPECT_DOUBLE_EQ(g01.toe.tow_s(), 561600.0);
  EXPECT_DOUBLE_EQ(g01.tgd_s, 5.587935447693E-09);
  EXPECT_EQ(g01.iodc, 110);
  EXPECT_DOUBLE_EQ(g01.transmit_tow_s, 554340.0);
  // Fortran style ".332D-05"; toe 0 of the next week given with the week of transmission
  const KeplerEphemeris& g02 = nav.ephemerides[1];
  EXPECT_DOUBLE_EQ(g02.af0_s, -0.332854688168e-05);
  EXPECT_EQ(g02.toc, Gpst(2019, 4, 28, 0, 0, 0.0));
  EXPECT_EQ(g02.toe.week(), 2051);
  EXPECT_DOUBLE_EQ(g02.toe.tow_s(), 0.0);
  EXPECT_EQ(g02.toe, g02.toc);
}

TEST(RinexNav, SkipsRinex305GlonassFiveLineRecords) {
  std::string text = kNav304;
  text.replace(text.find("     3.04"), 9, "     3.05");
  // a fifth line after the 4-line GLONASS record (RINEX 3.05 status flags)
  const std::string r01_last = "    -5.000000000000E+03 3.000000000000E+00 0.000000000000E+00 0.000000000000E+00\n";
  const size_t at = text.find(r01_last) + r01_last.size();
  text.insert(at, "     1.790000000000E+02 0.000000000000E+00 0.000000000000E+00 0.000000000000E+00\n");
  const NavData nav = ParseRinexNav(text, "v305.nav");
  EXPECT_EQ(nav.ephemerides.size(), 4u);
}

// ---------------------------------------------------------------------------
// errors name the file and the line

struct BadCase {
  const char* what;
  std::function<std::string()> text;
  bool nav;
  const char* where;   // "name:LINE:"
  const char* phrase;  // a part of the message
};

std::string ReplaceOnce(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  if (at == std::string::npos) throw std::logic_error("test text not found: " + from);
  return s.replace(at, from.size(), to);
}

std::string EraseLine(std::string s, const std::string& line_start) {
  const size_t at = s.find(line_start);
  if (at == std::string::npos) throw std::logic_error("test text not found: " + line_start);
  return s.erase(at, s.find('\n', at) - at + 1);
}

TEST(RinexErrors, MessagesNameFileAndLine) {
  const std::string obs3 = kRinex303, obs2 = kRinex211, nav3 = kNav304, nav2 = kNav211;
  const std::vector<BadCase> cases = {
      {"missing END OF HEADER", [&] { return EraseLine(obs3, "                                                            END OF HEADER"); },
       false, "bad.rnx:", "missing END OF HEADER"},
      {"unsupported version", [&] { return ReplaceOnce(obs3, "     3.03", "     4.01"); }, false,
       "bad.rnx:1:", "unsupported RINEX version 4.01"},
      {"not an observation file", [&] { return nav3; }, false, "bad.rnx:1:", "expected 'O'"},
      {"bad epoch line", [&] { return ReplaceOnce(obs3, "> 2024 06 24 08 20  1.0000000", "> 2024 13 24 08 20  1.0000000"); },
       false, "bad.rnx:21:", "bad epoch time"},
      {"missing '>'", [&] { return ReplaceOnce(obs3, "> 2024 06 24 08 20  1.0000000", "  2024 06 24 08 20  1.0000000"); },
       false, "bad.rnx:21:", "expected '> yyyy"},
      {"fewer satellites than announced",
       [&] { return ReplaceOnce(obs3, "> 2024 06 24 08 20  0.0000000  0  3", "> 2024 06 24 08 20  0.0000000  0  4"); },
       false, "bad.rnx:18:", "satellite count mismatch"},
      {"more satellites than announced",
       [&] { return ReplaceOnce(obs3, "> 2024 06 24 08 20  0.0000000  0  3", "> 2024 06 24 08 20  0.0000000  0  2"); },
       false, "bad.rnx:17:", "satellite count mismatch"},
      {"non-numeric field", [&] { return ReplaceOnce(obs3, "20590792.555", "20590792.5x5"); }, false,
       "bad.rnx:15:", "non-numeric observation field 1 of G05"},
      {"bad LLI", [&] { return ReplaceOnce(obs3, "84315832.84518", "84315832.845x8"); }, false,
       "bad.rnx:15:", "non-numeric observation field 6"},
      {"truncated record",
       [&] { return ReplaceOnce(obs3, "> 2024 06 24 08 20  2.0000000  1  1", "> 2024 06 24 08 20  2.0000000  1  2"); },
       false, "bad.rnx:23:", "truncated record"},
      {"huge satellite count",
       [&] { return ReplaceOnce(obs3, "> 2024 06 24 08 20  2.0000000  1  1", "> 2024 06 24 08 20  2.0000000  1999999"); },
       false, "bad.rnx:23:", "epoch announces 999 satellites"},
      {"obs types missing", [&] { return EraseLine(EraseLine(obs3, "G   14"), "       L5Q"); }, false,
       "bad.rnx:13:", "of a system without SYS / # / OBS TYPES"},
      {"no obs types at all",
       [&] { return EraseLine(EraseLine(EraseLine(obs3, "G   14"), "       L5Q"), "E    5"); }, false,
       "bad.rnx:10:", "no observation types"},
      {"obs type continuation missing", [&] { return EraseLine(obs3, "       L5Q"); }, false, "bad.rnx:8:",
       "announces 14 types but lists 13"},
      {"RINEX 2 satellite list short",
       [&] { return ReplaceOnce(obs2, "  0 13G01", "  0 14G01"); }, false, "bad.rnx:13:", "satellite count mismatch"},
      {"RINEX 2 truncated record", [&] { return obs2.substr(0, obs2.rfind("  22222222.222")); }, false,
       "bad.rnx:42:", "truncated record"},
      {"RINEX 2 bad satellite", [&] { return ReplaceOnce(obs2, "G02G03", "G0xG03"); }, false, "bad.rnx:12:",
       "bad satellite"},
      {"nav missing END OF HEADER",
       [&] { return EraseLine(nav3, "                                                            END OF HEADER"); }, true,
       "bad.rnx:", "missing END OF HEADER"},
      {"nav record with missing lines",
       [&] { return EraseLine(nav3, "     9.894631385856E-01 3.493125000000E+02-6.956208031472E-01"); }, true,
       "bad.rnx:9:", "has 7 lines; expected 8"},
      {"nav truncated at the end", [&] { return nav3.substr(0, nav3.rfind("     1.128360000000E+05")); }, true,
       "bad.rnx:49:", "truncated record"},
      {"nav non-numeric", [&] { return ReplaceOnce(nav3, "5.153643602371E+03", "5.153643602371X+03"); }, true,
       "bad.rnx:11:", "non-numeric field"},
      {"nav RINEX 2 non-numeric", [&] { return ReplaceOnce(nav2, "-4.709375000000D+01", "-4.70937500000OD+01"); },
       true, "bad.rnx:9:", "non-numeric field"},
      {"nav bad iono", [&] { return ReplaceOnce(nav3, "GPSA   1.8626E-08", "GPSA   1.8626Z-08"); }, true,
       "bad.rnx:3:", "non-numeric ionosphere coefficient"},
      {"nav unsupported version", [&] { return ReplaceOnce(nav3, "     3.04", "     1.00"); }, true, "bad.rnx:1:",
       "unsupported RINEX version 1.00"},
      {"nav not a version line", [&] { return std::string("hello\n"); }, true, "bad.rnx:1:",
       "not a RINEX VERSION / TYPE line"},
      {"empty file", [&] { return std::string(); }, true, "bad.rnx:1:", "empty file"},
  };
  for (const auto& c : cases) {
    const std::string text = c.text();
    const std::string msg = ErrorOf([&] {
      if (c.nav) {
        ParseRinexNav(text, "bad.rnx");
      } else {
        ParseRinexObs(text, "bad.rnx");
      }
    });
    ASSERT_FALSE(msg.empty()) << c.what << ": no InputError";
    EXPECT_EQ(msg.rfind(c.where, 0), 0u) << c.what << ": " << msg;
    EXPECT_NE(msg.find(c.phrase), std::string::npos) << c.what << ": " << msg;
    EXPECT_NE(msg.find("expected"), std::string::npos) << c.what << ": " << msg;
  }
}

TEST(RinexErrors, ReadOfMissingFileNamesThePath) {
  const std::string msg = ErrorOf([] { ReadRinexObs("/nonexistent/dir/x.obs"); });
  EXPECT_NE(msg.find("/nonexistent/dir/x.obs"), std::string::npos) << msg;
}

// ---------------------------------------------------------------------------
// writers

ObsData SyntheticObs() {
  ObsData d;
  d.header.marker_name = "SIM";
  d.header.receiver_type = "GVO SIM";
  d.header.antenna_type = "ISOTROPIC";
  d.header.approx_x_m = -3817680.9841;
  d.header.approx_y_m = 3562840.0688;
  d.header.approx_z_m = 3650158.4543;
  d.header.interval_s = 0.5;
  const GpsTime t0 = Gpst(2020, 12, 1, 14, 0, 0.0);
  for (int k = 0; k < 20; ++k) {
    ObsEpoch ep;
    ep.t = t0 + 0.5 * k;
    ep.flag = k == 7 ? 1 : 0;
    for (int j = 0; j < 14; ++j) {  // 8 GPS and 6 Galileo satellites
      SatObs s;
      s.sat = j < 8 ? SatId{System::kGps, 2 + 3 * j} : SatId{System::kGalileo, 1 + 2 * (j - 8)};
      const char* codes_g[] = {"1C", "2W", "2L", "5Q"};
      const char* codes_e[] = {"1C", "5Q", "7Q"};
      const int ncodes = j < 8 ? 4 : 3;
      for (int c = 0; c < ncodes; ++c) {
        SignalObs o;
        o.code = j < 8 ? codes_g[c] : codes_e[c];
        const int seed = k * 131 + j * 17 + c * 7;
        o.pseudorange_m = 20000000.0 + seed * 1000.0 + (seed % 997) * 0.001;
        o.phase_cyc = (seed % 11 == 3) ? kNaN : 105000000.0 + seed * 5000.0 + (seed % 991) * 0.001;
        o.doppler_hz = (seed % 13 == 5) ? kNaN : -3000.0 + (seed % 6000) + 0.125;
        o.cn0_dbhz = 20.0 + (seed % 30) + 0.25;
        if (!std::isnan(o.phase_cyc)) o.phase_lli = (seed % 5 == 0) ? kLliSlip : (seed % 23 == 0 ? 3 : 0);
        s.signals.push_back(o);
      }
      ep.sats.push_back(s);
    }
    d.epochs.push_back(ep);
  }
  return d;
}

RinexWriteOptions FixedOptions() {
  RinexWriteOptions opt;
  opt.date = "20240101 000000 UTC";
  opt.comments = {"written by rinex_test"};
  return opt;
}

TEST(RinexWrite, ObsRoundTrip) {
  TempDir dir;
  const ObsData d = SyntheticObs();
  const std::string path = dir.File("round.obs");
  WriteRinexObs(path, d, FixedOptions());
  const ObsData back = ReadRinexObs(path);
  EXPECT_EQ(back.header.version, "3.03");
  EXPECT_EQ(back.header.marker_name, "SIM");
  EXPECT_EQ(back.header.receiver_type, "GVO SIM");
  EXPECT_EQ(back.header.antenna_type, "ISOTROPIC");
  EXPECT_DOUBLE_EQ(back.header.approx_x_m, d.header.approx_x_m);
  EXPECT_DOUBLE_EQ(back.header.interval_s, 0.5);
  const auto* g = TypesOf(back.header, 'G');
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->size(), 16u);  // 4 codes x C L D S: a continuation line
  EXPECT_EQ((*g)[0], "C1C");
  EXPECT_EQ((*g)[15], "S5Q");
  ASSERT_NE(TypesOf(back.header, 'E'), nullptr);
  ExpectSameObs(d, back, 1e-6);
  // no temporary file is left behind
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(RinexWrite, ObsIsDeterministicAndColumnExact) {
  const ObsData d = SyntheticObs();
  const std::string a = FormatRinexObs(d, FixedOptions());
  const std::string b = FormatRinexObs(d, FixedOptions());
  EXPECT_EQ(a, b);
  std::istringstream in(a);
  std::string line;
  bool in_header = true;
  int epochs = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    if (in_header) {
      EXPECT_EQ(line.size(), 80u) << line;
      header.push_back(line);
      if (line.substr(60) == "END OF HEADER       ") in_header = false;
    } else if (line[0] == '>') {
      ++epochs;
    }
  }
  EXPECT_EQ(epochs, 20);
  ASSERT_GE(header.size(), 3u);
  EXPECT_EQ(header[0],
            "     3.03           OBSERVATION DATA    M: MIXED            RINEX VERSION / TYPE");
  EXPECT_EQ(header[1],
            "gvo-testbed         gvo                 20240101 000000 UTC PGM / RUN BY / DATE ");
  EXPECT_NE(a.find("\n" + Hdr("  2020    12     1    14     0    0.0000000     GPS", "TIME OF FIRST OBS")),
            std::string::npos);
  EXPECT_NE(a.find("\n" + Hdr("G   16 C1C L1C D1C S1C C2W L2W D2W S2W C2L L2L D2L S2L C5Q", "SYS / # / OBS TYPES") +
                   Hdr("       L5Q D5Q S5Q", "SYS / # / OBS TYPES")),
            std::string::npos);
  EXPECT_NE(a.find("\n" + Hdr("G L1C  0.00000", "SYS / PHASE SHIFT")), std::string::npos);
  EXPECT_NE(a.find("\n> 2020 12 01 14 00  3.5000000  1 14\n"), std::string::npos);
  // a satellite line: F14.3, LLI, SSI per field
  const size_t at = a.find("\nG02", a.find("END OF HEADER"));
  ASSERT_NE(at, std::string::npos);
  const std::string g02 = a.substr(at + 1, a.find('\n', at + 1) - at - 1);
  EXPECT_EQ(g02.substr(0, 3 + 16), "G02  20000000.000 3");  // SSI 3 from 20.25 dB-Hz
}

TEST(RinexWrite, ObsTimesRoundToTheTenthOfAMicrosecond) {
  ObsData d;
  ObsEpoch ep;
  ep.t = Gpst(2020, 12, 31, 23, 59, 59.99999999996);  // rounds to the next day
  SatObs s;
  s.sat = SatId{System::kGps, 5};
  SignalObs o;
  o.pseudorange_m = 2.0e7;
  s.signals.push_back(o);
  ep.sats.push_back(s);
  d.epochs.push_back(ep);
  const std::string text = FormatRinexObs(d);
  EXPECT_NE(text.find("\n> 2021 01 01 00 00  0.0000000  0  1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("     3.03           OBSERVATION DATA    G: GPS"), std::string::npos);
  const ObsData back = ParseRinexObs(text, "t.obs");
  ASSERT_EQ(back.epochs.size(), 1u);
  EXPECT_NEAR(back.epochs[0].t - ep.t, 0.0, 1e-9);
}

TEST(RinexWrite, BlankAndTooWideValues) {
  ObsData d;
  d.header.obs_types = {{'G', {"C1C", "L1C", "D1C", "S1C"}}};
  ObsEpoch ep;
  ep.t = Gpst(2020, 1, 1, 0, 0, 0.0);
  SatObs s;
  s.sat = SatId{System::kGps, 1};
  SignalObs o;
  o.pseudorange_m = 1.0e11;  // does not fit F14.3: blank
  o.phase_cyc = -123.4564;   // rounds to 1e-3
  o.phase_lli = 0;
  o.cn0_dbhz = 3.0;  // SSI 1
  s.signals.push_back(o);
  ep.sats.push_back(s);
  d.epochs.push_back(ep);
  const std::string text = FormatRinexObs(d);
  const std::string blank(16, ' ');
  EXPECT_NE(text.find("\nG01" + blank + "      -123.456 1" + blank + "         3.000\n"), std::string::npos)
      << text;
  const ObsData back = ParseRinexObs(text, "w.obs");
  const SignalObs* b = back.epochs.at(0).sats.at(0).Find("1C");
  ASSERT_NE(b, nullptr);
  EXPECT_TRUE(std::isnan(b->pseudorange_m));
  EXPECT_DOUBLE_EQ(b->phase_cyc, -123.456);
}

NavData SyntheticNav() {
  NavData nav;
  nav.gps_iono.valid = true;
  nav.gps_iono.alpha = {1.8626e-08, 2.2352e-08, -1.1921e-07, -5.9605e-08};
  nav.gps_iono.beta = {1.2902e+05, 1.6384e+05, -1.9661e+05, -2.6214e+05};
  nav.leap_seconds = 18;
  for (int k = 0; k < 12; ++k) {
    KeplerEphemeris e;
    const bool gal = k >= 7;
    e.sat = gal ? SatId{System::kGalileo, 2 + k} : SatId{System::kGps, 1 + 4 * k};
    const double f = 1.0 + 0.0731 * k;  // varies every digit
    e.toc = Gpst(2020, 12, 1, 14, 0, 0.0) + (gal ? 600.0 * k : 7200.0 * (k % 3));
    e.toe = e.toc;
    e.af0_s = -1.234567890123e-04 * f;
    e.af1_sps = -5.678901234567e-12 * f;
    e.af2_sps2 = k % 2 ? 0.0 : 1.1e-19 * f;
    e.sqrt_a = gal ? 5440.612319946 * f / f : 5153.643602371 + k * 0.123456789;
    e.e = 0.002935697324574 * f;
    e.i0_rad = 0.9894631385856 - 0.01 * k;
    e.omega0_rad = -2.355786246810 + 0.3 * k;
    e.omega_rad = 0.6931059621197 * f;
    e.m0_rad = 2.214944693794 - 0.4 * k;
    e.delta_n_radps = 4.164458999867e-09 * f;
    e.omega_dot_radps = -8.031048714940e-09 * f;
    e.idot_radps = 1.025042689617e-10 * f;
    e.cuc_rad = -2.458691596985e-06 * f;
    e.cus_rad = 4.800036549568e-06 * f;
    e.crc_m = 295.53125 * f;
    e.crs_m = -47.09375 * f;
    e.cic_rad = -9.685754776001e-08 * f;
    e.cis_rad = -8.568167686462e-08 * f;
    e.tgd_s = 5.587935447693e-09 * f;
    e.iode = 10 + k;
    e.health = k == 3 ? 1 : 0;
    e.accuracy_m = gal ? 3.12 : 2.0;
    e.transmit_tow_s = e.toc.tow_s() - 30.0 * (k + 1);
    if (gal) {
      e.iodc = e.iode;  // Galileo has one IODnav
      e.bgd_e5a_s = -1.862645149231e-09 * f;
      e.data_sources = k % 2 ? 516.0 : 258.0;
    } else {
      e.iodc = 500 + k;
      e.fit_interval_h = k == 2 ? 6.0 : 4.0;
      e.l2p_flag = k % 2;
      e.codes_on_l2 = 1 + k % 2;
    }
    nav.ephemerides.push_back(e);
  }
  return nav;
}

TEST(RinexWrite, NavRoundTripKeepsEveryField) {
  TempDir dir;
  const NavData nav = SyntheticNav();
  const std::string path = dir.File("round.nav");
  WriteRinexNav(path, nav, FixedOptions());
  const NavData back = ReadRinexNav(path);
  EXPECT_TRUE(back.gps_iono.valid);
  EXPECT_EQ(back.gps_iono.alpha, nav.gps_iono.alpha);  // 5 digits survive D12.4 exactly
  EXPECT_EQ(back.gps_iono.beta, nav.gps_iono.beta);
  EXPECT_EQ(back.leap_seconds, 18);
  ASSERT_EQ(back.ephemerides.size(), nav.ephemerides.size());
  for (size_t k = 0; k < nav.ephemerides.size(); ++k)
    ExpectSameEphemeris(nav.ephemerides[k], back.ephemerides[k], 1e-12);
  // and the bytes are the same every time
  EXPECT_EQ(ReadFileOrThrow(path), FormatRinexNav(nav, FixedOptions()));
}

TEST(RinexWrite, NavHeaderAndRecordLayout) {
  const NavData nav = SyntheticNav();
  const std::string text = FormatRinexNav(nav, FixedOptions());
  EXPECT_EQ(text.substr(0, 81),
            "     3.03           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n");
  EXPECT_NE(text.find("\nGPSA   1.8626E-08  2.2352E-08 -1.1921E-07 -5.9605E-08       IONOSPHERIC CORR    \n"),
            std::string::npos);
  EXPECT_NE(text.find("\n    18                                                      LEAP SECONDS        \n"),
            std::string::npos);
  EXPECT_NE(text.find("\nG01 2020 12 01 14 00 00-1.234567890123E-04-5.678901234567E-12 1.100000000000E-19\n"),
            std::string::npos);
  EXPECT_NE(text.find("\n     1.000000000000E+01-4.709375000000E+01 4.164458999867E-09 2.214944693794E+00\n"),
            std::string::npos);
  NavData gps_only = nav;
  gps_only.ephemerides.resize(3);
  gps_only.gps_iono.valid = false;
  const std::string g = FormatRinexNav(gps_only);
  EXPECT_EQ(g.substr(0, 60), "     3.03           N: GNSS NAV DATA    G: GPS              ");
  EXPECT_EQ(g.find("IONOSPHERIC CORR"), std::string::npos);
}

TEST(RinexWrite, NavRejectsNonFiniteValues) {
  NavData nav = SyntheticNav();
  nav.ephemerides[0].e = kNaN;
  EXPECT_THROW(FormatRinexNav(nav), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// real recorded files

TEST(RinexRealData, UrbanNavM8tObs) {
  REQUIRE_REAL_FILE(path, "urbannav_hk_20190428_tst_m8t_vehicle/COM3_190428_124409.obs");
  const ObsData d = ReadRinexObs(path);
  EXPECT_EQ(d.header.version, "3.03");
  EXPECT_DOUBLE_EQ(d.header.approx_x_m, -2419215.8865);
  EXPECT_DOUBLE_EQ(d.header.approx_y_m, 5385498.5603);
  EXPECT_DOUBLE_EQ(d.header.approx_z_m, 2405403.6314);
  ASSERT_EQ(d.header.obs_types.size(), 5u);
  const std::vector<std::string> bds = {"C2I", "L2I", "D2I", "S2I"};
  ASSERT_NE(TypesOf(d.header, 'C'), nullptr);
  EXPECT_EQ(*TypesOf(d.header, 'C'), bds);
  ASSERT_EQ(d.epochs.size(), 1760u);
  EXPECT_NEAR(d.epochs.front().t - Gpst(2019, 4, 28, 12, 44, 33.997), 0.0, 1e-9);
  EXPECT_NEAR(d.epochs.back().t - Gpst(2019, 4, 28, 13, 13, 53.001), 0.0, 1e-9);
  const ObsEpoch& e0 = d.epochs.front();
  ASSERT_EQ(e0.sats.size(), 8u);
  // "G 2  21600712.022   113512506.8763        445.146          27.000"
  const SatObs* g02 = FindSat(e0, "G02");
  ASSERT_NE(g02, nullptr);
  const SignalObs* s = g02->Find("1C");
  ASSERT_NE(s, nullptr);
  EXPECT_DOUBLE_EQ(s->pseudorange_m, 21600712.022);
  EXPECT_DOUBLE_EQ(s->phase_cyc, 113512506.876);
  EXPECT_EQ(s->phase_lli, 3);
  EXPECT_DOUBLE_EQ(s->doppler_hz, 445.146);
  EXPECT_DOUBLE_EQ(s->cn0_dbhz, 27.0);
  // "G19  19761890.586                3       -964.165          26.000": LLI, no phase
  const SignalObs* g19 = FindSat(e0, "G19")->Find("1C");
  EXPECT_DOUBLE_EQ(g19->pseudorange_m, 19761890.586);
  EXPECT_TRUE(std::isnan(g19->phase_cyc));
  EXPECT_DOUBLE_EQ(g19->doppler_hz, -964.165);
  // BeiDou B1I: "C11  22238239.302                3      -1212.376          20.000"
  const SatObs* c11 = FindSat(e0, "C11");
  ASSERT_NE(c11, nullptr);
  ASSERT_NE(c11->Find("2I"), nullptr);
  EXPECT_DOUBLE_EQ(c11->Find("2I")->pseudorange_m, 22238239.302);
  EXPECT_DOUBLE_EQ(c11->Find("2I")->cn0_dbhz, 20.0);
  // last epoch: "G 6  22148350.260   116390373.686        -854.230          36.000"
  const SatObs* g06 = FindSat(d.epochs.back(), "G06");
  ASSERT_NE(g06, nullptr);
  EXPECT_DOUBLE_EQ(g06->Find("1C")->phase_cyc, 116390373.686);
  EXPECT_EQ(g06->Find("1C")->phase_lli, 0);
  EXPECT_EQ(d.epochs.back().sats.size(), 12u);
  // GPS phase present in a good part of the GPS sat-epochs, with slips flagged
  int gps = 0, with_phase = 0, slips = 0;
  for (const auto& ep : d.epochs)
    for (const auto& sat : ep.sats)
      if (sat.sat.sys == System::kGps)
        if (const SignalObs* o = sat.Find("1C")) {
          ++gps;
          if (!std::isnan(o->phase_cyc)) ++with_phase;
          if (o->phase_lli & kLliSlip) ++slips;
        }
  EXPECT_GT(gps, 10000);
  EXPECT_GT(with_phase, gps / 2);
  EXPECT_GT(slips, 10);
}

TEST(RinexRealData, HongKongGpsNav302) {
  REQUIRE_REAL_FILE(path, "urbannav_hk_20190428_tst_m8t_vehicle/hksc1180.19n");
  const NavData nav = ReadRinexNav(path);
  EXPECT_EQ(nav.ephemerides.size(), 203u);
  EXPECT_TRUE(nav.gps_iono.valid);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[0], 9.3132e-09);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[1], 1.4901e-08);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[2], -5.9605e-08);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[3], -1.1921e-07);
  EXPECT_DOUBLE_EQ(nav.gps_iono.beta[0], 8.8064e+04);
  EXPECT_DOUBLE_EQ(nav.gps_iono.beta[3], -3.2768e+05);
  EXPECT_EQ(nav.leap_seconds, 18);
  const KeplerEphemeris& g01 = nav.ephemerides.front();
  EXPECT_EQ(g01.sat.ToString(), "G01");
  EXPECT_EQ(g01.toc, Gpst(2019, 4, 27, 12, 0, 0.0));
  EXPECT_DOUBLE_EQ(g01.af0_s, -3.328546881676e-06);
  EXPECT_EQ(g01.iode, 110);
  EXPECT_DOUBLE_EQ(g01.sqrt_a, 5.153657373428e+03);
  EXPECT_EQ(g01.toe.week(), 2050);
  EXPECT_DOUBLE_EQ(g01.toe.tow_s(), 561600.0);
  EXPECT_DOUBLE_EQ(g01.transmit_tow_s, 554340.0);
  EXPECT_DOUBLE_EQ(g01.fit_interval_h, 4.0);  // blank in the file
  for (const auto& e : nav.ephemerides) {
    EXPECT_EQ(e.sat.sys, System::kGps);
    EXPECT_LT(std::fabs(e.toe - e.toc), 7200.0) << e.sat.ToString();
  }
}

TEST(RinexRealData, NagoyaMosaicObs304) {
  REQUIRE_REAL_FILE(path, "matrtklib_nagoya_20240624_mosaicx5_static/rover.obs");
  const ObsData d = ReadRinexObs(path);
  EXPECT_EQ(d.header.version, "3.04");
  EXPECT_EQ(d.header.marker_name, "SEPT");
  EXPECT_EQ(d.header.receiver_type, "SEPT MOSAIC-X5");
  EXPECT_DOUBLE_EQ(d.header.interval_s, 1.0);
  EXPECT_DOUBLE_EQ(d.header.approx_x_m, -3817680.9841);
  ASSERT_EQ(d.header.obs_types.size(), 5u);
  const auto* g = TypesOf(d.header, 'G');
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(g->size(), 17u);
  EXPECT_EQ((*g)[0], "X1");
  EXPECT_EQ((*g)[16], "S5Q");
  ASSERT_EQ(d.epochs.size(), 301u);
  EXPECT_EQ(d.epochs.front().t, Gpst(2024, 6, 24, 8, 20, 0.0));
  EXPECT_EQ(d.epochs.back().t, Gpst(2024, 6, 24, 8, 25, 0.0));
  EXPECT_EQ(d.epochs.front().sats.size(), 57u);
  const SatObs* g05 = FindSat(d.epochs.front(), "G05");
  ASSERT_NE(g05, nullptr);
  const SignalObs* l1 = g05->Find("1C");
  ASSERT_NE(l1, nullptr);
  EXPECT_DOUBLE_EQ(l1->pseudorange_m, 20590792.555);
  EXPECT_DOUBLE_EQ(l1->phase_cyc, 108205345.409);
  EXPECT_DOUBLE_EQ(l1->doppler_hz, -105.331);
  EXPECT_DOUBLE_EQ(l1->cn0_dbhz, 46.938);
  const SignalObs* l2 = g05->Find("2W");
  ASSERT_NE(l2, nullptr);
  EXPECT_DOUBLE_EQ(l2->pseudorange_m, 20590787.352);
  EXPECT_DOUBLE_EQ(l2->phase_cyc, 84315832.845);
  EXPECT_DOUBLE_EQ(g05->Find("2L")->phase_cyc, 84315830.846);
  const SatObs* e04 = FindSat(d.epochs.front(), "E04");
  ASSERT_NE(e04, nullptr);
  EXPECT_DOUBLE_EQ(e04->Find("1C")->pseudorange_m, 24647457.010);
  EXPECT_DOUBLE_EQ(e04->Find("7Q")->cn0_dbhz, 46.969);
  const SatObs* c23 = FindSat(d.epochs.front(), "C23");
  ASSERT_NE(c23, nullptr);
  EXPECT_DOUBLE_EQ(c23->Find("2I")->pseudorange_m, 24656801.108);
  EXPECT_DOUBLE_EQ(c23->Find("2I")->cn0_dbhz, 44.313);
}

TEST(RinexRealData, NagoyaMixedNav304) {
  REQUIRE_REAL_FILE(path, "matrtklib_nagoya_20240624_mosaicx5_static/base.nav");
  const NavData nav = ReadRinexNav(path);
  int gps = 0, gal = 0, bds = 0;
  for (const auto& e : nav.ephemerides) {
    gps += e.sat.sys == System::kGps;
    gal += e.sat.sys == System::kGalileo;
    bds += e.sat.sys == System::kBeidou;
  }
  EXPECT_EQ(gps, 13);
  EXPECT_EQ(gal, 67);
  EXPECT_EQ(bds, 32);
  EXPECT_EQ(nav.ephemerides.size(), 112u);
  EXPECT_TRUE(nav.gps_iono.valid);
  EXPECT_DOUBLE_EQ(nav.gps_iono.alpha[0], 1.8626e-08);
  EXPECT_DOUBLE_EQ(nav.gps_iono.beta[0], 1.2902e+05);
  EXPECT_DOUBLE_EQ(nav.gps_iono.beta[3], -2.6214e+05);
  EXPECT_EQ(nav.leap_seconds, 18);
  const KeplerEphemeris& g05 = nav.ephemerides.front();
  EXPECT_EQ(g05.sat.ToString(), "G05");
  EXPECT_EQ(g05.toc, Gpst(2024, 6, 24, 10, 0, 0.0));
  EXPECT_EQ(g05.toe.week(), 2320);
  EXPECT_DOUBLE_EQ(g05.toe.tow_s(), 122400.0);
  EXPECT_DOUBLE_EQ(g05.sqrt_a, 5.153635631561e+03);
  EXPECT_DOUBLE_EQ(g05.fit_interval_h, 4.0);
  for (const auto& e : nav.ephemerides) EXPECT_LT(std::fabs(e.toe - e.toc), 7200.0) << e.sat.ToString();
}

TEST(RinexRealData, RealObsSurviveTheWriter) {
  for (const char* rel : {"matrtklib_nagoya_20240624_mosaicx5_static/rover.obs",
                          "urbannav_hk_20190428_tst_m8t_vehicle/COM3_190428_124409.obs"}) {
    REQUIRE_REAL_FILE(path, rel);
    const ObsData d = ReadRinexObs(path);
    const ObsData back = ParseRinexObs(FormatRinexObs(d, FixedOptions()), "rewritten.obs");
    ExpectSameObs(d, back, 0.0);  // the 3-decimal values print and read back exactly
  }
}

TEST(RinexRealData, RealNavSurvivesTheWriter) {
  REQUIRE_REAL_FILE(path, "matrtklib_nagoya_20240624_mosaicx5_static/base.nav");
  const NavData nav = ReadRinexNav(path);
  const NavData back = ParseRinexNav(FormatRinexNav(nav, FixedOptions()), "rewritten.nav");
  ASSERT_EQ(back.ephemerides.size(), nav.ephemerides.size());
  for (size_t k = 0; k < nav.ephemerides.size(); ++k)
    ExpectSameEphemeris(nav.ephemerides[k], back.ephemerides[k], 0.0);
}

// ---------------------------------------------------------------------------
// RTKLIB reads what we write

struct Fix {
  double lat_deg, lon_deg, h_m;
};

// the solutions of an RTKLIB .pos file (time as calendar or week/tow)
std::vector<Fix> ReadPos(const std::string& path) {
  std::vector<Fix> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ss(line);
    std::string t1, t2;
    Fix f;
    if (ss >> t1 >> t2 >> f.lat_deg >> f.lon_deg >> f.h_m) out.push_back(f);
  }
  return out;
}

TEST(RinexRealData, Rnx2rtkpReadsWrittenFiles) {
  if (std::system("command -v rnx2rtkp > /dev/null 2>&1") != 0) GTEST_SKIP() << "rnx2rtkp not on PATH";
  REQUIRE_REAL_FILE(obs_path, "matrtklib_nagoya_20240624_mosaicx5_static/rover.obs");
  REQUIRE_REAL_FILE(nav_path, "matrtklib_nagoya_20240624_mosaicx5_static/base.nav");
  const ObsData all = ReadRinexObs(obs_path);
  const NavData full_nav = ReadRinexNav(nav_path);
  // first 60 epochs, GPS only
  ObsData obs;
  obs.header = all.header;
  obs.header.obs_types.clear();
  for (const auto& t : all.header.obs_types)
    if (t.first == 'G') obs.header.obs_types.push_back(t);
  for (size_t k = 0; k < 60 && k < all.epochs.size(); ++k) {
    ObsEpoch ep = all.epochs[k];
    ep.sats.erase(std::remove_if(ep.sats.begin(), ep.sats.end(),
                                 [](const SatObs& s) { return s.sat.sys != System::kGps; }),
                  ep.sats.end());
    obs.epochs.push_back(ep);
  }
  NavData nav = full_nav;
  nav.ephemerides.clear();
  for (const auto& e : full_nav.ephemerides)
    if (e.sat.sys == System::kGps) nav.ephemerides.push_back(e);
  ASSERT_EQ(nav.ephemerides.size(), 13u);

  TempDir dir;
  WriteRinexObs(dir.File("gps.obs"), obs, FixedOptions());
  WriteRinexNav(dir.File("gps.nav"), nav, FixedOptions());
  // single point, GPS only, with the broadcast ionosphere (from our GPSA/GPSB) and
  // Saastamoinen. GPS only is set by pos1-navsys: "-sys G" of rnx2rtkp 2.4.3 b34 ends
  // up using every system of the original files.
  {
    std::ofstream conf(dir.File("spp.conf"));
    conf << "pos1-posmode=single\npos1-navsys=1\npos1-ionoopt=brdc\npos1-tropopt=saas\n"
            "pos1-elmask=15\nout-solformat=llh\n";
  }
  const auto run = [&](const std::string& obs_file, const std::string& nav_file, const std::string& out) {
    const std::string cmd = "rnx2rtkp -k '" + dir.File("spp.conf") + "' -p 0 -o '" + out + "' '" +
                            obs_file + "' '" + nav_file + "' > '" + dir.File("log.txt") + "' 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run(dir.File("gps.obs"), dir.File("gps.nav"), dir.File("ours.pos")), 0);
  const std::vector<Fix> ours = ReadPos(dir.File("ours.pos"));
  ASSERT_GE(ours.size(), 54u) << "RTKLIB solved too few of the 60 epochs";

  const double kDeg = 3.14159265358979323846 / 180.0, kR = 6378137.0;
  const Fix truth{35.13469901, 136.97757549, 104.8626};
  std::vector<double> err;
  for (const Fix& f : ours) {
    const double dn = (f.lat_deg - truth.lat_deg) * kDeg * kR;
    const double de = (f.lon_deg - truth.lon_deg) * kDeg * kR * std::cos(truth.lat_deg * kDeg);
    const double du = f.h_m - truth.h_m;
    err.push_back(std::sqrt(dn * dn + de * de + du * du));
  }
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 10.0) << "median 3D error of RTKLIB on our files";

  // and the same solutions as RTKLIB on the original files
  ASSERT_EQ(run(obs_path, nav_path, dir.File("orig.pos")), 0);
  const std::vector<Fix> orig = ReadPos(dir.File("orig.pos"));
  ASSERT_GE(orig.size(), ours.size());
  for (size_t k = 0; k < ours.size(); ++k) {
    EXPECT_NEAR(ours[k].lat_deg, orig[k].lat_deg, 1e-8) << k;
    EXPECT_NEAR(ours[k].lon_deg, orig[k].lon_deg, 1e-8) << k;
    EXPECT_NEAR(ours[k].h_m, orig[k].h_m, 1e-3) << k;
  }
}

// the solution lines of an RTKLIB .pos file (its header names the input files)
std::vector<std::string> SolutionLines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '%') out.push_back(line);
  return out;
}

TEST(RinexRealData, Rnx2rtkpSolvesRewrittenGpsGalileoFilesIdentically) {
  if (std::system("command -v rnx2rtkp > /dev/null 2>&1") != 0) GTEST_SKIP() << "rnx2rtkp not on PATH";
  REQUIRE_REAL_FILE(obs_path, "matrtklib_nagoya_20240624_mosaicx5_static/rover.obs");
  REQUIRE_REAL_FILE(nav_path, "matrtklib_nagoya_20240624_mosaicx5_static/base.nav");
  TempDir dir;
  // every system of the observations and the GPS + Galileo records of the navigation file
  WriteRinexObs(dir.File("all.obs"), ReadRinexObs(obs_path), FixedOptions());
  WriteRinexNav(dir.File("all.nav"), ReadRinexNav(nav_path), FixedOptions());
  {
    std::ofstream conf(dir.File("ge.conf"));
    conf << "pos1-posmode=single\npos1-navsys=9\npos1-ionoopt=brdc\npos1-tropopt=saas\n"
            "pos1-elmask=15\n";
  }
  const auto run = [&](const std::string& obs_file, const std::string& nav_file, const std::string& out) {
    const std::string cmd = "rnx2rtkp -k '" + dir.File("ge.conf") + "' -o '" + out + "' '" + obs_file +
                            "' '" + nav_file + "' > '" + dir.File("log.txt") + "' 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run(dir.File("all.obs"), dir.File("all.nav"), dir.File("ours.pos")), 0);
  ASSERT_EQ(run(obs_path, nav_path, dir.File("orig.pos")), 0);
  const std::vector<std::string> ours = SolutionLines(dir.File("ours.pos"));
  const std::vector<std::string> orig = SolutionLines(dir.File("orig.pos"));
  EXPECT_EQ(ours.size(), 301u);
  EXPECT_EQ(ours, orig) << "RTKLIB solves the rewritten files differently from the originals";
}

// Header fields that would break the fixed columns are refused, naming the field.
TEST(RinexWriter, RefusesHeaderFieldsThatBreakTheColumns) {
  std::string why;
  EXPECT_TRUE(RinexWriteOptions{}.IsValid(&why)) << why;
  EXPECT_TRUE(FixedOptions().IsValid(&why)) << why;
  RinexWriteOptions o = FixedOptions();
  o.program = std::string(21, 'x');
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("program"), std::string::npos);
  o = FixedOptions();
  o.date = "2020-12-01 14:00";
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("date"), std::string::npos);
  o = FixedOptions();
  o.comments = {"two\nlines"};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("comment"), std::string::npos);
  EXPECT_THROW(FormatRinexObs(ObsData{}, o), std::invalid_argument);
  EXPECT_THROW(FormatRinexNav(NavData{}, o), std::invalid_argument);
}

}  // namespace
}  // namespace gvo::gnss
