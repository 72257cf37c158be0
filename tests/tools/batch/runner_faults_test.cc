// Faults injected into real sweeps (`gvo sweep`, each job a `gvo job` process), each compared
// with an uninterrupted sweep of the same file: a job killed mid-way and retried; the runner
// killed mid-sweep (SIGKILL and SIGTERM) and the sweep resumed; a full disk (a file-size limit)
// during the jobs' writes and the resumed sweep; a result.json cut short; two sweeps started
// on one --out. In every case the resumed summary.md and every result.json are byte-identical
// to the uninterrupted sweep's, nothing half-written is taken for a result, and the message says
// what happened.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "tests/testing/scratch.h"
#include "tests/tools/batch/jobs_fixture.h"

extern char** environ;

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::vector<uint64_t> kSeeds = {1, 2, 3, 4, 5, 6};

class RunnerFaultsTest : public JobsTest {
 protected:
  void SetUp() override {
    JobsTest::SetUp();
    Write("tiny.yaml", kTiny);
    sweep_ = Write("sweep.yaml", "scenarios: [tiny.yaml]\nseeds: 6\n");
  }
  int Run(const std::string& env, const std::string& args, std::string* output = nullptr) {
    const std::string log = Path("log_" + std::to_string(runs_++) + ".txt");
    const int st = WaitProcess(StartGvo(env, args, log));
    if (output) *output = ReadFileOrThrow(log);
    return st;
  }
  std::string Sweep(const std::string& out, const std::string& more = "") const {
    return "sweep " + ShellQuote(sweep_) + " --out " + ShellQuote(Path(out)) + " -j 2 " + more;
  }
  size_t Results(const std::string& out) const {
    size_t n = 0;
    for (uint64_t s : kSeeds) n += fs::exists(Path(out + "/jobs/tiny/seed_" + std::to_string(s) + "/result.json"));
    return n;
  }
  // summary.md and every result.json as the uninterrupted sweep wrote them.
  void ExpectSameAsReference(const std::string& out) {
    if (!fs::exists(Path("ref/summary.md"))) {
      ASSERT_EQ(Run("", Sweep("ref", "--quiet")), 0);
    }
    EXPECT_EQ(ReadFileOrThrow(Path(out + "/summary.md")), ReadFileOrThrow(Path("ref/summary.md"))) << out;
    for (uint64_t s : kSeeds) {
      const std::string r = "/jobs/tiny/seed_" + std::to_string(s) + "/result.json";
      EXPECT_EQ(ReadFileOrThrow(Path(out + r)), ReadFileOrThrow(Path("ref" + r))) << out << r;
    }
  }
  std::string sweep_;
  int runs_ = 0;
};

// A job killed with SIGKILL mid-way: with --retries 1 it runs again, the sweep exits 0 and
// gives the uninterrupted figures; attempts.log keeps the kill.
TEST_F(RunnerFaultsTest, AKilledJobIsRetried) {
  const pid_t runner = StartGvo("GVO_JOB_SLEEP_S=1", Sweep("k", "--retries 1"), Path("k.log"));
  std::vector<pid_t> job;
  ASSERT_TRUE(WaitUntil([&] { return !(job = ProcessesWith(Path("k/jobs/tiny/seed_2"))).empty(); }, 20));
  ASSERT_EQ(kill(job.front(), SIGKILL), 0);
  EXPECT_EQ(WaitProcess(runner), 0) << ReadFileOrThrow(Path("k.log"));
  const std::string log = ReadFileOrThrow(Path("k.log"));
  EXPECT_NE(log.find("1 jobs failed for a reason that may pass; attempt 2 of 2"), std::string::npos) << log;
  EXPECT_NE(ReadFileOrThrow(Path("k/jobs/tiny/seed_2/attempts.log")).find("killed by signal 9"), std::string::npos);
  ExpectSameAsReference("k");
}

