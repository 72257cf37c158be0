#include "sensors/common/cleanup.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

extern char** environ;

namespace gvo {

namespace fs = std::filesystem;

namespace {

std::mutex& Mutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& Paths() {
  static std::set<std::string> p;
  return p;
}
std::set<pid_t>& Children() {
  static std::set<pid_t> c;
  return c;
}
std::set<std::vector<std::string>>& Commands() {
  static std::set<std::vector<std::string>> c;
  return c;
}

// Runs a command to its end, 10 s at most (stdin, stdout and stderr at /dev/null).
void RunBriefly(const std::vector<std::string>& argv) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  for (int fd : {0, 1, 2}) posix_spawn_file_actions_addopen(&fa, fd, "/dev/null", fd == 0 ? O_RDONLY : O_WRONLY, 0);
  std::vector<char*> a;
  for (const auto& w : argv) a.push_back(const_cast<char*>(w.c_str()));
  a.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return;
  for (int i = 0; i < 100; ++i) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) != 0) return;
    usleep(100000);
  }
  kill(pid, SIGKILL);
}
int g_pipe[2] = {-1, -1};

extern "C" void OnSignal(int sig) {
  const unsigned char b = static_cast<unsigned char>(sig);
  const int saved = errno;
  if (g_pipe[1] >= 0) (void)!write(g_pipe[1], &b, 1);
  errno = saved;
}

void Watch() {
  unsigned char b = 0;
  while (read(g_pipe[0], &b, 1) != 1) {
    if (errno != EINTR) return;
  }
  const int sig = b;
  {
    std::lock_guard<std::mutex> lock(Mutex());
    for (const auto& c : Commands()) RunBriefly(c);  // e.g. scancel of a Slurm array
    for (pid_t c : Children()) kill(c, SIGTERM);
    std::error_code ec;
    for (const auto& p : Paths()) fs::remove_all(p, ec);
    Paths().clear();
  }
  std::signal(sig, SIG_DFL);
  raise(sig);
  _exit(128 + sig);
}

}  // namespace

void InstallSignalCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (pipe(g_pipe) != 0) return;
    std::thread(Watch).detach();
    struct sigaction sa {};
    sa.sa_handler = OnSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
  });
}

void RegisterTemporaryPath(const std::string& path) {
  std::lock_guard<std::mutex> lock(Mutex());
  Paths().insert(path);
}
void UnregisterTemporaryPath(const std::string& path) {
  std::lock_guard<std::mutex> lock(Mutex());
  Paths().erase(path);
}
void RegisterChild(pid_t pid) {
  std::lock_guard<std::mutex> lock(Mutex());
  Children().insert(pid);
}
void UnregisterChild(pid_t pid) {
  std::lock_guard<std::mutex> lock(Mutex());
  Children().erase(pid);
}
void RegisterSignalCommand(const std::vector<std::string>& argv) {
  std::lock_guard<std::mutex> lock(Mutex());
  Commands().insert(argv);
}
void UnregisterSignalCommand(const std::vector<std::string>& argv) {
  std::lock_guard<std::mutex> lock(Mutex());
  Commands().erase(argv);
}

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0 || buf[0] == '\0') return "localhost";
  std::string h(buf);
  for (char& c : h)
    if (c == '/' || c == '.') c = '_';  // one path component; the pid is the last dot's
  return h;
}

std::string TemporaryName(const std::string& leaf) {
  return "." + leaf + ".partial." + HostName() + "." + std::to_string(::getpid());
}

bool ParseTemporaryName(const std::string& name, const std::string& leaf, std::string* host, pid_t* pid) {
  const std::string prefix = "." + leaf + ".partial.";
  if (name.rfind(prefix, 0) != 0) return false;
  const std::string rest = name.substr(prefix.size());
  const size_t dot = rest.rfind('.');
  const std::string digits = dot == std::string::npos ? rest : rest.substr(dot + 1);
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return false;
  *host = dot == std::string::npos ? HostName() : rest.substr(0, dot);
  if (host->empty()) return false;
  *pid = static_cast<pid_t>(std::stol(digits));
  return *pid > 0;
}

bool ProcessAlive(pid_t pid) { return kill(pid, 0) == 0 || errno == EPERM; }

std::vector<std::string> RemoveStaleTemporaries(const std::string& parent, const std::string& leaf) {
  std::vector<std::string> removed;
  std::error_code ec;
  const std::string here = HostName();
  std::vector<fs::path> entries;
  for (fs::directory_iterator it(parent.empty() ? "." : parent, ec), end; !ec && it != end; it.increment(ec))
    entries.push_back(it->path());
  for (const fs::path& path : entries) {
    const std::string name = path.filename().string();
    const bool old = name.size() > 4 && name.compare(name.size() - 4, 4, ".old") == 0;
    const std::string owner = old ? name.substr(0, name.size() - 4) : name;
    std::string host;
    pid_t pid = 0;
    if (!ParseTemporaryName(owner, leaf, &host, &pid) || host != here || pid == ::getpid() || ProcessAlive(pid)) continue;
    std::error_code rec;
    const fs::path target = fs::path(parent.empty() ? "." : parent) / leaf;
    if (old && !fs::exists(target, rec)) {
      fs::rename(path, target, rec);
      if (!rec) removed.push_back("restored " + name);
      continue;
    }
    fs::remove_all(path, rec);
    if (!rec) removed.push_back("removed " + name);
  }
  return removed;
}

}  // namespace gvo
