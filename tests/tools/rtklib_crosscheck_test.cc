// An independent GNSS client reads `gvo simulate`'s RINEX: RTKLIB's rnx2rtkp
// (Debian package rtklib) in single-point mode. Skips when rnx2rtkp is absent.
//
// Expected accuracy with the default error budget: real single-frequency
// receivers in open sky reach about 1-3 m horizontal RMS (GPS SPS
// Performance Standard, 4th ed., 2008: <= 3 m horizontal 95 % for a
// well-designed receiver); with white noise only the error is the noise
// through the geometry, well under 1 m.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "tools/config/scenario.h"
#include "tools/simulate/simulate.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

bool HaveRnx2rtkp() { return std::system("command -v rnx2rtkp >/dev/null 2>&1") == 0; }

struct SppResult {
  int epochs = 0, solutions = 0;
  double h_rms_m = 0, v_rms_m = 0;
};

// Simulates the scenario, runs rnx2rtkp -p 0 and scores its antenna positions.
SppResult RunSpp(const std::string& name, const std::string& scenario_text, bool rtk_atmosphere_models) {
  const fs::path dir = fs::temp_directory_path() / ("gvo_rtklib_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const Scenario s = ParseScenario("vehicle: {dynamics: kinematic}\n" + scenario_text, name + ".yaml", dir.string());
  const Simulation sim = RunSimulation(s);
  WriteDataset((dir / "ds").string(), sim);
  const std::string conf = (dir / "spp.conf").string();
  WriteFileAtomically(conf, std::string("pos1-posmode =single\npos1-elmask =10\npos1-navsys =9\n") +
                                "pos1-ionoopt =" + (rtk_atmosphere_models ? "brdc" : "off") + "\n" +
                                "pos1-tropopt =" + (rtk_atmosphere_models ? "saas" : "off") + "\n" +
                                "out-solformat =xyz\nout-timesys =gpst\nout-timeform =tow\n");
  const std::string pos = (dir / "out.pos").string();
  const std::string cmd = "rnx2rtkp -k " + conf + " -o " + pos + " " + (dir / "ds/gnss/obs.rnx").string() + " " +
                          (dir / "ds/gnss/nav.rnx").string() + " >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // antenna truth at each whole second: vehicle pose times the lever arm
  std::map<long, Eigen::Vector3d> truth;
  for (const auto& t : sim.truth)
    truth[std::lround(t.t.tow_s() * 1000)] = t.r_ve_ine + t.q_ev.toRotationMatrix() * s.vehicle.r_rv_inv;
  SppResult r;
  r.epochs = static_cast<int>(sim.gnss.obs.epochs.size());
  std::ifstream in(pos);
  std::string line;
  double h2 = 0, v2 = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ss(line);
    int week;
    double tow, x, y, z;
    if (!(ss >> week >> tow >> x >> y >> z)) continue;
    auto it = truth.find(std::lround(tow * 1000));
    if (it == truth.end()) continue;
    const Eigen::Vector3d d = sim.frame.C_ge() * (Eigen::Vector3d(x, y, z) - it->second);
    h2 += d.head<2>().squaredNorm();
    v2 += d.z() * d.z();
    ++r.solutions;
  }
  if (r.solutions > 0) {
    r.h_rms_m = std::sqrt(h2 / r.solutions);
    r.v_rms_m = std::sqrt(v2 / r.solutions);
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  std::printf("%s: %d/%d epochs solved, horizontal RMS %.3f m, vertical RMS %.3f m\n", name.c_str(), r.solutions,
              r.epochs, r.h_rms_m, r.v_rms_m);
  return r;
}

const char* kStatic =
    "name: static\npath: {type: static, duration_s: 600}\n"
    "gnss: {errors: {all_enabled: false, noise: {enabled: true}}}\n";
const char* kMoving =
    "name: moving\npath: {waypoints: [[0, 0], [80, 0], [80, 60], [0, 60], [0, 10]], speed_mps: 1.0}\n"
    "gnss: {errors: {all_enabled: false, noise: {enabled: true}}}\n";
const char* kDefaultErrors =
    "name: default_errors\npath: {waypoints: [[0, 0], [80, 0], [80, 60], [0, 60], [0, 10]], speed_mps: 1.0}\n";

TEST(RtklibCrossCheck, WhiteNoiseOnlyStaticReceiverIsWithinOneMetre) {
  if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp not found on PATH (Debian package rtklib)";
  const SppResult r = RunSpp("static", kStatic, false);
  EXPECT_GE(r.solutions, r.epochs - 1);
  EXPECT_LT(r.h_rms_m, 1.0);
}

TEST(RtklibCrossCheck, WhiteNoiseOnlyMovingReceiverIsWithinOneMetre) {
  if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp not found on PATH (Debian package rtklib)";
  const SppResult r = RunSpp("moving", kMoving, false);
  EXPECT_GE(r.solutions, r.epochs - 1);
  EXPECT_LT(r.h_rms_m, 1.0);
}

TEST(RtklibCrossCheck, DefaultErrorBudgetLandsInTheRangeOfRealReceivers) {
  if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp not found on PATH (Debian package rtklib)";
  // RTKLIB corrects with broadcast Klobuchar and Saastamoinen, as a receiver would
  const SppResult r = RunSpp("default_errors", kDefaultErrors, true);
  EXPECT_GE(r.solutions, r.epochs - 1);
  EXPECT_GT(r.h_rms_m, 0.5);
  EXPECT_LT(r.h_rms_m, 3.0);
  EXPECT_LT(r.v_rms_m, 6.0);
}

}  // namespace
}  // namespace gvo::tools
