#include "tools/batch/runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sensors/common/atomic_file.h"
#include "sensors/common/cleanup.h"
#include "sensors/common/error.h"

extern char** environ;

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

int HardwareJobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

bool RunnerOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (runner != "pool" && runner != "parallel" && runner != "slurm")
    return fail("--runner: expected pool, parallel or slurm, got '" + runner + "'");
  if (jobs < 0 || jobs > 4096) return fail("-j: expected 0 (every core) to 4096");
  if (emit_only && runner == "pool") return fail("--emit-only: needs --runner parallel or slurm");
  return true;
}

namespace {

std::string SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot resolve /proc/self/exe: " + ec.message());
  return p.string();
}

// Spawns argv with stdin from `in` and stdout+stderr to `log`; returns the pid.
pid_t Spawn(const std::vector<std::string>& argv, const std::string& in, const std::string& log, bool search_path) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, in.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> a;
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  pid_t pid = 0;
  const int rc = search_path ? posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ)
                             : posix_spawn(&pid, a[0], &fa, nullptr, a.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  RegisterChild(pid);  // signalled if a signal ends this process (sensors/common/cleanup.h)
  return pid;
}

int WaitFor(pid_t pid) {
  int st = 0;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  UnregisterChild(pid);
  return st;
}

bool OnPath(const std::string& tool) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && access((dir + "/" + tool).c_str(), X_OK) == 0) return true;
  return false;
}

void Progress(const RunnerOptions& opt, size_t done, size_t n) {
  if (!opt.quiet) std::fprintf(stderr, "gvo: jobs %zu/%zu done\n", done, n);
}

}  // namespace

RunnerReport RunJobs(const std::vector<Job>& jobs, const std::string& work_dir, const RunnerOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError(why);
  for (const auto& j : jobs)
    if (!j.IsValid(&why)) throw InputError(why);
  const std::string exe = opt.gvo_exe.empty() ? SelfExe() : fs::absolute(opt.gvo_exe).string();
  const int n_par = opt.jobs > 0 ? opt.jobs : HardwareJobs();
  MakeDirectories(work_dir);
  const std::string work = fs::absolute(work_dir).string();
  // the job list in both forms, and clean job folders
  std::string lines;
  for (const auto& j : jobs) {
    MakeDirectories(j.out);
    std::error_code ec;
    fs::remove(j.out + "/result.json", ec);
    lines += JobCommandLine(exe, j) + "\n";
  }
  WriteFileAtomically(work + "/jobs.txt", lines);
  WriteFileAtomically(work + "/jobs.json", JobManifestJson(jobs).dump(2) + "\n");
  RunnerReport rep;
  const auto t0 = Clock::now();
  if (opt.runner == "pool") {
    std::map<pid_t, size_t> running;
    size_t next = 0, done = 0;
    while (next < jobs.size() || !running.empty()) {
      while (next < jobs.size() && running.size() < static_cast<size_t>(n_par)) {
        std::vector<std::string> argv = {exe};
        for (const auto& a : JobArgs(jobs[next])) argv.push_back(a);
        running[Spawn(argv, "/dev/null", jobs[next].out + "/job.log", false)] = next;
        ++next;
        ++rep.launched;
      }
      int st = 0;
      const pid_t pid = waitpid(-1, &st, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
      }
      UnregisterChild(pid);
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      if (WIFSIGNALED(st)) {
        // a crash leaves no result.json; say how it ended where GatherResults looks
        FILE* f = std::fopen((jobs[it->second].out + "/job.log").c_str(), "a");
        if (f) {
          std::fprintf(f, "gvo: the job was killed by signal %d (%s)\n", WTERMSIG(st), strsignal(WTERMSIG(st)));
          std::fclose(f);
        }
      }
      running.erase(it);
      Progress(opt, ++done, jobs.size());
    }
  } else if (opt.runner == "parallel") {
    if (opt.emit_only) {
      rep.note = "emitted " + work + "/jobs.txt (run: parallel --joblog " + work + "/joblog.tsv -j N < " + work +
                 "/jobs.txt)";
    } else {
      if (!OnPath("parallel")) throw std::runtime_error("GNU parallel is not installed (Debian package 'parallel')");
      std::vector<std::string> argv = {"parallel", "--joblog", work + "/joblog.tsv", "-j", std::to_string(n_par)};
      for (const auto& a : opt.parallel_args) argv.push_back(a);
      const int st = WaitFor(Spawn(argv, work + "/jobs.txt", work + "/parallel.log", true));
      rep.launched = jobs.size();
      // parallel exits with the number of failed jobs (1-100), 101 for more, 255 for its own errors
      if (!WIFEXITED(st) || WEXITSTATUS(st) == 255)
        throw std::runtime_error("GNU parallel failed; see " + work + "/parallel.log");
    }
  } else {  // slurm
    std::ostringstream sb;
    sb << "#!/bin/bash\n"
       << "# A Slurm job array of " << jobs.size() << " gvo jobs: task k runs line k of jobs.txt\n"
       << "# (written by gvo; docs/scale_out.md). Submit: sbatch " << work << "/sweep.sbatch\n"
       << "# then collect: gvo gather " << work << "\n"
       << "#SBATCH --job-name=gvo-sweep\n"
       << "#SBATCH --array=1-" << jobs.size() << "\n"
       << "#SBATCH --ntasks=1\n"
       << "#SBATCH --cpus-per-task=1\n"
       << "#SBATCH --output=" << work << "/slurm/%A_%a.out\n";
    for (const auto& a : opt.sbatch_args) sb << "#SBATCH " << a << "\n";
    sb << "set -eu\n"
       << "line=$(sed -n \"${SLURM_ARRAY_TASK_ID}p\" " << ShellQuote(work + "/jobs.txt") << ")\n"
       << "exec /bin/bash -c \"$line\"\n";
    MakeDirectories(work + "/slurm");
    WriteFileAtomically(work + "/sweep.sbatch", sb.str());
    fs::permissions(work + "/sweep.sbatch", fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
    if (opt.emit_only) {
      rep.note = "emitted " + work + "/jobs.txt and " + work + "/sweep.sbatch (sbatch it, then gvo gather " + work + ")";
    } else {
      if (!OnPath("sbatch")) throw std::runtime_error("sbatch is not installed (Debian package 'slurm-wlm')");
      const int st = WaitFor(Spawn({"sbatch", "--wait", work + "/sweep.sbatch"}, "/dev/null", work + "/sbatch.log", true));
      rep.launched = jobs.size();
      // sbatch --wait exits non-zero when any task failed: the results say which
      if (!WIFEXITED(st)) throw std::runtime_error("sbatch failed; see " + work + "/sbatch.log");
    }
  }
  rep.wall_s = Since(t0);
  return rep;
}

}  // namespace gvo::tools
