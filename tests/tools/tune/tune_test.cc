// `gvo tune`: the sweep file and its errors, candidates built through the
// params parser, the searches' budgets and their behaviour on a function with
// a known minimum, and one short tuning run end to end.
#include "tools/tune/tune.h"
#include "tools/cli/commands.h"
#include "tools/tune/report.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

// The rows of evaluations.csv after its header, split at commas.
std::vector<std::vector<std::string>> CsvRows(const std::string& csv) {
  std::istringstream lines(csv);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  for (bool header = true; std::getline(lines, line); header = false) {
    if (header) continue;
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    rows.push_back(c);
  }
  return rows;
}

namespace fs = std::filesystem;
using gvo::testing::ExpectInputError;

// A kinematic drive of about 110 m, GPS only: seconds to simulate.
const char* kTiny =
    "name: tiny\nseed: 3\nvehicle: {dynamics: kinematic}\n"
    "path: {waypoints: [[0, 0], [60, 0], [60, 50]], speed_mps: 4.0, start_wait_s: 3, end_wait_s: 2}\n"
    "gnss: {constellations: [gps]}\nevaluation: {segment_lengths_m: [25], segment_spacing_m: 25}\n";

class TuneTest : public testing::ScratchDirTest {
 protected:
  std::string Space(const std::string& body) {
    Write("scen/tiny.yaml", kTiny);
    return Write("space.yaml", "scenarios: [scen]\ntrain_seeds: [1]\nheldout_seeds: [2]\n" + body);
  }
};

TEST_F(TuneTest, CandidatesAreTheBaseParamsWithTheOverridesThroughTheParamsParser) {
  const std::string path = Space(
      "parameters:\n"
      "  - {key: tdcp.robust_k, grid: [1, 2, 4]}\n"
      "  - {key: 'tdcp.qc[1]', range: [0.001, 1], log: true}\n"
      "  - {name: nhc, keys: [tdcp.nhc_sigma_y_mps, tdcp.nhc_sigma_z_mps], range: [0.01, 1]}\n"
      "  - {key: tdcp.robust, grid: [dcs, cauchy]}\n"
      "  - {key: tdcp.window_s, range: [3, 30], integer: true}\n");
  const TuneSpace sp = LoadTuneSpace(path);
  ASSERT_EQ(sp.parameters.size(), 5u);
  ASSERT_EQ(sp.scenario_files.size(), 1u);
  EXPECT_EQ(sp.parameters[2].name, "nhc");
  // the base point is the in-code defaults (TdcpOptions)
  const est::TdcpOptions d;
  const TunePoint base = BasePoint(sp);
  EXPECT_EQ(base, (TunePoint{"1", "0.01", "0.1", "cauchy", "10"}));
  EXPECT_EQ(d.robust_k, 1.0);
  const EstimatorParams p = CandidateParams(sp, {"4", "0.05", "0.3", "dcs", "12"});
  EXPECT_EQ(p.tdcp.robust_k, 4.0);
  EXPECT_EQ(p.tdcp.robust, est::RobustLoss::kDcs);
  EXPECT_EQ(p.tdcp.window_s, 12.0);
  EXPECT_EQ(p.tdcp.nhc_sigma_y_mps, 0.3);
  EXPECT_EQ(p.tdcp.nhc_sigma_z_mps, 0.3);
  EXPECT_EQ(p.tdcp.nhc_sigma_roll_radps, d.nhc_sigma_roll_radps);  // not searched: untouched
  EXPECT_EQ(p.tdcp.qc[1], 0.05);
  for (int i : {0, 2, 3, 4, 5}) EXPECT_EQ(p.tdcp.qc[i], d.qc[i]) << i;
  // the YAML is what `gvo estimate --params` reads
  const std::string y = CandidateParamsYaml(sp, {"4", "0.05", "0.3", "dcs", "12"});
  const EstimatorParams q = ParseEstimatorParams(y, "x.yaml");
  EXPECT_EQ(q.tdcp.qc, p.tdcp.qc);
  // a base params file is overridden key by key, its other keys kept
  Write("base.yaml", "tdcp:\n  robust_k: 3\n  reject_sigma: 7\n  qc: [1, 2, 3, 4, 5, 6]\n");
  const TuneSpace sb = LoadTuneSpace(
      Space("base_params: base.yaml\nparameters:\n  - {key: 'tdcp.qc[1]', range: [0.001, 10], log: true}\n"));
  EXPECT_EQ(BasePoint(sb), (TunePoint{"2"}));
  const EstimatorParams b = CandidateParams(sb, {"0.5"});
  EXPECT_EQ(b.tdcp.reject_sigma, 7.0);
  EXPECT_EQ(b.tdcp.robust_k, 3.0);
  EXPECT_EQ(b.tdcp.qc[0], 1.0);
  EXPECT_EQ(b.tdcp.qc[1], 0.5);
  EXPECT_EQ(b.tdcp.qc[5], 6.0);
}

