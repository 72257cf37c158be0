// sensors/common/cleanup.h: the names of temporary folders and their owners, the removal of
// those whose process is gone (never a live one's or another host's), and a signal that ends a
// process after it removed what it registered. The last test kills a real `gvo run`.
#include "sensors/common/cleanup.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/scratch.h"

namespace gvo {
namespace {

namespace fs = std::filesystem;

// A pid that no process of this host has now.
pid_t DeadPid() {
  for (pid_t p = 32000; p > 300; --p)
    if (!ProcessAlive(p)) return p;
  return 0;
}

class CleanupTest : public testing::ScratchDirTest {};

TEST_F(CleanupTest, TemporaryNamesCarryTheirHostAndProcess) {
  const std::string name = TemporaryName("run");
  std::string host;
  pid_t pid = 0;
  ASSERT_TRUE(ParseTemporaryName(name, "run", &host, &pid)) << name;
  EXPECT_EQ(host, HostName());
  EXPECT_EQ(pid, ::getpid());
  // the older form, of this host
  ASSERT_TRUE(ParseTemporaryName(".run.partial.4242", "run", &host, &pid));
  EXPECT_EQ(host, HostName());
  EXPECT_EQ(pid, 4242);
  ASSERT_TRUE(ParseTemporaryName(".run.partial.node7.4242", "run", &host, &pid));
  EXPECT_EQ(host, "node7");
  for (const char* bad : {".run.partial.", ".run.partial.node7.", ".run.partial.x.12a", ".runs.partial.1", "run.partial.1",
                          ".run.partial.node.0"})
    EXPECT_FALSE(ParseTemporaryName(bad, "run", &host, &pid)) << bad;
  EXPECT_EQ(HostName().find_first_of("/."), std::string::npos);
}

// Of the temporary folders beside an output, only those of dead processes on this host go; a
// previous output moved aside by a process that died while committing comes back.
TEST_F(CleanupTest, OnlyTheFoldersOfDeadProcessesOnThisHostAreRemoved) {
  const pid_t dead = DeadPid();
  ASSERT_GT(dead, 0);
  const std::string h = HostName(), d = std::to_string(dead), live = std::to_string(::getppid());
  for (const std::string& n : {".out.partial." + h + "." + d, ".out.partial." + d, ".out.partial.otherhost." + d,
                               ".out.partial." + h + "." + live, ".other.partial." + h + "." + d})
    Write(n + "/file", "x");
  Write(".out.partial." + h + "." + d + "x.old/meta.yaml", "not ours");  // not a pid: left
  std::vector<std::string> done = RemoveStaleTemporaries(dir_.string(), "out");
  std::sort(done.begin(), done.end());
  EXPECT_EQ(done, (std::vector<std::string>{"removed .out.partial." + d, "removed .out.partial." + h + "." + d}));
  EXPECT_TRUE(fs::exists(Path(".out.partial.otherhost." + d)));  // another host's: its pid means nothing here
  EXPECT_TRUE(fs::exists(Path(".out.partial." + h + "." + live)));  // alive
  EXPECT_TRUE(fs::exists(Path(".other.partial." + h + "." + d)));   // another output's
  // died inside Commit: the previous output in .old, the output itself gone
  Write(".out.partial." + h + "." + d + ".old/meta.yaml", "previous");
  done = RemoveStaleTemporaries(dir_.string(), "out");
  EXPECT_EQ(done, (std::vector<std::string>{"restored .out.partial." + h + "." + d + ".old"}));
  EXPECT_EQ(testing::Slurp(Path("out/meta.yaml")), "previous");
  // with the output there, a stale .old only goes
  Write(".out.partial." + h + "." + d + ".old/meta.yaml", "older");
  done = RemoveStaleTemporaries(dir_.string(), "out");
  EXPECT_EQ(done, (std::vector<std::string>{"removed .out.partial." + h + "." + d + ".old"}));
  EXPECT_EQ(testing::Slurp(Path("out/meta.yaml")), "previous");
}

// A process with the cleanup installed removes what it registered when SIGTERM ends it, signals
// its registered children, and dies of the signal.
TEST_F(CleanupTest, ASignalRemovesWhatWasRegisteredAndEndsTheProcess) {
  const std::string tmp = Path("staged"), ready = Path("ready");
  fs::create_directories(tmp);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InstallSignalCleanup();
    RegisterTemporaryPath(tmp);
    const pid_t grandchild = fork();
    if (grandchild == 0) {  // a program of its own, as gvo's children are (exec resets the handlers)
      execlp("sleep", "sleep", "60", static_cast<char*>(nullptr));
      _exit(127);
    }
    RegisterChild(grandchild);
    FILE* f = std::fopen(ready.c_str(), "w");
    std::fprintf(f, "%d", static_cast<int>(grandchild));
    std::fclose(f);
    for (;;) pause();
  }
  for (int i = 0; i < 500 && !fs::exists(ready); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const pid_t grandchild = static_cast<pid_t>(std::stol(testing::Slurp(ready)));
  ASSERT_EQ(kill(child, SIGTERM), 0);
  int st = 0;
  ASSERT_EQ(waitpid(child, &st, 0), child);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << st;
  EXPECT_FALSE(fs::exists(tmp));
  bool gone = false;
  for (int i = 0; i < 300 && !gone; ++i) {
    gone = !ProcessAlive(grandchild);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(gone) << "the registered child " << grandchild << " was not signalled";
}

// A real `gvo run` ended by SIGTERM while it simulates leaves no temporary folder; one left by
// a process that no longer runs is removed by the next run on that output, which says so.
TEST_F(CleanupTest, AKilledGvoRunLeavesNothingAndTheNextRunRemovesWhatOthersLeft) {
  const std::string gvo = std::string(GVO_BINARY_DIR) + "/bin/gvo";
  const std::string scenario = Write("s.yaml",
                                     "name: s\npath: {waypoints: [[0, 0], [60, 0], [60, 40], [10, 40]], speed_mps: 1.0}\n"
                                     "gnss: {constellations: [gps]}\nestimators: [spp]\n");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    execl(gvo.c_str(), gvo.c_str(), "run", scenario.c_str(), "--out", Path("out").c_str(), "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // wait for its staged folder, then end it
  const std::string staged = Path(TemporaryName("out").substr(0, TemporaryName("out").rfind('.')) + "." +
                                  std::to_string(child));
  for (int i = 0; i < 1000 && !fs::exists(staged); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(staged)) << staged;
  ASSERT_EQ(kill(child, SIGTERM), 0);
  int st = 0;
  ASSERT_EQ(waitpid(child, &st, 0), child);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << st;
  EXPECT_FALSE(fs::exists(staged));
  EXPECT_FALSE(fs::exists(Path("out")));
  // a folder of a process that died without its cleanup (kill -9)
  const pid_t dead = DeadPid();
  const std::string left = ".out.partial." + HostName() + "." + std::to_string(dead);
  Write(left + "/dataset/truth.csv", "half");
  const std::string cmd = gvo + " run " + scenario + " --out " + Path("out") + " --quiet 2> " + Path("err.txt");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_FALSE(fs::exists(Path(left)));
  EXPECT_TRUE(fs::exists(Path("out/run.json")));
  EXPECT_NE(testing::Slurp(Path("err.txt")).find("removed " + left + ", left by a process that no longer runs"),
            std::string::npos)
      << testing::Slurp(Path("err.txt"));
}

}  // namespace
}  // namespace gvo