// The runner killed with SIGKILL after two results: its running jobs go on and hold the output,
// so a second sweep there is refused until they end; then the same command resumes, reuses what
// finished and gives the uninterrupted figures. With SIGTERM the runner stops its jobs itself.
TEST_F(RunnerFaultsTest, AKilledRunnerResumes) {
  for (const int sig : {SIGKILL, SIGTERM}) {
    const std::string out = sig == SIGKILL ? "r9" : "r15";
    // with SIGKILL the jobs outlive the runner: long enough to meet the second sweep
    const pid_t runner = StartGvo(sig == SIGKILL ? "GVO_JOB_SLEEP_S=2" : "GVO_JOB_SLEEP_S=0.5", Sweep(out), Path(out + ".log"));
    // after two results, and while the next jobs run (not between two of them)
    ASSERT_TRUE(WaitUntil([&] { return Results(out) >= 2 && !ProcessesWith(Path(out + "/jobs/")).empty(); }, 30));
    ASSERT_EQ(kill(runner, sig), 0);
    EXPECT_EQ(WaitProcess(runner), 128 + sig);
    EXPECT_LT(Results(out), kSeeds.size()) << "the sweep ended before the kill";
    std::string text;
    if (sig == SIGKILL) {
      ASSERT_FALSE(ProcessesWith(Path(out + "/jobs/")).empty()) << "the jobs ended with their runner";
      EXPECT_EQ(Run("", Sweep(out), &text), 2) << text;
      EXPECT_NE(text.find("in use by another gvo"), std::string::npos) << text;
    }
    ASSERT_TRUE(WaitUntil([&] { return ProcessesWith(Path(out + "/jobs/")).empty(); }, 30));
    const size_t done = Results(out);
    EXPECT_EQ(Run("", Sweep(out), &text), 0) << text;
    EXPECT_NE(text.find(std::to_string(done) + " of 6 jobs reused from an earlier run"), std::string::npos) << text;
    ExpectSameAsReference(out);
  }
}

// A full disk as a file-size limit of 64 KiB (with SIGXFSZ ignored, a write past it fails with
// EFBIG): the jobs' datasets do not fit, each job fails with the write's error in its result,
// and the sweep exits 1 naming it; no summary of half the jobs is left as a result. Without the
// limit the same command gives the uninterrupted figures.
TEST_F(RunnerFaultsTest, AFullDiskFailsCleanlyAndTheSweepResumes) {
  const std::string cmd = "exec /bin/bash -c " +
                          ShellQuote("trap '' XFSZ; ulimit -f 64; exec " + ShellQuote(kGvo) + " " + Sweep("d")) +
                          " < /dev/null > " + ShellQuote(Path("d.log")) + " 2>&1";
  const int st = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(st), 1);
  const std::string log = ReadFileOrThrow(Path("d.log"));
  EXPECT_NE(log.find("FAILED job"), std::string::npos) << log;
  EXPECT_NE(log.find("status 1"), std::string::npos) << log;
  EXPECT_NE(log.find("File too large"), std::string::npos) << log;
  const std::string failed = ReadFileOrThrow(Path("d/jobs/tiny/seed_1/result.json"));
  EXPECT_NE(failed.find("\"status\": 1"), std::string::npos) << failed;
  std::string text;
  EXPECT_EQ(Run("", Sweep("d"), &text), 0) << text;
  ExpectSameAsReference("d");
}

// A result.json cut short (as a crash of the machine may leave it): the next run says so,
// runs that job again and reuses the rest; `gvo gather` lists it as failed with the reason.
TEST_F(RunnerFaultsTest, ACorruptResultIsNeverTakenForOne) {
  ASSERT_EQ(Run("", Sweep("c", "--quiet")), 0);
  const std::string file = Path("c/jobs/tiny/seed_4/result.json");
  const std::string good = ReadFileOrThrow(file);
  WriteFileAtomically(file, good.substr(0, good.size() / 2));
  std::string text;
  EXPECT_EQ(Run("", "gather " + ShellQuote(Path("c")), &text), 1);
  EXPECT_NE(text.find("seed 4: " + file + ": not JSON"), std::string::npos) << text;
  EXPECT_EQ(Run("", Sweep("c"), &text), 0) << text;
  EXPECT_NE(text.find("5 of 6 jobs reused"), std::string::npos) << text;
  EXPECT_NE(text.find("run again: " + file + ": not JSON"), std::string::npos) << text;
  ExpectSameAsReference("c");
}

// Two sweeps started on one --out: the second is refused at once, naming the first; the first
// finishes undisturbed.
TEST_F(RunnerFaultsTest, TwoSweepsOnOneOutput) {
  const pid_t first = StartGvo("GVO_JOB_SLEEP_S=0.3", Sweep("t"), Path("t.log"));
  ASSERT_TRUE(WaitUntil([&] { return fs::exists(Path(".t.lock")) && fs::file_size(Path(".t.lock")) > 0; }, 20));
  std::string text;
  const auto t0 = Clock::now();
  EXPECT_EQ(Run("", Sweep("t"), &text), 2) << text;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
  EXPECT_NE(text.find("in use by another gvo (pid " + std::to_string(first) + " on "), std::string::npos) << text;
  EXPECT_EQ(WaitProcess(first), 0) << ReadFileOrThrow(Path("t.log"));
  EXPECT_FALSE(fs::exists(Path(".t.lock"))) << "the lock file stays after the sweep";
  ExpectSameAsReference("t");
}

}  // namespace
}  // namespace gvo::tools