TEST_F(TuneTest, BadSweepFilesNameTheFileLineKeyAndWhatWasExpected) {
  const std::string p = "parameters:\n  - {key: tdcp.robust_k, grid: [1, 2]}\n";
  ExpectInputError([&] { LoadTuneSpace(Space("budgets: 3\n" + p)); }, {"space.yaml:4", "budgets"});
  ExpectInputError([&] { LoadTuneSpace(Space("parameters:\n  - {key: tdcp.robust_kk, grid: [1]}\n")); },
                   {"space.yaml:5", "tdcp.robust_kk", "rejected by the params parser", "robust_kk"});
  ExpectInputError([&] { LoadTuneSpace(Space("parameters:\n  - {key: tdcp.window_s, range: [0.1, 20]}\n")); },
                   {"space.yaml:5", "tdcp.window_s", "0.1", "out of range"});
  ExpectInputError([&] { LoadTuneSpace(Space("parameters:\n  - {key: tdcp.robust_k, range: [0, 4], log: true}\n")); },
                   {"space.yaml:5", "parameters[0].log", "lo > 0"});
  ExpectInputError([&] { LoadTuneSpace(Space("parameters:\n  - {key: tdcp.robust_k, range: [1, 4], grid: [2]}\n")); },
                   {"space.yaml:5", "parameters[0]", "exactly one of grid"});
  ExpectInputError([&] { LoadTuneSpace(Space("parameters:\n  - {key: robust_k, grid: [2]}\n")); },
                   {"space.yaml:5", "section.key"});
  ExpectInputError([&] { LoadTuneSpace(Space("search: {methods: [grid, simplex]}\n" + p)); },
                   {"space.yaml:4", "search.methods", "simplex", "grid, random, coordinate"});
  ExpectInputError([&] { LoadTuneSpace(Space("search: {methods: [grid], budget: 1}\n" + p)); },
                   {"search.budget", "2 points"});
  ExpectInputError([&] { LoadTuneSpace(Space("search: {sensitivity_points: 1}\n" + p)); },
                   {"space.yaml:4", "search.sensitivity_points", "0 (no sensitivity curves)"});
  Space("");
  ExpectInputError([&] { LoadTuneSpace(Write("s1.yaml", "scenarios: scen\ntrain_seeds: [1, 2]\nheldout_seeds: [2]\n" + p)); },
                   {"s1.yaml:3", "heldout_seeds", "also a train seed"});
  ExpectInputError([&] { LoadTuneSpace(Write("s4.yaml", "scenarios: scen\n" + p + "train_seeds: [1, x]\n")); },
                   {"s4.yaml:4", "train_seeds", "'x'"});
  ExpectInputError([&] { LoadTuneSpace(Write("s2.yaml", "scenarios: [nowhere]\ntrain_seeds: [1]\n" + p)); },
                   {"s2.yaml:1", "scenarios", "nowhere"});
  ExpectInputError([&] { LoadTuneSpace(Write("s3.yaml", "train_seeds: [1]\n" + p)); }, {"s3.yaml", "scenarios"});
  ExpectInputError([&] { LoadTuneSpace(Space("parameters:\n  - {key: 'tdcp.window_s[2]', grid: [5]}\n")); },
                   {"space.yaml:5", "tdcp.window_s[2]"});
}

