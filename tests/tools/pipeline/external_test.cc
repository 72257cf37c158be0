// tools/pipeline/external.h: the user's own estimators. The placeholders, the command run
// without a shell under a time limit, every way it can fail, and such estimators inside `gvo run`
// and its Monte Carlo jobs beside ours.
#include "tools/pipeline/external.h"

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sensors/common/error.h"
#include "tests/testing/expect_input_error.h"
#include "tests/testing/scratch.h"
#include "tools/batch/jobs.h"
#include "tools/io/csv.h"
#include "tools/pipeline/run.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;
using gvo::testing::ExpectInputError;
using gvo::testing::Slurp;

const char* kCsv =
    "gps_week,tow_s,x_m,y_m,z_m\n2134,223200,843231.41676,-4534643.40892,4390741.03068\n"
    "2134,223201,843231.41130,-4534643.39378,4390741.02509\n";

class ExternalTest : public gvo::testing::ScratchDirTest {
 protected:
  // An own estimator running `command`, its output `file`.
  EstimatorRun Own(const std::vector<std::string>& command, const std::string& file, double timeout_s = 20.0) {
    EstimatorRun e;
    e.method = Method::kExternal;
    e.label = "mine";
    e.where = "test.yaml:3: estimators[0]";
    e.external.command = command;
    e.external.output_file = file;
    e.external.timeout_s = timeout_s;
    return e;
  }
  ExternalOutcome Run(const EstimatorRun& e, const std::string& out = "out") {
    fs::create_directories(Path("ds"));
    return RunExternal(e, Path("ds"), Path(out), 7, Path(""), TrajectoryContext{});
  }
};

TEST_F(ExternalTest, PlaceholdersAreReplacedInsideWords) {
  ExternalPlaceholders p;
  p.dataset = "/d";
  p.out = "/o";
  p.params = "/o/params.yaml";
  p.seed = 42;
  p.scenario_dir = "/s";
  p.params_values = ParamsScalars("mask: 15\nsolver: {iterations: 3, name: lsq}\nlist: [1, 2]\n", "p.yaml");
  EXPECT_EQ(p.params_values.size(), 3u);  // the list is no scalar
  const std::vector<std::string> out =
      ExpandCommand({"est", "{dataset}/gnss/obs.rnx", "--out={out}/a.pos", "{params}", "{seed}", "-m{params.mask}",
                     "{params.solver.iterations}{params.solver.name}", "{{literal}}", "{scenario_dir}/a.conf"},
                    p, "s.yaml:1: estimators[2]");
  EXPECT_EQ(out, (std::vector<std::string>{"est", "/d/gnss/obs.rnx", "--out=/o/a.pos", "/o/params.yaml", "42", "-m15",
                                           "3lsq", "{literal}", "/s/a.conf"}));
  ExpectInputError([&] { ExpandCommand({"x", "{data}"}, p, "s.yaml:1: estimators[2]"); },
                   {"s.yaml:1: estimators[2]: command[1] '{data}'", "unknown placeholder {data}", "{dataset}"});
  ExpectInputError([&] { ExpandCommand({"{params.elmask}"}, p, "w"); }, {"command[0]", "no 'elmask'"});
  ExpectInputError([&] { ExpandCommand({"{out"}, p, "w"); }, {"'{out'", "without its '}'"});
  ExpectInputError([&] { ExpandCommand({"a}"}, p, "w"); }, {"'a}'", "without its '{'"});
  ExpectInputError([&] { ParamsScalars("[1, 2]\n", "p.yaml"); }, {"p.yaml", "mapping"});
}

