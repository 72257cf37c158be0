// The user's own estimators (method kExternal, tools/config/scenario.h ExternalCommand;
// docs/own_estimator.md): a command run on a DATASET, and its output read as a trajectory file.
//
// The command's words may hold placeholders, each replaced whole or inside a word:
//   {dataset}     the DATASET folder
//   {out}         the estimator's own output folder, its working directory: "."
//   {params}      a file in {out} holding the estimator's params as YAML (./params.yaml; an
//                 empty mapping when it has none)
// The paths are relative to {out} (the dataset is ../dataset in a run), so that what an
// estimator writes of its paths names no temporary folder.
//   {seed}        the scenario's seed
//   {scenario_dir} the folder of the scenario file (absolute): for configuration files and
//                 scripts shipped beside it
//   {params.KEY}  the scalar value of KEY in the params (KEY may be a dotted path a.b)
//   {{ and }}     a literal brace
// Any other {...} is an error naming the estimator and the word.
//
// The command runs without a shell (posix_spawnp: a program name is looked up in PATH), with
// stdin from /dev/null, stdout and stderr to {out}/stdout.log and {out}/stderr.log, in a process
// group of its own. After timeout_s the group gets SIGTERM, and SIGKILL 2 s later. A command
// that is not found, exits non-zero, is killed, writes no output file, or writes one that does
// not read as its format is a failure of that estimator: RunExternal says why, and never throws
// for it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tools/config/scenario.h"
#include "tools/eval/run_figures.h"
#include "tools/eval/truth.h"
#include "tools/eval/estimate_folder.h"
#include "tools/eval/trajectory_file.h"

namespace gvo::tools {

struct ExternalPlaceholders {
  std::string dataset, out, params, scenario_dir;
  uint64_t seed = 0;
  std::map<std::string, std::string> params_values;  // "a.b" -> the scalar's text
};

// The command with its placeholders replaced. Throws InputError naming `where` and the word for
// an unknown placeholder, a {params.KEY} that the params do not hold, or an unclosed brace.
std::vector<std::string> ExpandCommand(const std::vector<std::string>& command, const ExternalPlaceholders& p,
                                       const std::string& where);

// Checks an own estimator before anything runs: its params read, and every placeholder of its
// command is known and held by its params. Throws InputError naming e.where.
void CheckExternal(const EstimatorRun& e);

// The text with each byte that is not part of well-formed UTF-8 replaced by '?' (for JSON).
std::string ValidUtf8(const std::string& text);

// The scalars of a params YAML text as dotted keys ("a: {b: 2}" gives "a.b" -> "2"). Throws
// InputError naming `file` for a YAML error or a text that is not a mapping.
std::map<std::string, std::string> ParamsScalars(const std::string& yaml_text, const std::string& file);

struct ExternalOutcome {
  std::string label;
  std::vector<std::string> command;  // as run, placeholders replaced
  bool ok = false;
  std::string failure;               // why not ok: "not found", "exit 1", "timed out after 2 s", ...
  int exit_status = -1;              // the exit code; -1 when it did not exit (not found, signal)
  int signal = 0;                    // the signal that ended it, if one did
  bool timed_out = false;
  double wall_s = 0.0;
  std::string stderr_tail;           // the last lines of stderr.log (at most 20 lines, 2000 bytes)
  EstimateFolder estimate;           // ok: the output read as a trajectory
};

// Runs an external estimator on dataset_dir into out_dir (scenario_dir: {scenario_dir}) (created; params.yaml written there)
// and reads its output with `context`. Throws InputError only for the scenario's own mistakes
// (a bad placeholder, unreadable params); every failure of the command is in the outcome.
ExternalOutcome RunExternal(const EstimatorRun& e, const std::string& dataset_dir, const std::string& out_dir,
                            uint64_t seed, const std::string& scenario_dir, const TrajectoryContext& context);

// An own estimator inside `gvo run` (tools/pipeline/run.h): run into dir, recorded in
// f->externals, and, when it gave a trajectory that the truth can score, its trajectory in
// *folders and its MethodFigures in f->methods. staged_root (the run's temporary folder) is
// written as out_dir in its messages.
void RunExternalEstimator(const Scenario& s, const EstimatorRun& e, const std::string& dataset_dir,
                          const std::string& dir, const Truth& truth, const std::string& staged_root,
                          const std::string& out_dir, std::vector<EstimateFolder>* folders, RunFigures* f);

// report.md's section on the run's own estimators ("" when it has none).
std::string ExternalsMarkdown(const RunFigures& f);

// "LABEL: why; ..." for each of the run's own estimators that failed ("" when none did).
std::string ExternalFailures(const RunFigures& f);

}  // namespace gvo::tools