// A smooth function with a known minimum at a = 0.3, b = 7.
TuneFigures Bowl(const TunePoint& p) {
  TuneFigures f;
  f.ok = true;
  f.segments = 1;
  const double a = std::stod(p[0]), b = std::stod(p[1]);
  f.objective = std::pow(std::log10(a / 0.3), 2) + std::pow((b - 7.0) / 10.0, 2);
  return f;
}

TEST_F(TuneTest, SearchesKeepToTheBudgetAndCompassSearchBeatsTheGridOnASmoothBowl) {
  TuneSpace sp = LoadTuneSpace(Space(
      "search: {budget: 40, seed: 9}\nparameters:\n  - {key: tdcp.robust_k, range: [0.01, 10], log: true}\n"
      "  - {key: tdcp.window_s, range: [1, 20]}\n"));
  long calls = 0;
  const PointScorer score = [&](const std::vector<TunePoint>& pts) {
    std::vector<TuneFigures> out;
    for (const auto& p : pts) out.push_back(Bowl(p)), ++calls;
    return out;
  };
  const SearchResult grid = RunSearch(sp, "grid", score);
  const SearchResult rnd = RunSearch(sp, "random", score);
  const SearchResult cd = RunSearch(sp, "coordinate", score);
  EXPECT_EQ(grid.trace.size(), 36u);  // 6 levels per range: 36 <= 40 < 49
  EXPECT_EQ(rnd.trace.size(), 40u);
  EXPECT_LE(cd.trace.size(), 40u);
  EXPECT_EQ(calls, static_cast<long>(grid.trace.size() + rnd.trace.size() + cd.trace.size()));
  for (const auto* r : {&grid, &rnd, &cd}) {
    std::set<std::string> seen;
    for (const auto& e : r->trace) EXPECT_TRUE(seen.insert(e.point[0] + "," + e.point[1]).second) << r->method;
  }
  // the grid's nearest level to a = 0.3 is 0.158 (10^-0.8): objective >= 0.078
  const double g = grid.trace[grid.best].figures.objective, c = cd.trace[cd.best].figures.objective;
  EXPECT_GT(g, 0.07);
  EXPECT_LT(c, 0.01);
  EXPECT_LT(c, g);
  EXPECT_NEAR(std::stod(cd.trace[cd.best].point[0]), 0.3, 0.06);
  // random and coordinate start at the base point (robust_k 1, window_s 10)
  EXPECT_EQ(rnd.trace[0].point, (TunePoint{"1", "10"}));
  EXPECT_EQ(cd.trace[0].point, (TunePoint{"1", "10"}));
  // the same seed gives the same random search
  const SearchResult again = RunSearch(sp, "random", score);
  ASSERT_EQ(again.trace.size(), rnd.trace.size());
  for (size_t i = 0; i < rnd.trace.size(); ++i) EXPECT_EQ(again.trace[i].point, rnd.trace[i].point);
}

