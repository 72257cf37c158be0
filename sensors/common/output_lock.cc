#include "sensors/common/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

#include "sensors/common/cleanup.h"
#include "sensors/common/error.h"

namespace gvo {

namespace fs = std::filesystem;

std::string OutputLockPath(const std::string& dir) {
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  const fs::path p = fs::absolute(d.empty() ? fs::path(".") : fs::path(d)).lexically_normal();
  std::string leaf = p.filename().string();
  if (leaf.empty()) leaf = p.parent_path().filename().string();  // "a/b/." normalised to "a/b/"
  const fs::path parent = p.filename().empty() ? p.parent_path().parent_path() : p.parent_path();
  return (parent / ("." + leaf + ".lock")).string();
}

namespace {

// What the holder wrote into the file: "pid N on HOST (since ...)", or "" if it wrote nothing yet.
std::string Holder(int fd) {
  char buf[256] = {0};
  const ssize_t n = pread(fd, buf, sizeof(buf) - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

std::mutex& HeldMutex() {
  static std::mutex m;
  return m;
}
std::set<int>& Held() {
  static std::set<int> h;
  return h;
}

}  // namespace

std::vector<int> HeldOutputLockFds() {
  std::lock_guard<std::mutex> guard(HeldMutex());
  return std::vector<int>(Held().begin(), Held().end());
}

OutputLock::OutputLock(const std::string& dir) : path_(OutputLockPath(dir)) {
  std::error_code ec;
  fs::create_directories(fs::path(path_).parent_path(), ec);  // an error shows at open()
  for (int attempt = 0; attempt < 100; ++attempt) {
    // close-on-exec: only the jobs that the runners hand it to hold the lock (HeldOutputLockFds);
    // a file another user left may be read-only to us, and flock works on a read-only file too
    int fd = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0 && errno == EACCES) fd = open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
      throw std::runtime_error(path_ + ": cannot make the lock file of " + dir + " (" + std::strerror(errno) + ")");
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string who = Holder(fd);
      close(fd);
      if (err == EWOULDBLOCK)
        throw InputError(dir + ": in use by another gvo (" + (who.empty() ? "starting" : who) +
                         "; lock " + path_ + "); wait for it to end or choose another --out");
      throw std::runtime_error(path_ + ": cannot lock (" + std::strerror(err) + ")");
    }
    // the holder before us may have removed the file after we opened it: then it is not the lock
    struct stat held {}, named {};
    if (fstat(fd, &held) == 0 && stat(path_.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev) {
      char since[64];
      const std::time_t now = std::time(nullptr);
      std::tm utc{};
      gmtime_r(&now, &utc);
      std::strftime(since, sizeof(since), "%Y-%m-%dT%H:%M:%SZ", &utc);
      const std::string who = "pid " + std::to_string(getpid()) + " on " + HostName() + ", since " + since + "\n";
      if (ftruncate(fd, 0) != 0 || pwrite(fd, who.data(), who.size(), 0) != static_cast<ssize_t>(who.size())) {
        // the holder's name is a courtesy to the next process; the lock holds without it
      }
      fd_ = fd;
      std::lock_guard<std::mutex> guard(HeldMutex());
      Held().insert(fd_);
      return;
    }
    close(fd);
  }
  throw std::runtime_error(path_ + ": the lock file kept changing under this process; giving up");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  {
    std::lock_guard<std::mutex> guard(HeldMutex());
    Held().erase(fd_);
  }
  unlink(path_.c_str());  // while still locked: a process that opened it before checks and retries
  close(fd_);
}

}  // namespace gvo
