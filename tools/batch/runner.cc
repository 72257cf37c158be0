#include "tools/batch/runner.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
#include "sensors/common/output_lock.h"
#include "tools/io/csv.h"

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
  if (retries < 0 || retries > 100) return fail("--retries: expected 0 to 100");
  if (max_failures < -1) return fail("--max-failures: expected a number of jobs >= 0");
  if (emit_only && (retries > 0 || max_failures >= 0))
    return fail("--retries and --max-failures: not with --emit-only (nothing runs; gvo gather reports the failures)");
  if (array_tasks < 1 || array_tasks > 1000000) return fail("--array-tasks: expected 1 to 1000000");
  if (array_tasks != 1000 && runner != "slurm") return fail("--array-tasks: goes with --runner slurm");
  if (max_failures >= 0 && runner == "slurm")
    return fail("--max-failures: not with --runner slurm (the array runs whole; its failures are counted after)");
  return true;
}

namespace {

// Spawns argv with stdin from `in` and stdout+stderr to `log`; returns the pid. With hold_lock the
// child inherits the output locks this process holds (sensors/common/output_lock.h), so the
// output stays locked while it runs, even if this process dies.
pid_t Spawn(const std::vector<std::string>& argv, const std::string& in, const std::string& log, bool search_path,
            bool hold_lock) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, in.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // dup2 of a descriptor onto itself clears its close-on-exec flag in the child (POSIX 2008, glibc 2.29)
  if (hold_lock)
    for (int fd : HeldOutputLockFds()) posix_spawn_file_actions_adddup2(&fa, fd, fd);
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

bool OnPath(const std::string& tool) { return !FindProgram(tool).empty(); }

// A progress line on a terminal (rewritten in place), nothing in CI or into a file: the summary
// line after the sweep says what happened.
void Progress(const RunnerOptions& opt, size_t done, size_t n) {
  static const bool tty = isatty(STDERR_FILENO) && std::getenv("CI") == nullptr;
  if (opt.quiet || !tty) return;
  std::fprintf(stderr, "\rgvo: jobs %zu/%zu done", done, n);
  if (done == n) std::fprintf(stderr, "\n");
}

// A job that did not give its figures: no result, a failed one, or one of the scenario's own
// estimators failed in it (its other figures are kept, but the job is not done).
bool Failed(const JobOutcome& o) { return !o.ok || !o.result.estimator_failures.empty(); }

// Why a job counts as failed, in one line.
std::string FailureOf(const JobOutcome& o) {
  if (!o.ok) return o.failure;
  std::string w = "its own estimators failed:";
  for (const auto& [label, why] : o.result.estimator_failures) w += " " + label + " (" + why.substr(0, 200) + ")";
  return w;
}

// What a failed job's outcome says about running it again: a bad input (status 2) fails the same
// way every time; a crash, a kill, a lost node, an unreadable result, an internal error or a
// failed own estimator (a time limit) may not.
bool Retryable(const JobOutcome& o) { return Failed(o) && o.result.status != 2; }

// The result.json of an earlier run that this run can keep: complete (it parses), a success with
// every estimator's figures, of this job, and with the job hash of this build and these inputs.
// Otherwise says why not ("" when there is none).
bool Reusable(const Job& job, const std::string& hash, std::string* why_not) {
  const std::string path = job.out + "/result.json";
  std::error_code ec;
  why_not->clear();
  if (!fs::exists(path, ec)) return false;
  const JobOutcome o = GatherResults({job}).front();
  if (Failed(o)) {
    *why_not = FailureOf(o);
    if (why_not->rfind(path, 0) != 0) *why_not = path + ": " + *why_not;  // a parse error names it
  } else if (o.result.job_hash != hash)
    *why_not = path + ": its job hash differs (the build, the scenario, a file it names or the params changed)";
  else
    return true;
  return false;
}

void AppendLine(const std::string& path, const std::string& line) {
  FILE* f = std::fopen(path.c_str(), "a");
  if (!f) return;
  std::fprintf(f, "%s\n", line.c_str());
  std::fclose(f);
}

// The pool: `n_par` `gvo job` processes at a time. It stops launching once more than `budget`
// jobs failed for good (budget < 0: no bound) and says so in *stopped. If it cannot go on (a
// spawn or a wait fails), it stops the jobs it started before it throws: none runs on unwaited.
void RunPool(const std::vector<Job>& jobs, const std::string& exe, const RunnerOptions& opt, bool retry_left,
             long budget, RunnerReport* rep, bool* stopped) {
  const int n_par = opt.jobs > 0 ? opt.jobs : HardwareJobs();
  std::map<pid_t, size_t> running;
  size_t next = 0, done = 0;
  long failed = 0;
  try {
    while ((next < jobs.size() && !*stopped) || !running.empty()) {
      while (!*stopped && next < jobs.size() && running.size() < static_cast<size_t>(n_par)) {
        std::vector<std::string> argv = {exe};
        for (const auto& a : JobArgs(jobs[next])) argv.push_back(a);
        running[Spawn(argv, "/dev/null", jobs[next].out + "/job.log", false, true)] = next;
        ++next;
        ++rep->launched;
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
      const Job& job = jobs[it->second];
      // a crash leaves no result.json; say how it ended where GatherResults looks
      if (WIFSIGNALED(st))
        AppendLine(job.out + "/job.log", "gvo: the job was killed by signal " + std::to_string(WTERMSIG(st)) + " (" +
                                             strsignal(WTERMSIG(st)) + ")");
      running.erase(it);
      Progress(opt, ++done, jobs.size());
      if (budget >= 0) {
        const JobOutcome o = GatherResults({job}).front();
        if (Failed(o) && !(retry_left && Retryable(o)) && ++failed > budget) *stopped = true;
      }
    }
  } catch (...) {
    for (const auto& r : running) kill(r.first, SIGTERM);
    for (const auto& r : running) {
      int st = 0;
      while (waitpid(r.first, &st, 0) < 0 && errno == EINTR) {
      }
      UnregisterChild(r.first);
    }
    throw;
  }
}

// GNU parallel over jobs.txt. Its own bound (--halt) only when no retry is left: a failure that
// will be retried must not stop the sweep.
void RunParallel(const std::vector<Job>& jobs, const std::string& work, const RunnerOptions& opt, bool retry_left,
                 long budget, RunnerReport* rep, bool* stopped) {
  if (!OnPath("parallel")) throw std::runtime_error("GNU parallel is not installed (Debian package 'parallel')");
  const int n_par = opt.jobs > 0 ? opt.jobs : HardwareJobs();
  std::vector<std::string> argv = {"parallel", "--joblog", work + "/joblog.tsv", "-j", std::to_string(n_par)};
  // it starts no new job once that many failed, and waits for the running ones
  if (budget >= 0 && !retry_left) argv.insert(argv.end(), {"--halt", "soon,fail=" + std::to_string(budget + 1)});
  for (const auto& a : opt.parallel_args) argv.push_back(a);
  const int st = WaitFor(Spawn(argv, work + "/jobs.txt", work + "/parallel.log", true, true));
  // parallel exits with the number of failed jobs (1-100), 101 for more, 255 for its own errors
  if (!WIFEXITED(st) || WEXITSTATUS(st) == 255)
    throw std::runtime_error("GNU parallel failed; see " + work + "/parallel.log");
  // what started is what has a log (the round's logs were removed before it)
  for (const auto& j : jobs) {
    std::error_code ec;
    if (fs::exists(j.out + "/job.log", ec)) ++rep->launched;
    else if (budget >= 0) *stopped = true;
  }
}

// The Slurm array script: at most opt.array_tasks tasks (1000 by default: Slurm's default
// MaxArraySize is 1001), task k running lines k, k + tasks, k + 2 tasks, ... of jobs.txt.
std::string SlurmScript(size_t n_jobs, const std::string& work, const RunnerOptions& opt) {
  const size_t tasks = std::min(n_jobs, static_cast<size_t>(opt.array_tasks));
  std::ostringstream sb;
  sb << "#!/bin/bash\n"
     << "# A Slurm job array of " << n_jobs << " gvo jobs in " << tasks << " tasks: task k runs lines k, k+" << tasks
     << ", ... of jobs.txt\n"
     << "# (written by gvo; docs/scale_out.md). Submit: sbatch " << work << "/sweep.sbatch\n"
     << "# then collect: gvo gather " << work << "\n"
     << "#SBATCH --job-name=gvo-sweep\n"
     << "#SBATCH --array=1-" << tasks << (opt.jobs > 0 ? "%" + std::to_string(opt.jobs) : std::string()) << "\n"
     << "#SBATCH --ntasks=1\n"
     << "#SBATCH --cpus-per-task=1\n"
     << "#SBATCH --requeue\n"
     << "#SBATCH --output=" << work << "/slurm/%A_%a.out\n";
  for (const auto& a : opt.sbatch_args) sb << "#SBATCH " << a << "\n";
  sb << "set -u\n"
     << "status=0\n"
     << "for ((k = SLURM_ARRAY_TASK_ID; k <= " << n_jobs << "; k += " << tasks << ")); do\n"
     << "  # a job list the node cannot read is this task's failure, not an empty success\n"
     << "  line=$(sed -n \"${k}p\" " << ShellQuote(work + "/jobs.txt") << ") && [ -n \"$line\" ] || {\n"
     << "    echo \"gvo: line $k of " << work << "/jobs.txt is not readable here\" >&2; status=1; continue; }\n"
     << "  /bin/bash -c \"$line\" || status=$?\n"
     << "done\n"
     << "exit $status\n";
  return sb.str();
}

// Submits the array and waits for it: sbatch --parsable gives the job id at once; a signal that
// ends gvo meanwhile cancels the array (scancel), so no task runs on without its runner.
void RunSlurm(const std::vector<Job>& jobs, const std::string& work, const RunnerOptions& opt, RunnerReport* rep) {
  MakeDirectories(work + "/slurm");
  WriteFileAtomically(work + "/sweep.sbatch", SlurmScript(jobs.size(), work, opt));
  fs::permissions(work + "/sweep.sbatch", fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  if (opt.emit_only) return;
  for (const char* tool : {"sbatch", "squeue"})
    if (!OnPath(tool)) throw std::runtime_error(std::string(tool) + " is not installed (Debian package 'slurm-wlm')");
  const std::string log = work + "/sbatch.log";
  const int st = WaitFor(Spawn({"sbatch", "--parsable", work + "/sweep.sbatch"}, "/dev/null", log, true, false));
  std::string id = ReadFileOrThrow(log);
  id = id.substr(0, id.find_first_of(";\n"));
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("sbatch could not submit the array; see " + log);
  RegisterSignalCommand({"scancel", id});
  // until no task of the array is pending or running (squeue lists none)
  int errors = 0;
  for (;;) {
    const std::string q = work + "/squeue.log";
    const int qs = WaitFor(Spawn({"squeue", "-h", "-j", id, "-o", "%i"}, "/dev/null", q, true, false));
    const std::string listed = ReadFileOrThrow(q);
    if (WIFEXITED(qs) && WEXITSTATUS(qs) == 0) {
      errors = 0;
      if (Trim(listed).empty()) break;
    } else if (listed.find("Invalid job id") != std::string::npos) {
      break;  // ended and already purged by the controller (a short MinJobAge)
    } else if (++errors > 30) {
      UnregisterSignalCommand({"scancel", id});
      throw std::runtime_error("squeue keeps failing for array " + id + "; see " + q);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  UnregisterSignalCommand({"scancel", id});
  for (const auto& j : jobs) {
    std::error_code ec;
    rep->launched += fs::exists(j.out + "/job.log", ec);
  }
}

// One round of the pending jobs through the runner.
void RunRound(const std::vector<Job>& jobs, const std::string& work, const std::string& exe, const RunnerOptions& opt,
              bool retry_left, long budget, RunnerReport* rep, bool* stopped) {
  std::string lines;
  for (const auto& j : jobs) lines += JobCommandLine(exe, j) + "\n";
  WriteFileAtomically(work + "/jobs.txt", lines);
  if (opt.runner == "pool") RunPool(jobs, exe, opt, retry_left, budget, rep, stopped);
  else if (opt.runner == "parallel") {
    if (!opt.emit_only) RunParallel(jobs, work, opt, retry_left, budget, rep, stopped);
  } else
    RunSlurm(jobs, work, opt, rep);
}

// A clean slate for a job that runs (again): no result, log or record of an earlier attempt.
void ClearJob(const Job& j, bool attempts_too) {
  std::error_code ec;
  fs::remove(j.out + "/result.json", ec);
  fs::remove(j.out + "/job.log", ec);
  if (attempts_too) fs::remove(j.out + "/attempts.log", ec);
}

}  // namespace

RunnerReport RunJobs(const std::vector<Job>& jobs, const std::string& work_dir, const RunnerOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError(why);
  for (const auto& j : jobs)
    if (!j.IsValid(&why)) throw InputError(why);
  const std::string exe = opt.gvo_exe.empty() ? SelfExecutable() : fs::absolute(opt.gvo_exe).string();
  const std::string build = BuildHash(exe);
  if (build.empty()) throw std::runtime_error(exe + ": cannot read the gvo binary the jobs run");
  MakeDirectories(work_dir);
  const std::string work = fs::absolute(work_dir).string();
  WriteFileAtomically(work + "/jobs.json", JobManifestJson(jobs).dump(2) + "\n");
  RunnerReport rep;
  rep.jobs = jobs.size();
  const auto t0 = Clock::now();
  // what an earlier run on this output finished is kept; everything else starts clean
  JobHasher hasher(build);
  std::vector<Job> pending;
  for (const auto& j : jobs) {
    MakeDirectories(j.out);
    std::string why_not;
    if (!opt.fresh && Reusable(j, hasher.Hash(j), &why_not)) {
      ++rep.reused;
      continue;
    }
    if (!why_not.empty()) rep.rerun.push_back(why_not);
    ClearJob(j, true);
    pending.push_back(j);
  }
  if (!opt.quiet && (rep.reused > 0 || !rep.rerun.empty())) {
    std::fprintf(stderr, "gvo: %zu of %zu jobs reused from an earlier run on this output (their job hash matched); %zu to run\n",
                 rep.reused, jobs.size(), pending.size());
    for (size_t i = 0; i < rep.rerun.size() && i < 5; ++i) std::fprintf(stderr, "gvo:   run again: %s\n", rep.rerun[i].c_str());
    if (rep.rerun.size() > 5) std::fprintf(stderr, "gvo:   run again: %zu more\n", rep.rerun.size() - 5);
  }
  if (opt.emit_only) {
    if (pending.empty()) {
      rep.note = "nothing to run: every job's result is there (gvo gather " + work + ")";
    } else {
      RunRound(pending, work, exe, opt, false, -1, &rep, &rep.stopped_early);
      rep.note = opt.runner == "slurm"
                     ? "emitted " + work + "/jobs.txt and " + work + "/sweep.sbatch (sbatch it, then gvo gather " + work + ")"
                     : "emitted " + work + "/jobs.txt (run: parallel --joblog " + work + "/joblog.tsv -j N < " + work +
                           "/jobs.txt)";
      if (rep.reused > 0) rep.note += "; " + std::to_string(pending.size()) + " jobs, " + std::to_string(rep.reused) + " reused";
    }
    rep.wall_s = Since(t0);
    return rep;
  }
  long failed = 0;
  for (int attempt = 1; !pending.empty(); ++attempt) {
    const bool retry_left = attempt <= opt.retries;
    const long budget = opt.max_failures < 0 ? -1 : std::max(0L, opt.max_failures - failed);
    RunRound(pending, work, exe, opt, retry_left, budget, &rep, &rep.stopped_early);
    std::vector<Job> again;
    for (const auto& o : GatherResults(pending)) {
      if (!Failed(o)) continue;
      std::error_code ec;
      if (rep.stopped_early && !fs::exists(o.job.out + "/job.log", ec)) continue;  // never started
      AppendLine(o.job.out + "/attempts.log", "attempt " + std::to_string(attempt) + " (" + opt.runner + "): " + FailureOf(o));
      if (retry_left && Retryable(o) && !rep.stopped_early) {
        again.push_back(o.job);
        rep.retries.push_back(o.job.out + ": attempt " + std::to_string(attempt) + ": " + FailureOf(o));
      } else {
        ++failed;
      }
    }
    if (!again.empty() && !opt.quiet)
      std::fprintf(stderr, "gvo: %zu jobs failed for a reason that may pass; attempt %d of %d (--retries %d)\n",
                   again.size(), attempt + 1, opt.retries + 1, opt.retries);
    if (rep.stopped_early) break;
    for (const auto& j : again) ClearJob(j, false);
    pending = again;
  }
  if (rep.stopped_early && !opt.quiet)
    std::fprintf(stderr, "gvo: STOPPED EARLY: more than %d jobs failed (--max-failures %d); the jobs not run are listed "
                 "as failed, and a re-run on this output resumes\n", opt.max_failures, opt.max_failures);
  rep.wall_s = Since(t0);
  WriteFileAtomically(work + "/runner.json", RunnerReportJson(rep, opt).dump(2) + "\n");
  return rep;
}

nlohmann::json RunnerReportJson(const RunnerReport& rep, const RunnerOptions& opt) {
  nlohmann::json j;
  j["format"] = "gvo-runner-1";
  j["runner"] = opt.runner;
  j["jobs"] = rep.jobs;
  j["reused"] = rep.reused;
  j["launched"] = rep.launched;
  j["retries"] = rep.retries;
  j["rerun"] = rep.rerun;
  j["stopped_early"] = rep.stopped_early;
  j["wall_s"] = rep.wall_s;
  return j;
}

}  // namespace gvo::tools