TEST_F(TuneTest, ATuningRunScoresRealEstimatesAndWritesLoadableBestParams) {
  // a phase sigma of 3 m leaves TDCP to the motion prior and Doppler: its drift is larger
  const std::string space = Space(
      "objective: {length_m: 25, worst_weight: 0.1}\nsearch: {methods: [grid, coordinate], budget: 2}\n"
      "parameters:\n  - {key: tdcp.tdcp_sigma_m, grid: [3.0, 0.03]}\n");
  ASSERT_EQ(RunTuneCommand({space, "--out", Path("out"), "--cache", Path("cache"), "--quiet"}), 0);
  for (const char* f : {"best_params.yaml", "report.md", "evaluations.csv", "search_trace.png",
                        "sensitivity_tdcp_tdcp_sigma_m.png"})
    EXPECT_TRUE(fs::exists(Path("out/") + f)) << f;
  EXPECT_FALSE(fs::exists(Path("out/work")));
  EXPECT_EQ(LoadEstimatorParams(Path("out/best_params.yaml")).tdcp.tdcp_sigma_m, 0.03);
  for (const char* d : {"tiny_seed1/meta.yaml", "tiny_seed2/meta.yaml"}) EXPECT_TRUE(fs::exists(Path("cache/") + d)) << d;
  const std::string csv = ReadFileOrThrow(Path("out/evaluations.csv"));
  // base, 2 grid points, and coordinate's start (the base) and its one neighbour
  double sigma3 = -1, sigma003 = -1;
  const auto rows = CsvRows(csv);
  for (const auto& c : rows) {
    ASSERT_EQ(c.size(), 10u);
    EXPECT_EQ(c[3], "1") << c[0];  // ok
    if (c[0] == "grid" && c[2] == "3.0") sigma3 = std::stod(c[9]);
    if (c[0] == "grid" && c[2] == "0.03") sigma003 = std::stod(c[9]);
  }
  EXPECT_EQ(rows.size(), 1u + 2 + 2);
  ASSERT_GT(sigma3, 0.0);
  ASSERT_GT(sigma003, 0.0);
  EXPECT_LT(sigma003, sigma3);
  const std::string report = ReadFileOrThrow(Path("out/report.md"));
  for (const char* s : {"Held-out seeds", "tiny_seed2", "| grid | 2 |", "| coordinate | 2 |"})
    EXPECT_NE(report.find(s), std::string::npos) << s;
  // a second run reuses the cache and gives the same evaluations
  const auto stamp = fs::last_write_time(Path("cache/tiny_seed1/meta.yaml"));
  ASSERT_EQ(RunTuneCommand({space, "--out", Path("out"), "--cache", Path("cache"), "--quiet"}), 0);
  EXPECT_EQ(fs::last_write_time(Path("cache/tiny_seed1/meta.yaml")), stamp);
  EXPECT_EQ(ReadFileOrThrow(Path("out/evaluations.csv")), csv);
}

// The tune's memory (tools/tune/score_journal.h): a second tune scores nothing and writes the
// same evaluations.csv; one whose journal a kill cut short (two whole lines and half a third)
// scores the rest and still writes the same file; --fresh scores everything again.
TEST_F(TuneTest, ATuneResumesFromItsScoreJournal) {
  const std::string space_file = Space(
      "objective: {length_m: 25, worst_weight: 0.1}\nsearch: {methods: [grid, coordinate], budget: 3}\n"
      "parameters:\n  - {key: tdcp.tdcp_sigma_m, grid: [3.0, 0.03, 0.3]}\n");
  const TuneSpace space = LoadTuneSpace(space_file);
  TuneRunOptions opt;
  opt.cache_dir = Path("cache");
  opt.work_dir = Path("work");
  opt.quiet = true;
  int reports = 0;
  const auto csv_of = [&](const TuneRun& r) {
    const std::string d = Path("report" + std::to_string(reports++));
    MakeDirectories(d);
    WriteTuneReport(d, space, space_file, opt.cache_dir, r);
    return ReadFileOrThrow(d + "/evaluations.csv");
  };
  const TuneRun first = RunTune(space, opt);
  EXPECT_EQ(first.scores_reused, 0u);
  const size_t scored = first.scores_recorded;
  EXPECT_GE(scored, 4u);  // base, three grid points on train; the held-out ones
  const std::string csv = csv_of(first);
  const std::string journal = ReadFileOrThrow(Path("cache/scores.jsonl"));
  EXPECT_EQ(static_cast<size_t>(std::count(journal.begin(), journal.end(), '\n')), scored);

  const TuneRun again = RunTune(space, opt);
  EXPECT_EQ(again.scores_recorded, 0u);
  EXPECT_EQ(again.scores_reused, scored);
  EXPECT_EQ(csv_of(again), csv);

  size_t cut = 0;
  for (int k = 0; k < 2; ++k) cut = journal.find('\n', cut) + 1;
  const size_t third = journal.find('\n', cut);
  WriteFileAtomically(Path("cache/scores.jsonl"), journal.substr(0, cut + (third - cut) / 2));
  const TuneRun resumed = RunTune(space, opt);
  EXPECT_EQ(resumed.scores_recorded, scored - 2);
  EXPECT_EQ(csv_of(resumed), csv);

  opt.fresh = true;
  EXPECT_EQ(RunTune(space, opt).scores_recorded, scored);
  // another objective is another tune: nothing of this one's is reused
  TuneSpace other = space;
  other.objective.worst_weight = 0.5;
  opt.fresh = false;
  EXPECT_EQ(RunTune(other, opt).scores_reused, scored) << "the objective's weight does not change a score";
  other.objective.length_m = 20;
  EXPECT_EQ(RunTune(other, opt).scores_reused, 0u);
}

