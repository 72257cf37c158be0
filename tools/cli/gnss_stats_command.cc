// gnss stats command (tools/cli)
#include "tools/cli/commands.h"
#include "tools/cli/args.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/gnss/constants.h"
#include "sensors/gnss/models/range_model.h"
#include "sensors/gnss/models/troposphere.h"
#include "sensors/gnss/rinex/rinex.h"
#include "sensors/gnss/wgs84.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/plot.h"
#include "tools/gnss_quality/gnss_stats.h"
#include "tools/io/csv.h"

namespace fs = std::filesystem;

namespace gvo::tools {

const char* const kGnssStatsUsage =
    "usage: gvo gnss-stats (--obs FILE --nav FILE[,FILE...] | --dataset DIR)\n"
    "                      [--truth FILE|DIR|\"lat lon h\"] [--system G|E|C|all] [--mask DEG]\n"
    "                      [--lever-arm X,Y,Z] --out DIR [--quiet]\n"
    "\n"
    "Scores the tracking and carrier-phase quality of an observation log per constellation:\n"
    "phase availability, phase arc lengths, LLI rates, C/N0 (overall and by elevation),\n"
    "code-minus-carrier noise, Doppler residuals and the 1 s double-difference phase residual\n"
    "against the truth geometry (post-fit against a fitted displacement when there is no truth).\n"
    "Writes DIR/stats.json, DIR/stats.md and PNG histograms; DIR appears whole or not at all.\n"
    "  --obs FILE       RINEX 2/3 observations\n"
    "  --nav FILES      RINEX navigation, a comma-separated list (e.g. GPS and BeiDou files)\n"
    "  --dataset DIR    a simulated DATASET: DIR/gnss/obs.rnx, DIR/gnss/nav.rnx, truth DIR/truth.csv\n"
    "  --truth T        a DATASET folder or truth.csv, an UrbanNav ground-truth file, a file with one\n"
    "                   line 'lat lon h', or the static point itself as \"lat lon h\" (degrees, metres)\n"
    "  --system S       G (default), E, C or all (each scored on its own)\n"
    "  --mask DEG       elevation mask in degrees, 0 to 80 (default 15)\n"
    "  --lever-arm XYZ  the antenna in the vehicle frame (m): for a DATASET truth (default: meta.yaml), or\n"
    "                   from an UrbanNav truth's point in a level frame along its track (default: 0)\n"
    "  --out DIR        output folder (required)\n"
    "  --quiet          print nothing on success\n";

namespace {

constexpr double kTruthMaxGapS = 2.5;

}  // namespace

int RunGnssStatsCommand(const std::vector<std::string>& args) {
  std::string dataset, obs_path, nav_arg, truth_arg, system = "G", mask_text, arm_text, out;
  bool quiet = false;
  ArgParser p("gvo gnss-stats", kGnssStatsUsage);
  p.Value("--obs", &obs_path).Value("--nav", &nav_arg).Value("--dataset", &dataset).Value("--truth", &truth_arg);
  p.Value("--system", &system).Value("--mask", &mask_text).Value("--lever-arm", &arm_text).Value("--out", &out);
  p.Flag("--quiet", &quiet);
  if (!p.Parse(args)) return 0;
  const bool truth_given = p.Given("--truth");
  if (out.empty()) throw InputError("gvo gnss-stats: expected --out DIR");
  if (dataset.empty() == (obs_path.empty() && nav_arg.empty()))
    throw InputError("gvo gnss-stats: expected either --dataset DIR or both --obs FILE and --nav FILE");
  if (!dataset.empty()) {
    obs_path = dataset + "/gnss/obs.rnx";
    nav_arg = dataset + "/gnss/nav.rnx";
    if (!truth_given) truth_arg = dataset;
  } else if (obs_path.empty() || nav_arg.empty()) {
    throw InputError("gvo gnss-stats: --obs and --nav go together");
  }
  if (truth_given && Trim(truth_arg).empty()) throw InputError("--truth: expected a file, a folder or \"lat lon h\"");

  GnssStatsOptions opt;
  {
    std::string s = system;
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (s == "G") opt.systems = {gnss::System::kGps};
    else if (s == "E") opt.systems = {gnss::System::kGalileo};
    else if (s == "C") opt.systems = {gnss::System::kBeidou};
    else if (s == "ALL") opt.systems = {gnss::System::kGps, gnss::System::kGalileo, gnss::System::kBeidou};
    else throw InputError("--system: expected G, E, C or all, got '" + system + "'");
  }
  if (!mask_text.empty()) {
    opt.elevation_mask_deg = ParseNumberArg("--mask", mask_text);
    Checker check;  // its range: GnssStatsOptions::Check
    opt.Check(check);
    if (!check.ok() && check.first().key == "elevation_mask_deg") throw InputError("--mask: " + check.first().message);
  }
  GnssStatsInputs in;
  in.obs = obs_path;
  in.nav = nav_arg;
  in.truth = truth_arg;
  if (!arm_text.empty()) {
    in.lever_arm = ParseLeverArmArg(arm_text);
    in.lever_arm_given = true;
  }

  // the truth first: it is the cheapest input to get wrong
  std::unique_ptr<TruthSource> truth;
  if (!truth_arg.empty()) {
    std::error_code ec;
    gnss::Geodetic g;
    if (!fs::exists(truth_arg, ec) && ParseLatLonHeight(truth_arg, &g)) {
      if (in.lever_arm_given)
        throw InputError("--lever-arm: applies to a DATASET or a track truth (the vehicle attitude is needed); the truth '" +
                         truth_arg + "' is a static point");
      truth = std::make_unique<TruthSource>(TruthSource::Static(gnss::GeodeticToEcef(g), "static point " + truth_arg));
    } else {
      if (!fs::exists(truth_arg, ec))
        throw InputError("--truth: '" + truth_arg +
                         "': no such file or folder, and not a static point \"lat_deg lon_deg h_m\" (latitude in "
                         "[-90, 90], longitude in [-180, 360], height in metres)");
      Truth t = LoadTruth(truth_arg);
      if (in.lever_arm_given && t.format == TruthFormat::kUrbanNav) {
        ApplyAlongTrackLeverArm(&t, in.lever_arm, "--lever-arm");
      } else if (in.lever_arm_given) {
        if (t.format != TruthFormat::kDataset)
          throw InputError("--lever-arm: applies to a DATASET or a track truth (the vehicle attitude is needed); '" +
                           truth_arg + "' is " + TruthFormatName(t.format));
        const std::string csv = fs::is_directory(truth_arg, ec) ? truth_arg + "/truth.csv" : truth_arg;
        t.antenna.clear();
        for (const TruthSample& s : ReadTruthCsv(csv)) {
          TimedPoint p;
          p.t_s = s.t.SecondsSinceEpoch();
          p.r = s.r_ve_ine + s.q_ev * in.lever_arm;
          t.antenna.push_back(p);
        }
        t.r_rv_inv = in.lever_arm;
      }
      truth = std::make_unique<TruthSource>(TruthSource::FromTruth(t, kTruthMaxGapS));
    }
  } else if (in.lever_arm_given) {
    throw InputError("--lever-arm: applies to a DATASET or a track truth; no --truth given");
  }

  const gnss::ObsData obs = gnss::ReadRinexObs(obs_path);
  const gnss::NavData nav = gnss::ReadRinexNavFiles(SplitComma(nav_arg));
  // every system for the positions; only opt.systems are scored
  const std::vector<est::EpochMeasurements> epochs = est::SelectL1(obs, est::SystemsOptions{});
  size_t scored = 0, with_eph = 0;
  for (const auto& e : epochs)
    for (const auto& s : e.sats)
      if (std::find(opt.systems.begin(), opt.systems.end(), s.sat.sys) != opt.systems.end()) {
        ++scored;
        if (nav.Find(s.sat, e.t_rx)) ++with_eph;
      }
  if (scored == 0)
    throw InputError(obs_path + ": no pseudoranges of the system(s) '" + system +
                     "'; expected C1C (GPS), C1C/C1X/C1B (Galileo) or C2I (BeiDou) observations");
  if (with_eph == 0)
    throw InputError(nav_arg + ": no ephemeris of the system(s) '" + system + "' matches the observations of " +
                     obs_path + " (from " + epochs.front().t_rx.ToString() + ")");
  const RawLli raw = RawPhaseLli(obs, epochs);
  const GnssStats stats = ComputeGnssStats(epochs, nav, truth.get(), opt, &raw);
  WriteGnssStats(out, stats, in);
  if (!quiet) {
    for (const auto& st : stats.systems)
      std::fprintf(stderr,
                   "gvo gnss-stats: %s: phase %.1f %%, mean arc %.1f epochs, C/N0 %.0f (%.0f) dB-Hz, DD %s RMS %.1f "
                   "mm, median %.1f mm, > 5 cm %.1f %%, %.1f DDs per pair\n",
                   SystemName(st.system), 100 * st.phase_availability, st.arcs.mean, st.cn0.median, st.cn0.p10,
                   st.dd_mode.c_str(), 1000 * st.dd_m.rms, 1000 * st.dd_m.median_abs,
                   100 * st.dd_share_over_threshold, st.dd_per_pair);
    std::fprintf(stderr, "gvo gnss-stats: %zu epochs -> %s\n", stats.epochs, out.c_str());
  }
  return 0;
}

}  // namespace gvo::tools