// Without a shell: the words reach the program as they are; it runs in {out}, which holds
// params.yaml; its output is read as a trajectory file.
TEST_F(ExternalTest, TheCommandRunsInItsFolderAndItsOutputIsRead) {
  Write("src.csv", kCsv);
  EstimatorRun e = Own({"sh", "-c", "cp \"$1\" result.csv && printf '%s' \"$PWD\" > where.txt && printf '%s' \"$2\" > arg.txt", "sh",
                        Path("src.csv"), "a b;$HOME"},
                       "result.csv");
  e.params_yaml = "mask: 15";
  const ExternalOutcome o = Run(e);
  ASSERT_TRUE(o.ok) << o.failure;
  EXPECT_EQ(o.exit_status, 0);
  EXPECT_EQ(o.estimate.antenna.size(), 2u);
  EXPECT_EQ(o.estimate.format, "ecef_csv");
  EXPECT_EQ(Slurp(Path("out/arg.txt")), "a b;$HOME");  // no shell between gvo and the program
  EXPECT_EQ(fs::path(Slurp(Path("out/where.txt"))), fs::canonical(Path("out")));
  EXPECT_EQ(Slurp(Path("out/params.yaml")), "mask: 15\n");
  // what the program leaves running in its group is ended with it
  const ExternalOutcome bg = Run(Own({"sh", "-c", "sleep 30 & echo $! > bg.pid; cp \"$1\" r.csv", "sh", Path("src.csv")},
                                     "r.csv"), "bg");
  ASSERT_TRUE(bg.ok) << bg.failure;
  const pid_t left = static_cast<pid_t>(std::stol(Slurp(Path("bg/bg.pid"))));
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {  // reaped by init: give it a moment
    gone = kill(left, 0) != 0;
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(gone) << "the background sleep " << left << " outlived its estimator";
}

TEST_F(ExternalTest, EveryFailureIsTheEstimatorsAndSaysWhy) {
  const ExternalOutcome missing = Run(Own({"gvo_no_such_program_here", "x"}, "a.csv"));
  EXPECT_FALSE(missing.ok);
  EXPECT_NE(missing.failure.find("command not found: 'gvo_no_such_program_here'"), std::string::npos) << missing.failure;

  const ExternalOutcome exit1 = Run(Own({"sh", "-c", "echo first >&2; echo 'the reason' >&2; exit 3"}, "a.csv"));
  EXPECT_FALSE(exit1.ok);
  EXPECT_EQ(exit1.exit_status, 3);
  EXPECT_EQ(exit1.failure, "exit status 3");
  EXPECT_EQ(exit1.stderr_tail, "first\nthe reason");

  // the time limit ends the program and what it started (its process group)
  const auto t0 = std::chrono::steady_clock::now();
  const ExternalOutcome slow = Run(Own({"sh", "-c", "sleep 30 & sleep 30"}, "a.csv", 0.3));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(slow.ok);
  EXPECT_TRUE(slow.timed_out);
  EXPECT_NE(slow.failure.find("timed out after 0.3 s"), std::string::npos) << slow.failure;
  EXPECT_LT(waited, 10.0);

  const ExternalOutcome killed = Run(Own({"sh", "-c", "kill -KILL $$"}, "a.csv"));
  EXPECT_FALSE(killed.ok);
  EXPECT_EQ(killed.signal, 9);
  EXPECT_NE(killed.failure.find("killed by signal 9"), std::string::npos) << killed.failure;

  const ExternalOutcome none = Run(Own({"true"}, "a.csv"));
  EXPECT_NE(none.failure.find("no output file a.csv"), std::string::npos) << none.failure;

  const ExternalOutcome wrong = Run(Own({"sh", "-c", "echo 1 2 3 > a.txt"}, "a.txt"));
  EXPECT_NE(wrong.failure.find("does not read"), std::string::npos) << wrong.failure;
  EXPECT_NE(wrong.failure.find("a.txt:1"), std::string::npos) << wrong.failure;

  EstimatorRun empty_tum = Own({"sh", "-c", "printf '# g origin: lat_deg 43 lon_deg -79 h_m 100\\n# t tx ty tz qx qy qz qw\\n' > e.tum"}, "e.tum");
  empty_tum.external.format = TrajectoryFormat::kTum;
  const ExternalOutcome empty = Run(empty_tum);
  EXPECT_NE(empty.failure.find("no epochs"), std::string::npos) << empty.failure;
  // the scenario's own mistake is an InputError, not the estimator's failure
  ExpectInputError([&] { Run(Own({"x", "{seeds}"}, "a.csv")); }, {"test.yaml:3: estimators[0]", "{seeds}"});
}

// The scenario keys of an own estimator, and its mistakes named by file, line and key.
TEST_F(ExternalTest, TheScenarioKeysAndTheirErrors) {
  const auto parse = [](const std::string& entry) {
    return ParseScenario("estimators:\n  - spp\n  - " + entry + "\n", "s.yaml", "/base");
  };
  const Scenario s = parse(
      "{label: rtk, command: [rnx2rtkp, -o, \"{out}/a.pos\"], output: {file: a.pos, format: rtklib_pos, point: antenna}, "
      "timeout_s: 5, params: {mask: 10}}");
  ASSERT_EQ(s.estimators.size(), 2u);
  const EstimatorRun& e = s.estimators[1];
  EXPECT_EQ(e.method, Method::kExternal);
  EXPECT_EQ(e.external.command, (std::vector<std::string>{"rnx2rtkp", "-o", "{out}/a.pos"}));
  EXPECT_EQ(e.external.output_file, "a.pos");
  EXPECT_EQ(e.external.format, TrajectoryFormat::kRtklibPos);
  EXPECT_EQ(e.external.point, TrajectoryPoint::kAntenna);
  EXPECT_EQ(e.external.timeout_s, 5.0);
  EXPECT_EQ(ParamsScalars(e.params_yaml, "p").at("mask"), "10");
  EXPECT_EQ(parse("{label: r, command: [x], output: {file: sub/a.tum}}").estimators[1].external.timeout_s, 600.0);
  ExpectInputError([&] { parse("{command: [x], output: {file: a}}"); }, {"s.yaml:3", "label", "missing"});
  ExpectInputError([&] { parse("{label: r, command: [], output: {file: a}}"); }, {"s.yaml:3", "command", "non-empty"});
  ExpectInputError([&] { parse("{label: r, command: [x, [y]], output: {file: a}}"); }, {"command", "list of words"});
  ExpectInputError([&] { parse("{label: r, command: [x]}"); }, {"s.yaml:3", "output", "missing"});
  ExpectInputError([&] { parse("{label: r, command: [x], output: {file: ../a}}"); }, {"output.file", "'..'"});
  ExpectInputError([&] { parse("{label: r, command: [x], output: {file: /tmp/a}}"); }, {"output.file", "relative"});
  ExpectInputError([&] { parse("{label: r, command: [x], output: {file: a, format: g2o}}"); },
                   {"output.format", "rtklib_pos"});
  ExpectInputError([&] { parse("{label: r, command: [x], output: {file: a}, timeout_s: 0}"); }, {"timeout_s"});
  ExpectInputError([&] { parse("{label: r, method: tdcp, command: [x], output: {file: a}}"); }, {"method", "no method"});
  ExpectInputError([&] { parse("{label: spp, command: [x], output: {file: a}}"); }, {"label 'spp' is used twice"});
  ExpectInputError([&] { parse("{label: r, command: [x], output: {file: a}, params: [1]}"); }, {"params", "mapping"});
  ExpectInputError([&] { ParseScenario("estimators: [external]\n", "s.yaml", "/base"); }, {"'external' is not one of"});
  ExpectInputError([&] { parse("{label: r, command: [x], output: {file: a, format: kitti}}"); },
                   {"output.format", "KITTI truth"});
  // a placeholder the params lack fails before the simulation, and writes nothing
  const Scenario bad = parse("{label: r, command: [x, \"{params.mask}\"], output: {file: a}}");
  ExpectInputError([&] { RunScenario(bad, Path("never"), RunOptions{}); }, {"s.yaml:3", "{params.mask}"});
  EXPECT_FALSE(fs::exists(Path("never")));
}

// A kinematic drive with spp and two own estimators: one hands back a copy of spp's antenna
// positions (so its figures must be spp's), one exits 1. The failure is reported and left out,
// the others are kept, and the jobs of a Monte Carlo say so too.
TEST_F(ExternalTest, InsideARunTheOthersAreKept) {
  const std::string yaml =
      "name: own\nseed: 3\nvehicle: {dynamics: kinematic}\n"
      "path: {waypoints: [[0, 0], [40, 0], [40, 20]], speed_mps: 1.0}\n"
      "gnss: {constellations: [gps, galileo]}\n"
      "estimators:\n"
      "  - spp\n"
      "  - label: copy\n"
      "    command: [cp, \"{out}/../spp/antenna_ecef.csv\", \"{out}/copy.csv\"]\n"
      "    output: {file: copy.csv, format: ecef_csv}\n"
      "  - label: broken\n"
      "    command: [sh, -c, \"printf 'no luck \\\\377\\\\376' >&2; exit 1\"]\n"
      "    output: {file: x.tum}\n"
      "  - label: elsewhen\n"
      "    command: [sh, -c, \"printf 'gps_week,tow_s,x_m,y_m,z_m\\\\n1000,5,843231.4,-4534643.4,4390741.0\\\\n' > w.csv\"]\n"
      "    output: {file: w.csv}\n";
  const std::string file = Write("own.yaml", yaml);
  const Scenario s = LoadScenario(file);
  const RunFigures f = RunScenario(s, Path("run"), RunOptions{});
  ASSERT_EQ(f.methods.size(), 2u);  // spp and copy
  EXPECT_EQ(f.methods[1].label, "copy");
  EXPECT_EQ(f.methods[1].method, "external");
  ASSERT_EQ(f.methods[1].drift.size(), f.methods[0].drift.size());
  for (size_t i = 0; i < f.methods[0].drift.size(); ++i)
    EXPECT_NEAR(f.methods[1].drift[i].mean_m, f.methods[0].drift[i].mean_m, 1e-9);
  EXPECT_NEAR(f.methods[1].ape_rmse_m, f.methods[0].ape_rmse_m, 1e-9);
  EXPECT_FALSE(f.ExternalsOk());
  const std::string failures = ExternalFailures(f);
  EXPECT_EQ(failures.rfind("broken: exit status 1; elsewhen: its trajectory cannot be scored: ", 0), 0u) << failures;
  EXPECT_NE(failures.find("no epoch in common"), std::string::npos) << failures;
  EXPECT_EQ(failures.find(".partial."), std::string::npos) << failures;  // no temporary path
  const nlohmann::json j = nlohmann::json::parse(Slurp(Path("run/run.json")));
  ASSERT_EQ(j["external_estimators"].size(), 3u);
  EXPECT_EQ(j["external_estimators"][1]["stderr_tail"], "no luck ??");  // not UTF-8: replaced
  EXPECT_FALSE(j["external_estimators"][0].contains("stderr_tail"));  // a working one's stays out
  const std::string report = Slurp(Path("run/report.md"));
  EXPECT_NE(report.find("**FAILED:** exit status 1"), std::string::npos);
  EXPECT_NE(report.find("| copy |"), std::string::npos);
  // a job: the failure in result.json, the others' metrics kept
  Job job;
  job.scenario = file;
  job.seed = 4;
  job.out = Path("job");
  const JobResult r = RunJob(job);
  EXPECT_EQ(r.status, 0) << r.error;
  ASSERT_EQ(r.methods.size(), 2u);
  EXPECT_EQ(r.estimator_failures.at("broken"), "exit status 1");
  EXPECT_EQ(r.estimator_failures.size(), 2u);
  const JobResult back = ParseJobResult(Slurp(Path("job/result.json")), "result.json");
  EXPECT_EQ(back.estimator_failures, r.estimator_failures);
  // a job's params: external.<label> over the own estimator's, ours untouched
  const std::string p = Write("p.yaml", "external: {copy: {mask: 20}}\ntdcp: {robust_k: 2}\n");
  job.params = p;
  const Scenario js = JobScenario(job);
  EXPECT_EQ(ParamsScalars(js.estimators[1].params_yaml, "job").at("mask"), "20");
  Write("bad.yaml", "external: [copy]\n");
  job.params = Path("bad.yaml");
  ExpectInputError([&] { JobScenario(job); }, {"bad.yaml:1", "external"});
}

// The shipped example (scenarios/own/default_rtklib.yaml): RTKLIB's rnx2rtkp, an independent
// GNSS client, beside our SPP on the same RINEX. Two single-point solutions of one drive agree
// in what they can: nearly every epoch solved, and absolute errors of the same size.
TEST_F(ExternalTest, TheShippedRtklibExampleRunsBesideOurSpp) {
  if (std::system("command -v rnx2rtkp >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "rnx2rtkp not found on PATH (Debian package rtklib; bash tools/setup.sh installs it)";
  const Scenario s = LoadScenario(GVO_SOURCE_DIR "/scenarios/own/default_rtklib.yaml");
  const RunFigures f = RunScenario(s, Path("run"), RunOptions{});
  ASSERT_TRUE(f.ExternalsOk()) << ExternalFailures(f);
  const MethodFigures* spp = nullptr;
  const MethodFigures* rtk = nullptr;
  for (const auto& m : f.methods) {
    if (m.label == "spp") spp = &m;
    if (m.label == "rtklib_spp") rtk = &m;
  }
  ASSERT_TRUE(spp && rtk);
  EXPECT_GE(rtk->epochs, spp->epochs * 95 / 100);
  EXPECT_GT(rtk->ape_rmse_m, 0.5 * spp->ape_rmse_m);
  EXPECT_LT(rtk->ape_rmse_m, 2.0 * spp->ape_rmse_m);
  std::printf("rtklib_spp APE RMSE %.3f m over %zu epochs; our spp %.3f m over %zu\n", rtk->ape_rmse_m, rtk->epochs,
              spp->ape_rmse_m, spp->epochs);
}

}  // namespace
}  // namespace gvo::tools