// Through the job runners (one `gvo job` per candidate and dataset, each simulating its own
// scenario) the tuning run scores exactly as in this process: the same evaluations.csv.
TEST_F(TuneTest, JobRunnersScoreAsTheInProcessEvaluator) {
  const std::string space = Space(
      "objective: {length_m: 25, worst_weight: 0.1}\nsearch: {methods: [grid, coordinate], budget: 2}\n"
      "parameters:\n  - {key: tdcp.tdcp_sigma_m, grid: [3.0, 0.03]}\n");
  ASSERT_EQ(RunTuneCommand({space, "--out", Path("in"), "--cache", Path("cache"), "--quiet"}), 0);
  const std::string gvo = std::string(GVO_BINARY_DIR) + "/bin/gvo";
  ASSERT_EQ(RunTuneCommand({space, "--out", Path("pool"), "--cache", Path("cache"), "--quiet", "--runner", "pool",
                            "-j", "2", "--gvo", gvo}),
            0);
  const std::string csv = ReadFileOrThrow(Path("in/evaluations.csv"));
  EXPECT_EQ(ReadFileOrThrow(Path("pool/evaluations.csv")), csv);
  EXPECT_EQ(ReadFileOrThrow(Path("pool/best_params.yaml")), ReadFileOrThrow(Path("in/best_params.yaml")));
  if (std::system("command -v parallel > /dev/null 2>&1") == 0) {
    ASSERT_EQ(RunTuneCommand({space, "--out", Path("par"), "--cache", Path("cache"), "--quiet", "--runner",
                              "parallel", "-j", "2", "--gvo", gvo}),
              0);
    EXPECT_EQ(ReadFileOrThrow(Path("par/evaluations.csv")), csv);
  } else {
    GTEST_LOG_(INFO) << "GNU parallel is not installed (bash tools/setup.sh installs it): the parallel runner was "
                        "not tried";
  }
  // a search cannot be emitted as one job list
  ExpectInputError([&] { RunTuneCommand({space, "--out", Path("e"), "--runner", "parallel", "--emit-only"}); },
                   {"--emit-only", "gvo sweep --emit-only"});
  EXPECT_FALSE(fs::exists(Path("e")));
}

// A short straight drive with a small stereo camera (as tests/tools/pipeline/run_test.cc's stereo run, on
// the kinematic path, 256x192 at 8 Hz: seconds to render): VO scored over 5 m sections after 3 m
// of alignment.
const char* kTinyCam =
    "name: tinycam\nseed: 6\nvehicle: {dynamics: kinematic}\n"
    "path: {waypoints: [[0, 0], [14, 0]], start_wait_s: 2}\n"
    "gnss: {constellations: [gps]}\n"
    "evaluation: {segment_lengths_m: [5], segment_spacing_m: 2, vo_align_m: 3}\n"
    "camera: {enabled: true, width_px: 256, height_px: 192, rate_hz: 8}\n"
    "estimators: [tdcp, vo]\n";

