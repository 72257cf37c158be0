// `--runner slurm` against a real single-node Slurm that the test starts
// (tools/batch/slurm_local.sh, on ports of its own) and stops: a sweep's array gives summary.md and
// result.json files byte-identical to the pool's, and a second run reuses every result and
// submits nothing. Skips, saying why, where Slurm or munge is absent or the test is not root
// (slurmd must run as root).
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"
#include "tests/tools/batch/jobs_fixture.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

bool Installed(const std::string& tool) {
  return std::system(("command -v " + tool + " > /dev/null 2>&1 || test -x /usr/sbin/" + tool).c_str()) == 0;
}

class SlurmTest : public JobsTest {
 protected:
  // squeue's lines for this user's gvo arrays ("" when none is pending or running).
  static std::string Queue() {
    std::string out;
    FILE* p = popen("squeue -h --name gvo-sweep -o '%i %T' 2>/dev/null", "r");
    if (!p) return "?";
    char buf[512];
    size_t n;
    while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
    pclose(p);
    return out;
  }
  // The id (ARRAYID_TASK) of a running task of a gvo array, or "".
  static std::string RunningTask() {
    std::istringstream lines(Queue());
    std::string id, state;
    while (lines >> id >> state)
      if (state == "RUNNING") return id;
    return "";
  }
  void TearDown() override {
    if (started_) {
      const std::string stop = "bash " + ShellQuote(std::string(GVO_SOURCE_DIR) + "/tools/batch/slurm_local.sh") +
                               " stop " + ShellQuote(Path("slurm")) + " > /dev/null 2>&1";
      EXPECT_EQ(std::system(stop.c_str()), 0) << stop;
      unsetenv("SLURM_CONF");
    }
    JobsTest::TearDown();
  }
  bool started_ = false;
};

