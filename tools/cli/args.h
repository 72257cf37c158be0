// The arguments of one gvo subcommand, declared once: options with a value, flags,
// repeatable options, numbers with a stated range, and positional arguments. Parse
// reads them in order, prints the command's own usage for --help or -h, and reports
// bad arguments as gvo::InputError (gvo_main: "gvo CMD: error: ...", exit 2):
//
//   --out: expected a value after --out
//   --bogus: unknown argument of 'gvo estimate' (see --help)    (a command without positionals)
//   --bogus: unknown option of 'gvo run' (see --help)           (a command with positionals)
//   b.yaml: unexpected argument; 'gvo sweep' takes one sweep file
//   --spacing: expected a number, got 'x'
//   --mask: value 90 is out of range [0, 80]
//   -j: expected a whole number in [0, 4096], got '-1'
//
//   ArgParser p("gvo simulate", kSimulateUsage);
//   p.Positional(&scenario, "one scenario file").Value("--out", &out).Flag("--quiet", &quiet);
//   if (!p.Parse(args)) return 0;  // --help: the usage is printed
//
// Pitfalls: the word after an option is its value even when it starts with '-'
// (--parallel-args "--sshloginfile F" needs that); a value option given twice keeps the
// last value unless declared with ValueOnce; "--out=DIR" is not split, it is an unknown
// argument.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace gvo::tools {

// text as a finite number in interval (sensors/common/validation.h notation, e.g. "(0, 10]");
// InputError "NAME: expected a number, got 'TEXT'" or "NAME: value V is out of range I".
// Blanks around the number are allowed.
double ParseNumberArg(const std::string& name, const std::string& text, const std::string& interval = "(-inf, inf)");

// text as a whole number (decimal digits only) in [lo, hi]; InputError "NAME: expected a
// whole number in [lo, hi], got 'TEXT'" ("... >= lo ..." when hi is the largest uint64_t).
uint64_t ParseWholeNumberArg(const std::string& name, const std::string& text, uint64_t lo, uint64_t hi);

class ArgParser {
 public:
  // Called with the option as typed (an alias or the name) and its value.
  using Handler = std::function<void(const std::string& as_typed, const std::string& value)>;

  // command: "gvo estimate", as the messages name it; usage: what --help prints.
  ArgParser(std::string command, std::string usage);

  // NAME VALUE into *v; the last one given counts.
  ArgParser& Value(const std::string& name, std::string* v);
  // NAME VALUE into *v, at most once: again is "NAME: given twice; expected ONE".
  ArgParser& ValueOnce(const std::string& name, std::string* v, const std::string& one);
  // NAME VALUE, repeatable: each value appended to *v.
  ArgParser& Repeated(const std::string& name, std::vector<std::string>* v);
  // NAME A,B,...: the comma-separated items appended to *v (repeatable; "a," is one item,
  // "a,,b" three).
  ArgParser& List(const std::string& name, std::vector<std::string>* v);
  // NAME VALUE handed to f, which throws InputError for a bad value.
  ArgParser& Value(const std::string& name, Handler f);
  // NAME X: ParseNumberArg into *v.
  ArgParser& Number(const std::string& name, double* v, const std::string& interval = "(-inf, inf)");
  // NAME N: ParseWholeNumberArg into *v (an int or an unsigned type wide enough for hi).
  template <class Int>
  ArgParser& WholeNumber(const std::string& name, Int* v, uint64_t lo, uint64_t hi) {
    return Value(name, [v, lo, hi](const std::string& as, const std::string& text) {
      *v = static_cast<Int>(ParseWholeNumberArg(as, text, lo, hi));
    });
  }
  // NAME without a value: *v = true.
  ArgParser& Flag(const std::string& name, bool* v);
  // Another spelling of a declared option ("-j" for "--jobs").
  ArgParser& Alias(const std::string& alias, const std::string& name);
  // One positional argument (a word not starting with '-') into *v; a second is
  // "WORD: unexpected argument; 'COMMAND' takes WHAT".
  ArgParser& Positional(std::string* v, const std::string& what);
  // Any number of positional arguments, appended to *v.
  ArgParser& Positionals(std::vector<std::string>* v);

  // Reads args (the words after the subcommand) in order. False when it met --help or -h
  // (the usage is printed to stdout; the words after it are not read), true otherwise.
  bool Parse(const std::vector<std::string>& args);
  // Whether the last Parse met the option (by its name or an alias).
  bool Given(const std::string& name) const { return given_.count(name) > 0; }

 private:
  struct Option {
    bool takes_value = true;
    Handler on_value;            // takes_value
    std::function<void()> on_flag;  // !takes_value
  };
  ArgParser& Add(const std::string& name, Option o);
  void TakePositional(const std::string& word);

  std::string command_, usage_;
  std::map<std::string, Option> options_;
  std::map<std::string, std::string> alias_of_;  // alias -> name
  std::string* one_positional_ = nullptr;
  std::string one_positional_what_;
  std::vector<std::string>* positionals_ = nullptr;
  size_t positionals_seen_ = 0;
  std::set<std::string> given_;  // names, not aliases
};

}  // namespace gvo::tools
