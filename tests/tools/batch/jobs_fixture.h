// The fixture of the batch tests (jobs, runner, runner_faults, slurm): the gvo binary, a tiny
// scenario and the jobs of it, and the processes of the tests that start and interrupt gvo.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/scratch.h"
#include "tools/batch/runner.h"

extern char** environ;

namespace gvo::tools {

const std::string kGvo = std::string(GVO_BINARY_DIR) + "/bin/gvo";

// A 20 s kinematic drive: a job takes a fraction of a second.
const char* const kTiny =
    "name: tiny\nseed: 3\nvehicle: {dynamics: kinematic}\n"
    "path: {waypoints: [[0, 0], [20, 0], [20, 10]], speed_mps: 1.5, start_wait_s: 2}\n"
    "gnss: {constellations: [gps]}\nevaluation: {segment_lengths_m: [10]}\nestimators: [doppler, tdcp]\n";

class JobsTest : public testing::ScratchDirTest {
 protected:
  std::vector<Job> Jobs(const std::string& root, const std::string& scenario, std::vector<uint64_t> seeds) {
    std::vector<Job> jobs;
    for (uint64_t s : seeds) {
      Job j;
      j.scenario = scenario;
      j.seed = s;
      j.out = Path(root + "/seed_" + std::to_string(s));
      jobs.push_back(j);
    }
    return jobs;
  }
  RunnerOptions Runner(const std::string& kind) {
    RunnerOptions o;
    o.runner = kind;
    o.gvo_exe = kGvo;
    o.jobs = 2;
    o.quiet = true;
    return o;
  }
};

// Starts `ENV gvo ARGS` through /bin/sh (which execs gvo: the pid is gvo's), output to LOG.
inline pid_t StartGvo(const std::string& env, const std::string& args, const std::string& log) {
  const std::string cmd = "exec env " + env + " " + ShellQuote(kGvo) + " " + args + " < /dev/null > " +
                          ShellQuote(log) + " 2>&1";
  char sh[] = "/bin/sh", c[] = "-c";
  std::vector<char> text(cmd.begin(), cmd.end());
  text.push_back('\0');
  char* argv[] = {sh, c, text.data(), nullptr};
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv, environ), 0);
  return pid;
}
// Waits for a process of ours; its exit status, or 128 + signal.
inline int WaitProcess(pid_t pid) {
  int st = 0;
  if (waitpid(pid, &st, 0) != pid) return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}
// The pids of running processes whose command line holds `needle` (and not of a shell).
inline std::vector<pid_t> ProcessesWith(const std::string& needle) {
  std::vector<pid_t> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    std::string cmd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmd.find(needle) != std::string::npos && cmd.rfind("/bin/sh", 0) != 0) out.push_back(std::stoi(name));
  }
  return out;
}
template <typename F>
bool WaitUntil(F done, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

}  // namespace gvo::tools
