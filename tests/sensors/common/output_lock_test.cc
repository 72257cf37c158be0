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

// A process that opened the file before the holder removed it gets a lock on a file that no
// longer has the name; the taker must see that and lock the new file instead.
TEST_F(OutputLockTest, ALockOnARemovedFileDoesNotCount) {
  const std::string file = Path(".run.lock");
  const int stale = open(file.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(stale, 0);
  ASSERT_EQ(flock(stale, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(unlink(file.c_str()), 0);  // as a holder's release does
  OutputLock lock(Path("run"));         // the name is free: granted
  EXPECT_TRUE(fs::exists(file));
  close(stale);
}

TEST_F(OutputLockTest, AChildThatInheritedTheLockHoldsItAfterItsParentDied) {
  const std::string out = Path("run");
  // what a runner killed with SIGKILL leaves: its jobs go on, holding the open file
  auto* lock = new OutputLock(out);  // never destroyed: a killed process runs no destructor
  const std::string file = lock->path();
  pid_t child = 0;
  char sleep_arg[] = "sleep", secs[] = "30";
  char* argv[] = {sleep_arg, secs, nullptr};
  ASSERT_EQ(posix_spawnp(&child, "sleep", nullptr, nullptr, argv, environ), 0);
  // the parent's death: the kernel closes its descriptors, and nothing else
  int closed = 0;
  for (const auto& e : fs::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    if (fs::read_symlink(e.path(), ec).string() == file) {
      closed += close(std::stoi(e.path().filename().string())) == 0;
    }
  }
  ASSERT_EQ(closed, 1);
  EXPECT_THROW(OutputLock again(out), InputError) << "the child's inherited lock was not seen";
  kill(child, SIGKILL);
  int st = 0;
  waitpid(child, &st, 0);
  OutputLock after(out);  // the last holder is gone
  EXPECT_TRUE(fs::exists(after.path()));
}

}  // namespace
}  // namespace gvo