TEST_F(SlurmTest, ASweepThroughARealSlurmArrayEqualsThePools) {
  if (geteuid() != 0) GTEST_SKIP() << "not root: slurm_local.sh starts slurmd, which must run as root";
  for (const char* tool : {"slurmctld", "slurmd", "sbatch", "sinfo", "munged"})
    if (!Installed(tool))
      GTEST_SKIP() << tool << " is not installed (Debian slurm-wlm and munge; bash tools/setup.sh installs them)";
  if (!fs::exists("/etc/munge/munge.key")) GTEST_SKIP() << "/etc/munge/munge.key is missing (the munge package makes it)";
  const auto t0 = std::chrono::steady_clock::now();
  const int port = 20000 + static_cast<int>(getpid() % 10000);  // below the ephemeral ports
  const std::string start = "GVO_SLURM_PORT=" + std::to_string(port) + " bash " +
                            ShellQuote(std::string(GVO_SOURCE_DIR) + "/tools/batch/slurm_local.sh") + " start " +
                            ShellQuote(Path("slurm")) + " > " + ShellQuote(Path("slurm_start.log")) + " 2>&1";
  started_ = true;  // stop whatever part of it came up
  ASSERT_EQ(std::system(start.c_str()), 0) << ReadFileOrThrow(Path("slurm_start.log"));
  ASSERT_EQ(setenv("SLURM_CONF", Path("slurm/slurm.conf").c_str(), 1), 0);
  const double start_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Write("tiny.yaml", kTiny);
  const std::string sweep = ShellQuote(Write("sweep.yaml", "scenarios: [tiny.yaml]\nseeds: 4\n"));
  const auto t1 = std::chrono::steady_clock::now();
  const auto slurm = testing::RunGvo("sweep " + sweep + " --out " + ShellQuote(Path("s")) + " --runner slurm -j 2 --sbatch-arg --time=5");
  const double array_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  ASSERT_EQ(slurm.status, 0) << slurm.output;
  const auto pool = testing::RunGvo("sweep " + sweep + " --out " + ShellQuote(Path("p")) + " -j 2 --quiet");
  ASSERT_EQ(pool.status, 0) << pool.output;
  EXPECT_EQ(ReadFileOrThrow(Path("s/summary.md")), ReadFileOrThrow(Path("p/summary.md")));
  for (int seed = 1; seed <= 4; ++seed) {
    const std::string r = "/jobs/tiny/seed_" + std::to_string(seed) + "/result.json";
    EXPECT_EQ(ReadFileOrThrow(Path("s" + r)), ReadFileOrThrow(Path("p" + r))) << r;
  }
  const std::string script = ReadFileOrThrow(Path("s/sweep.sbatch"));
  EXPECT_NE(script.find("#SBATCH --array=1-4%2\n"), std::string::npos) << script;
  size_t task_logs = 0;
  for (const auto& e : fs::directory_iterator(Path("s/slurm"))) task_logs += e.path().extension() == ".out";
  EXPECT_EQ(task_logs, 4u) << "one Slurm log per array task";

  const auto again = testing::RunGvo("sweep " + sweep + " --out " + ShellQuote(Path("s")) + " --runner slurm");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("4 of 4 jobs reused"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("(4 reused, 0 started)"), std::string::npos) << again.output;
  std::printf("slurm_test: daemons up in %.1f s; the 4-task array ran in %.1f s\n", start_s, array_s);

  // a task requeued while it runs (what Slurm does when its node fails: --requeue makes the
  // array eligible) runs again, and the sweep still gives the pool's figures
  const pid_t requeued = StartGvo("GVO_JOB_SLEEP_S=3", "sweep " + sweep + " --out " + ShellQuote(Path("q")) +
                                      " --runner slurm -j 2 --sbatch-arg --time=5", Path("q.log"));
  std::string id;
  ASSERT_TRUE(WaitUntil([&] { return !(id = RunningTask()).empty(); }, 60)) << ReadFileOrThrow(Path("q.log"));
  const int requeue = std::system(("scontrol requeue " + id + " > " + ShellQuote(Path("requeue.log")) + " 2>&1").c_str());
  EXPECT_EQ(requeue, 0) << ReadFileOrThrow(Path("requeue.log"));
  // Slurm holds a requeued job back two minutes (its begin time); once it is pending again, its
  // start is moved to now
  EXPECT_TRUE(WaitUntil([&] { return Queue().find(id + " PENDING") != std::string::npos; }, 30)) << Queue();
  const std::string now = "scontrol update jobid=" + id + " StartTime=now >> " + ShellQuote(Path("requeue.log")) + " 2>&1";
  EXPECT_EQ(std::system(now.c_str()), 0) << ReadFileOrThrow(Path("requeue.log"));
  EXPECT_EQ(WaitProcess(requeued), 0) << ReadFileOrThrow(Path("q.log"));
  EXPECT_EQ(ReadFileOrThrow(Path("q/summary.md")), ReadFileOrThrow(Path("p/summary.md")));

  // SIGTERM to the runner cancels its array: no task stays queued or running
  const pid_t stopped = StartGvo("GVO_JOB_SLEEP_S=30", "sweep " + sweep + " --out " + ShellQuote(Path("t")) +
                                     " --runner slurm --sbatch-arg --time=5", Path("t.log"));
  ASSERT_TRUE(WaitUntil([&] { return !RunningTask().empty(); }, 60)) << ReadFileOrThrow(Path("t.log"));
  kill(stopped, SIGTERM);
  EXPECT_EQ(WaitProcess(stopped), 128 + SIGTERM);
  EXPECT_TRUE(WaitUntil([&] { return Queue().empty(); }, 20)) << "the array outlived its runner: " << Queue();
  EXPECT_TRUE(WaitUntil([&] { return ProcessesWith(Path("t/jobs/")).empty(); }, 20)) << "a cancelled task's job runs on";
}

}  // namespace
}  // namespace gvo::tools
