// sensors/common/output_lock.h: one holder at a time, the holder named to the one refused, the
// file gone on release, a file left by a dead process taken over, and the lock held on by a
// child process that inherited it (flock(2): the lock belongs to the open file description).
#include "sensors/common/output_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "tests/testing/scratch.h"

extern char** environ;

namespace gvo {
namespace {

namespace fs = std::filesystem;

class OutputLockTest : public testing::ScratchDirTest {};

TEST_F(OutputLockTest, TheLockFileLiesBesideTheOutput) {
  const std::string d = Path("out");
  EXPECT_EQ(OutputLockPath(d + "/run"), d + "/.run.lock");
  EXPECT_EQ(OutputLockPath(d + "/run/"), d + "/.run.lock");
  EXPECT_EQ(OutputLockPath(d + "/x/../run"), d + "/.run.lock");
}

TEST_F(OutputLockTest, ASecondTakerIsRefusedWithTheHolderNamed) {
  const std::string out = Path("sweep");
  auto first = std::make_unique<OutputLock>(out);
  EXPECT_TRUE(fs::exists(first->path()));
  try {
    OutputLock second(out);
    FAIL() << "the second lock was granted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(out + ": in use by another gvo (pid " + std::to_string(getpid()) + " on "), std::string::npos) << m;
    EXPECT_NE(m.find("choose another --out"), std::string::npos) << m;
  }
  // another output is free meanwhile
  OutputLock other(Path("sweep2"));
  first.reset();
  EXPECT_FALSE(fs::exists(Path(".sweep.lock"))) << "the lock file stays after release";
  OutputLock again(out);  // free again
  EXPECT_TRUE(fs::exists(again.path()));
}

TEST_F(OutputLockTest, AFileLeftByADeadProcessIsTakenOver) {
  const std::string file = Path(".run.lock");
  std::ofstream(file) << "pid 1 on elsewhere, since 2020-01-01T00:00:00Z\n";
  OutputLock lock(Path("run"));
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("pid " + std::to_string(getpid()) + " on ", 0), 0u) << line;
}

// A lock on a file that no longer has the name (what a process that opened the file just before
// its holder released it holds) does not hold the output.
TEST_F(OutputLockTest, ALockOnAnUnlinkedFileDoesNotHoldTheName) {
  const std::string file = Path(".run.lock");
  const int stale = open(file.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(stale, 0);
  ASSERT_EQ(flock(stale, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(unlink(file.c_str()), 0);  // as a holder's release does
  OutputLock lock(Path("run"));         // the name is free: granted
  EXPECT_TRUE(fs::exists(file));
  close(stale);
}

// A sleeping child; killed and reaped when the guard goes, whatever the test's outcome.
struct Child {
  pid_t pid = 0;
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      int st = 0;
      waitpid(pid, &st, 0);
    }
  }
};

void SpawnSleep(Child* c, bool hand_locks) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (hand_locks)
    for (int fd : HeldOutputLockFds()) posix_spawn_file_actions_adddup2(&fa, fd, fd);
  char sleep_arg[] = "sleep", secs[] = "30";
  char* argv[] = {sleep_arg, secs, nullptr};
  ASSERT_EQ(posix_spawnp(&c->pid, "sleep", &fa, nullptr, argv, environ), 0);
  posix_spawn_file_actions_destroy(&fa);
}

// The parent's death: the kernel closes its descriptors, and nothing else.
int CloseDescriptorsOf(const std::string& file) {
  int closed = 0;
  for (const auto& e : fs::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    if (fs::read_symlink(e.path(), ec).string() == file) closed += close(std::stoi(e.path().filename().string())) == 0;
  }
  return closed;
}

// What a runner killed with SIGKILL leaves: the jobs it handed the lock to run on, holding it.
TEST_F(OutputLockTest, AChildHandedTheLockHoldsItAfterItsParentDied) {
  const std::string out = Path("run");
  auto* lock = new OutputLock(out);  // never destroyed: a killed process runs no destructor
  ASSERT_FALSE(HeldOutputLockFds().empty());
  Child child;
  SpawnSleep(&child, true);
  ASSERT_EQ(CloseDescriptorsOf(lock->path()), 1);
  EXPECT_THROW(OutputLock again(out), InputError) << "the child's lock was not seen";
  kill(child.pid, SIGKILL);
  int st = 0;
  waitpid(child.pid, &st, 0);
  child.pid = 0;
  OutputLock after(out);  // the last holder is gone
  EXPECT_TRUE(fs::exists(after.path()));
}

// Any other child (a user's estimator, a helper it leaves behind) does not inherit the lock.
TEST_F(OutputLockTest, AChildNotHandedTheLockDoesNotHoldIt) {
  const std::string out = Path("run");
  auto* lock = new OutputLock(out);
  Child child;
  SpawnSleep(&child, false);
  ASSERT_EQ(CloseDescriptorsOf(lock->path()), 1);
  OutputLock again(out);  // granted: the child holds nothing
  EXPECT_TRUE(fs::exists(again.path()));
}

}  // namespace
}  // namespace gvo
