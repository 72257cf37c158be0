#include "tools/pipeline/external.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <fstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "sensors/common/atomic_file.h"
#include "sensors/common/cleanup.h"
#include "sensors/common/error.h"
#include "tools/eval/evaluate.h"
#include "tools/io/csv.h"
#include "tools/io/yaml_util.h"

extern char** environ;

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

void Flatten(const YAML::Node& n, const std::string& prefix, std::map<std::string, std::string>* out) {
  if (n.IsMap()) {
    for (const auto& kv : n) Flatten(kv.second, prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar(), out);
  } else if (n.IsScalar()) {
    (*out)[prefix] = n.Scalar();
  }
}

}  // namespace

// Valid UTF-8 (JSON needs it): a byte that does not start or continue a well-formed sequence
// becomes '?'.
std::string ValidUtf8(const std::string& in) {
  std::string out;
  for (size_t i = 0; i < in.size();) {
    const unsigned char c = static_cast<unsigned char>(in[i]);
    const size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = n > 0 && i + n <= in.size() && !(n == 2 && c < 0xC2);
    for (size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(in[i + k]) & 0xC0) == 0x80;
    if (ok) {
      out.append(in, i, n);
      i += n;
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

namespace {

// The last lines of a file: at most max_lines lines of its last max_bytes bytes ("" when
// unreadable), valid UTF-8.
std::string Tail(const std::string& path, size_t max_lines, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = size > static_cast<std::streamoff>(max_bytes) ? size - static_cast<std::streamoff>(max_bytes) : 0;
  in.seekg(from);
  std::string text(static_cast<size_t>(size - from), '\0');
  in.read(&text[0], static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  for (char& c : text)
    if (c == '\r') c = '\n';  // progress lines redrawn in place count as lines
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  size_t start = text.size();
  for (size_t lines = 0; lines < max_lines && start > 0; ++lines) {
    const size_t nl = text.rfind('\n', start - 1);
    start = nl == std::string::npos ? 0 : nl;
    if (nl == std::string::npos) break;
  }
  std::string tail = text.substr(start);
  if (!tail.empty() && tail.front() == '\n') tail.erase(0, 1);
  // a cut inside a character at the front: drop its continuation bytes
  size_t lead = 0;
  while (from > 0 && lead < tail.size() && (static_cast<unsigned char>(tail[lead]) & 0xC0) == 0x80) ++lead;
  return ValidUtf8(tail.substr(lead));
}

struct Spawned {
  pid_t pid = -1;
  int error = 0;  // errno of posix_spawnp
};

Spawned Spawn(const std::vector<std::string>& argv_s, const std::string& cwd, const std::string& out_log,
              const std::string& err_log) {
  std::vector<char*> argv;
  for (const auto& a : argv_s) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGPIPE, SIGHUP}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&at, &none);
  posix_spawnattr_setsigdefault(&at, &defaults);
  posix_spawnattr_setpgroup(&at, 0);  // a group of its own: a timeout kills what it started too
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  Spawned s;
  s.error = posix_spawnp(&s.pid, argv[0], &fa, &at, argv.data(), environ);
  posix_spawnattr_destroy(&at);
  posix_spawn_file_actions_destroy(&fa);
  if (s.error != 0) s.pid = -1;
  return s;
}

// Waits for pid; after timeout_s, SIGTERM to its group, then SIGKILL 2 s later.
int WaitWithTimeout(pid_t pid, double timeout_s, bool* timed_out, bool* wait_error) {
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  bool termed = false;
  int status = 0;
  for (auto sleep = std::chrono::milliseconds(1);; sleep = std::min(sleep * 2, std::chrono::milliseconds(20))) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return status;
    if (r < 0 && errno != EINTR) {
      *wait_error = true;
      return status;
    }
    const double t = elapsed();
    if (!termed && t > timeout_s) {
      *timed_out = true;
      kill(-pid, SIGTERM);
      termed = true;
    } else if (termed && t > timeout_s + 2.0) {
      kill(-pid, SIGKILL);
    }
    std::this_thread::sleep_for(sleep);
  }
}

// What the leader left behind in its group ('helper & main'): SIGTERM, then SIGKILL 2 s later.
void EndGroup(pid_t pgid) {
  if (kill(-pgid, 0) != 0) return;  // nothing left
  kill(-pgid, SIGTERM);
  const auto t0 = Clock::now();
  while (kill(-pgid, 0) == 0 && std::chrono::duration<double>(Clock::now() - t0).count() < 2.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(-pgid, SIGKILL);
}

}  // namespace

std::map<std::string, std::string> ParamsScalars(const std::string& yaml_text, const std::string& file) {
  std::map<std::string, std::string> out;
  if (Trim(yaml_text).empty()) return out;
  const YAML::Node root = ParseYaml(yaml_text, file);
  if (!root.IsMap() && !root.IsNull()) throw InputError(file + ": expected a mapping of the estimator's parameters");
  Flatten(root, "", &out);
  return out;
}

std::vector<std::string> ExpandCommand(const std::vector<std::string>& command, const ExternalPlaceholders& p,
                                       const std::string& where) {
  std::vector<std::string> out;
  for (size_t w = 0; w < command.size(); ++w) {
    const std::string& word = command[w];
    const std::string at = where + ": command[" + std::to_string(w) + "] '" + word + "'";
    std::string r;
    for (size_t i = 0; i < word.size(); ++i) {
      const char c = word[i];
      if ((c == '{' || c == '}') && i + 1 < word.size() && word[i + 1] == c) {
        r += c;
        ++i;
        continue;
      }
      if (c == '}') throw InputError(at + ": a '}' without its '{'; write }} for a brace");
      if (c != '{') {
        r += c;
        continue;
      }
      const size_t end = word.find('}', i);
      if (end == std::string::npos) throw InputError(at + ": a '{' without its '}'; write {{ for a brace");
      const std::string name = word.substr(i + 1, end - i - 1);
      if (name == "dataset") r += p.dataset;
      else if (name == "out") r += p.out;
      else if (name == "params") r += p.params;
      else if (name == "seed") r += std::to_string(p.seed);
      else if (name == "scenario_dir") r += p.scenario_dir;
      else if (name.rfind("params.", 0) == 0) {
        const auto it = p.params_values.find(name.substr(7));
        if (it == p.params_values.end())
          throw InputError(at + ": {" + name + "}: the params hold no '" + name.substr(7) +
                           "'; expected a scalar of the estimator's params (or params_file)");
        r += it->second;
      } else {
        throw InputError(at + ": unknown placeholder {" + name +
                         "}; expected {dataset}, {out}, {params}, {seed}, {scenario_dir} or {params.KEY}");
      }
      i = end;
    }
    out.push_back(r);
  }
  return out;
}

void CheckExternal(const EstimatorRun& e) {
  const std::string params_text = !e.params_file.empty() ? ReadFileOrThrow(e.params_file) : e.params_yaml;
  ExternalPlaceholders p;
  p.dataset = p.out = p.params = p.scenario_dir = "x";
  p.params_values = ParamsScalars(params_text, !e.params_file.empty() ? e.params_file : e.where + ".params");
  ExpandCommand(e.external.command, p, e.where);
}

ExternalOutcome RunExternal(const EstimatorRun& e, const std::string& dataset_dir, const std::string& out_dir,
                            uint64_t seed, const std::string& scenario_dir, const TrajectoryContext& context) {
  ExternalOutcome o;
  o.label = e.label;
  MakeDirectories(out_dir);
  const std::string params_text = !e.params_file.empty() ? ReadFileOrThrow(e.params_file) : e.params_yaml;
  const std::string params_name = !e.params_file.empty() ? e.params_file : e.where + ".params";
  ExternalPlaceholders p;
  // relative to {out}, the working directory: what the estimator writes of its paths (RTKLIB
  // echoes its inputs) then names no temporary folder, so a run stays byte for byte the same
  const std::string out_abs = fs::absolute(out_dir).lexically_normal().string();
  p.dataset = fs::absolute(dataset_dir).lexically_normal().lexically_relative(out_abs).string();
  if (p.dataset.empty()) p.dataset = fs::absolute(dataset_dir).lexically_normal().string();
  p.out = ".";
  p.params = "./params.yaml";
  p.scenario_dir = fs::absolute(scenario_dir.empty() ? "." : scenario_dir).lexically_normal().string();
  while (p.scenario_dir.size() > 1 && p.scenario_dir.back() == '/') p.scenario_dir.pop_back();
  p.seed = seed;
  p.params_values = ParamsScalars(params_text, params_name);
  WriteFileAtomically(out_abs + "/params.yaml", Trim(params_text).empty() ? "{}\n" : params_text + "\n");
  o.command = ExpandCommand(e.external.command, p, e.where);

  const auto t0 = Clock::now();
  const std::string err_log = out_abs + "/stderr.log";
  const Spawned sp = Spawn(o.command, out_abs, out_abs + "/stdout.log", err_log);
  if (sp.pid < 0) {
    o.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    o.failure = sp.error == ENOENT ? "command not found: '" + o.command[0] + "' (not in PATH, or no such file)"
                                   : "cannot start '" + o.command[0] + "': " + std::strerror(sp.error);
    return o;
  }
  RegisterChild(-sp.pid);  // its group, signalled if a signal ends gvo (sensors/common/cleanup.h)
  bool wait_error = false;
  const int status = WaitWithTimeout(sp.pid, e.external.timeout_s, &o.timed_out, &wait_error);
  EndGroup(sp.pid);
  UnregisterChild(-sp.pid);
  o.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  o.stderr_tail = Tail(err_log, 20, 2000);
  if (wait_error) {
    o.failure = std::string("lost track of its process: ") + std::strerror(errno);
    return o;
  }
  if (WIFEXITED(status)) o.exit_status = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) o.signal = WTERMSIG(status);
  char buf[160];
  if (o.timed_out) {
    std::snprintf(buf, sizeof(buf), "timed out after %g s (timeout_s) and was killed", e.external.timeout_s);
    o.failure = buf;
    return o;
  }
  if (o.signal != 0) {
    o.failure = std::string("killed by signal ") + std::to_string(o.signal) + " (" + strsignal(o.signal) + ")";
    return o;
  }
  if (o.exit_status != 0) {
    o.failure = "exit status " + std::to_string(o.exit_status);
    return o;
  }
  const std::string output = out_abs + "/" + e.external.output_file;
  std::error_code ec;
  if (!fs::is_regular_file(output, ec)) {
    o.failure = "exit status 0 but no output file " + e.external.output_file + " in its folder";
    return o;
  }
  try {
    o.estimate = ReadTrajectoryFile(output, e.external.format, e.external.point, context, e.label);
    o.ok = true;
  } catch (const InputError& err) {
    o.failure = ValidUtf8(std::string("its output does not read: ") + err.what());
  }
  return o;
}

// The user's own estimators: their commands, how each ended, the tail of a failure's stderr.
std::string ExternalsMarkdown(const RunFigures& f) {
  if (f.externals.empty()) return "";
  std::ostringstream r;
  r << "## Your own estimators\n\n"
    << (f.ExternalsOk() ? "Each ran and gave a trajectory." : "**An estimator failed: it is left out, and `gvo run` exits 1.**")
    << "\n\n| estimator | command | result | wall time |\n|---|---|---|---|\n";
  for (const auto& x : f.externals) {
    std::string cmd;
    for (const auto& w : x.command) {
      const bool plain = !w.empty() && w.find_first_of(" \t'\"\\|&;<>()$`*?") == std::string::npos;
      std::string quoted = "'";
      for (char c : w) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      cmd += (cmd.empty() ? "" : " ") + (plain ? w : quoted + "'");
    }
    r << "| " << x.label << " | `" << cmd << "` | " << (x.ok ? "ok" : "**FAILED:** " + x.failure) << " | "
      << FormatFixedOrNa(x.wall_s, 2) << " s |\n";
  }
  for (const auto& x : f.externals)
    if (!x.ok && !x.stderr_tail.empty()) r << "\n" << x.label << ", the end of its stderr:\n\n```\n" << x.stderr_tail << "\n```\n";
  r << "\n";
  return r.str();
}

// A user's own estimator (tools/pipeline/external.h): run, recorded, and its trajectory kept
// for the evaluation when it gave one; a failure is recorded and the others go on.
// staged_root -> out_dir in a message: the run is staged in a temporary folder, renamed when done.
void RunExternalEstimator(const Scenario& s, const EstimatorRun& e, const std::string& dataset_dir,
                          const std::string& dir, const Truth& truth, const std::string& staged_root,
                          const std::string& out_dir, std::vector<EstimateFolder>* folders, RunFigures* f) {
  const std::string scenario_dir = s.file.empty() ? "." : fs::path(s.file).parent_path().string();
  ExternalOutcome o = RunExternal(e, dataset_dir, dir, s.seed, scenario_dir, ContextOfTruth(truth));
  const auto final_paths = [&](std::string text) {
    const std::string from = fs::absolute(staged_root).lexically_normal().string();
    for (const std::string& stage : {from, staged_root})
      for (size_t k = text.find(stage); !stage.empty() && k != std::string::npos; k = text.find(stage, k + out_dir.size()))
        text.replace(k, stage.size(), out_dir);
    return text;
  };
  ExternalRunFigures x;
  x.label = e.label;
  x.command = e.external.command;  // as the scenario wrote it: the run's paths are temporary
  x.ok = o.ok;
  x.failure = final_paths(o.failure);
  x.exit_status = o.exit_status;
  x.signal = o.signal;
  x.timed_out = o.timed_out;
  x.wall_s = o.wall_s;
  x.stderr_tail = final_paths(o.stderr_tail);
  if (o.ok) {
    // a trajectory that reads but cannot be scored (no epoch in common with the truth, an
    // alignment that fails) is this estimator's failure too, not the run's
    try {
      Evaluate(truth, {o.estimate}, s.evaluation);
    } catch (const InputError& err) {
      x.ok = false;
      x.failure = ValidUtf8(final_paths(std::string("its trajectory cannot be scored: ") + err.what()));
    }
  }
  f->externals.push_back(x);
  if (!x.ok) return;
  MethodFigures m;
  m.label = e.label;
  m.method = MethodName(Method::kExternal);
  m.epochs = o.estimate.antenna.size();
  m.estimate_s = o.wall_s;
  o.estimate.dir = e.label;  // as seen from the run folder
  o.estimate.source = e.label + "/" + e.external.output_file;
  folders->push_back(o.estimate);
  f->methods.push_back(m);
}

std::string ExternalFailures(const RunFigures& f) {
  std::string out;
  for (const auto& x : f.externals)
    if (!x.ok) out += (out.empty() ? "" : "; ") + x.label + ": " + x.failure;
  return out;
}

}  // namespace gvo::tools