TEST_F(TuneTest, VoKeysAreTheParamsFilesVoSectionAndBadOnesNameTheFileAndLine) {
  Write("cam/tinycam.yaml", kTinyCam);
  auto space = [&](const std::string& name, const std::string& body) {
    return Write(name, "scenarios: [cam]\ntrain_seeds: [1]\nmethod: vo\n" + body);
  };
  const TuneSpace sp = LoadTuneSpace(space(
      "s.yaml", "parameters:\n  - {key: vo.frontend.max_features, range: [50, 600], integer: true}\n"
                "  - {key: vo.sigma_px, range: [0.2, 3], log: true}\n"
                "  - {key: 'vo.qc[5]', range: [0.01, 2], log: true}\n"
                "  - {key: vo.window_keyframes, grid: [4, 8, 12]}\n"));
  EXPECT_EQ(sp.method, Method::kVo);
  // the base point is the in-code VoOptions
  const est::VoOptions d;
  EXPECT_EQ(BasePoint(sp), (TunePoint{std::to_string(d.frontend.max_features), "0.7", "0.2",
                                      std::to_string(d.window_keyframes)}));
  const EstimatorParams p = CandidateParams(sp, {"120", "1.5", "0.5", "12"});
  EXPECT_EQ(p.vo.frontend.max_features, 120);
  EXPECT_EQ(p.vo.sigma_px, 1.5);
  EXPECT_EQ(p.vo.qc[5], 0.5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(p.vo.qc[i], d.qc[i]) << i;
  EXPECT_EQ(p.vo.window_keyframes, 12);
  EXPECT_EQ(p.vo.frontend.gftt_quality, d.frontend.gftt_quality);  // not searched: untouched
  EXPECT_EQ(p.tdcp.tdcp_sigma_m, est::TdcpOptions{}.tdcp_sigma_m);
  EXPECT_EQ(ParseEstimatorParams(CandidateParamsYaml(sp, {"120", "1.5", "0.5", "12"}), "x.yaml").vo.frontend.max_features,
            120);
  // unknown keys and values out of range: FILE:LINE, the key, what was expected
  ExpectInputError([&] { LoadTuneSpace(space("b1.yaml", "parameters:\n  - {key: vo.frontend.max_featurez, grid: [9]}\n")); },
                   {"b1.yaml:5", "vo.frontend.max_featurez", "rejected by the params parser", "max_featurez"});
  ExpectInputError([&] { LoadTuneSpace(space("b2.yaml", "parameters:\n  - {key: vo.window_keyframes, range: [1, 8]}\n")); },
                   {"b2.yaml:5", "vo.window_keyframes", "out of range"});
  ExpectInputError([&] { LoadTuneSpace(space("b3.yaml", "parameters:\n  - {key: vo.sigma_pix, grid: [1]}\n")); },
                   {"b3.yaml:5", "vo.sigma_pix", "rejected by the params parser"});
  ExpectInputError([&] { LoadTuneSpace(space("b4.yaml", "parameters:\n  - {key: 'vo.qc[6]', grid: [1]}\n")); },
                   {"b4.yaml:5", "vo.qc[6]", "6 entries"});
  ExpectInputError([&] { LoadTuneSpace(space("b5.yaml", "parameters:\n  - {key: vo.frontend, grid: [1]}\n")); },
                   {"b5.yaml:5", "vo.frontend", "rejected by the params parser"});
  // a stereo method needs the scenario's camera
  Write("nocam/tiny.yaml", kTiny);
  ExpectInputError(
      [&] {
        LoadTuneSpace(Write("b6.yaml", "scenarios: [nocam]\ntrain_seeds: [1]\nmethod: tdcp+vo\n"
                                       "parameters:\n  - {key: vo.sigma_px, grid: [1]}\n"));
      },
      {"b6.yaml:3", "method", "tdcp+vo needs stereo images", "tiny.yaml", "camera: {enabled: true}"});
  // through a job runner, a job runs the scenario's estimators: the method must be one of them
  const std::string notlisted = space("b7.yaml", "parameters:\n  - {key: vo.sigma_px, grid: [1]}\n");
  std::string text = kTinyCam;
  text.replace(text.find("estimators: [tdcp, vo]"), 22, "estimators: [tdcp]");
  Write("cam/tinycam.yaml", text);
  ExpectInputError([&] { RunTuneCommand({notlisted, "--out", Path("e"), "--quiet", "--runner", "pool"}); },
                   {"--runner", "tinycam.yaml", "lists no vo"});
  EXPECT_FALSE(fs::exists(Path("e")));
  EXPECT_FALSE(fs::exists(Path("e.cache")));  // refused before anything is rendered
}

// method: vo renders the scenario's stereo images into the cache (camera on: a camera-off
// dataset of the same scenario and seed is not reused), runs VO on them and scores it as
// `gvo run` does: through a job runner (a `gvo job` per candidate, which runs `gvo run`'s
// scenario path with VO beside the renderer) the evaluations are byte-identical.
TEST_F(TuneTest, VoTuningRendersTheStereoImagesAndScoresVoAsGvoRun) {
  Write("cam/tinycam.yaml", kTinyCam);
  const std::string gnss = Write("gnss.yaml", "scenarios: [cam]\ntrain_seeds: [1]\nmethod: tdcp\n"
                                              "objective: {length_m: 5}\nsearch: {methods: [grid], budget: 1}\n"
                                              "parameters:\n  - {key: tdcp.tdcp_sigma_m, grid: [0.03]}\n");
  ASSERT_EQ(RunTuneCommand({gnss, "--out", Path("g"), "--cache", Path("cache"), "--quiet"}), 0);
  EXPECT_FALSE(fs::exists(Path("cache/tinycam_seed1/stereo")));
  EXPECT_NE(ReadFileOrThrow(Path("cache/tinycam_seed1/tune_source.txt")).find("camera off"), std::string::npos);
  // 60 corners against the default 300: fewer landmarks, another drift
  const std::string space = Write("vo.yaml", "scenarios: [cam]\ntrain_seeds: [1]\nheldout_seeds: [2]\nmethod: vo\n"
                                             "objective: {length_m: 5, worst_weight: 0.1}\n"
                                             "search: {methods: [grid], budget: 2}\n"
                                             "parameters:\n  - {key: vo.frontend.max_features, grid: [60, 300]}\n");
  ASSERT_EQ(RunTuneCommand({space, "--out", Path("in"), "--cache", Path("cache"), "--quiet"}), 0);
  EXPECT_TRUE(fs::exists(Path("cache/tinycam_seed1/stereo/left/000000.png")));
  EXPECT_TRUE(fs::exists(Path("cache/tinycam_seed2/stereo/calib.yaml")));
  EXPECT_NE(ReadFileOrThrow(Path("cache/tinycam_seed1/tune_source.txt")).find("camera on"), std::string::npos);
  const std::string csv = ReadFileOrThrow(Path("in/evaluations.csv"));
  double obj60 = -1, obj300 = -1;
  const auto rows = CsvRows(csv);
  for (const auto& c : rows) {
    ASSERT_EQ(c.size(), 10u);
    EXPECT_EQ(c[3], "1") << c[0];  // ok: VO scored on every section
    EXPECT_GE(std::stoi(c[4]), 2) << c[0];  // 5 m sections every 2 m, 3 m of alignment before each
    if (c[0] == "grid" && c[2] == "60") obj60 = std::stod(c[9]);
    if (c[0] == "grid" && c[2] == "300") obj300 = std::stod(c[9]);
  }
  EXPECT_EQ(rows.size(), 1u + 2);
  ASSERT_GT(obj60, 0.0);
  ASSERT_GT(obj300, 0.0);
  EXPECT_NE(obj60, obj300);  // the VO key moves the objective
  const EstimatorParams best = LoadEstimatorParams(Path("in/best_params.yaml"));
  EXPECT_EQ(best.vo.frontend.max_features, obj60 < obj300 ? 60 : 300);
  const std::string report = ReadFileOrThrow(Path("in/report.md"));
  for (const char* s : {"Method `vo`", "Held-out seeds", "tinycam_seed2"}) EXPECT_NE(report.find(s), std::string::npos) << s;
  // the same scores through `gvo job`s (each renders its own images and runs VO as gvo run does)
  const std::string gvo = std::string(GVO_BINARY_DIR) + "/bin/gvo";
  ASSERT_EQ(RunTuneCommand({space, "--out", Path("pool"), "--cache", Path("cache"), "--quiet", "--runner", "pool",
                            "-j", "2", "--gvo", gvo}),
            0);
  EXPECT_EQ(ReadFileOrThrow(Path("pool/evaluations.csv")), csv);
  EXPECT_EQ(ReadFileOrThrow(Path("pool/best_params.yaml")), ReadFileOrThrow(Path("in/best_params.yaml")));
}

TEST_F(TuneTest, TheCliExitsTwoOnABadSweepAndWritesNothing) {
  const std::string space = Space("parameters:\n  - {key: tdcp.robust_k, grid: [1, 200]}\n");
  const auto r = gvo::testing::RunGvo("tune " + space + " --out " + Path("out"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("space.yaml:5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("200"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Path("out")));
  EXPECT_EQ(gvo::testing::RunGvo("tune --help").status, 0);
}

// An own estimator tuned (docs/own_estimator.md): RTKLIB's rnx2rtkp with its elevation mask as
// {params.mask}, scored as gvo jobs. A 50 deg mask leaves too few satellites for a position,
// so the search must keep 10 deg; keys outside its section, an estimator the scenario lacks and
// both method and estimator are refused.
TEST_F(TuneTest, AnOwnEstimatorIsTunedThroughItsParamsSection) {
  Write("own/tiny.yaml", std::string(kTiny) +
                             "estimators:\n  - label: rtk\n"
                             "    command: [rnx2rtkp, -p, \"0\", -m, \"{params.mask}\", -o, \"{out}/a.pos\", "
                             "\"{dataset}/gnss/obs.rnx\", \"{dataset}/gnss/nav.rnx\"]\n"
                             "    output: {file: a.pos, format: rtklib_pos}\n    params: {mask: 30}\n");
  const auto space = [&](const std::string& name, const std::string& head, const std::string& key) {
    return Write(name, "scenarios: [own]\ntrain_seeds: [1]\n" + head + "objective: {length_m: 25}\n"
                       "search: {methods: [grid], budget: 2}\nparameters:\n  - {key: " + key + ", grid: [10, 50]}\n");
  };
  ExpectInputError([&] { LoadTuneSpace(space("a.yaml", "estimator: rtk\n", "tdcp.robust_k")); },
                   {"a.yaml", "'tdcp.robust_k'", "expected external.rtk.KEY"});
  ExpectInputError([&] { LoadTuneSpace(space("b.yaml", "estimator: nope\n", "external.nope.mask")); },
                   {"b.yaml:3", "no own estimator labelled 'nope'"});
  ExpectInputError([&] { LoadTuneSpace(space("c.yaml", "estimator: rtk\nmethod: tdcp\n", "external.rtk.mask")); },
                   {"c.yaml", "not both"});
  const TuneSpace sp = LoadTuneSpace(space("s.yaml", "estimator: rtk\n", "external.rtk.mask"));
  EXPECT_EQ(sp.method, Method::kExternal);
  EXPECT_EQ(BasePoint(sp), (TunePoint{"10"}));  // the scenario's own 30 is not in the grid: the nearest
  if (std::system("command -v rnx2rtkp >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "rnx2rtkp not found on PATH (Debian package rtklib; bash tools/setup.sh installs it)";
  const std::string gvo = std::string(GVO_BINARY_DIR) + "/bin/gvo";
  ASSERT_EQ(RunTuneCommand({Path("s.yaml"), "--out", Path("out"), "--cache", Path("cache"), "--quiet", "--gvo", gvo}), 0);
  const std::string best = ReadFileOrThrow(Path("out/best_params.yaml"));
  EXPECT_NE(best.find("external:\n  rtk:\n    mask: 10"), std::string::npos) << best;
  const std::string csv = ReadFileOrThrow(Path("out/evaluations.csv"));
  EXPECT_NE(csv.find("inf"), std::string::npos) << csv;  // the 50 deg candidate failed
}

}  // namespace
}  // namespace gvo::tools
