// Runs the built gvo binary with arguments and captures its exit status and
// its output (stdout and stderr together), for the CLI tests.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace gvo::testing {

struct GvoResult {
  int status = -1;     // exit status; -1 when gvo did not exit normally or could not start
  std::string output;  // stdout and stderr
};

// Runs the built tool bin/TOOL; args already quoted for the shell.
inline GvoResult RunTool(const std::string& tool, const std::string& args) {
  const std::string cmd = std::string(GVO_BINARY_DIR) + "/bin/" + tool + " " + args + " 2>&1";
  GvoResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// args: everything after "gvo", already quoted for the shell.
inline GvoResult RunGvo(const std::string& args) { return RunTool("gvo", args); }

}  // namespace gvo::testing
