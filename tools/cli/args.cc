// args (tools/cli)
#include "tools/cli/args.h"

#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "sensors/common/error.h"
#include "sensors/common/validation.h"
#include "tools/io/csv.h"

namespace gvo::tools {

double ParseNumberArg(const std::string& name, const std::string& text, const std::string& interval) {
  double x;
  if (!ParseFinite(Trim(text), &x)) throw InputError(name + ": expected a number, got '" + text + "'");
  Checker c;
  c.Range(name, x, interval);
  if (!c.ok()) throw InputError(c.Why());
  return x;
}

uint64_t ParseWholeNumberArg(const std::string& name, const std::string& text, uint64_t lo, uint64_t hi) {
  const bool unbounded = hi == std::numeric_limits<uint64_t>::max();
  const std::string expected = unbounded ? ">= " + std::to_string(lo)
                                         : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const auto bad = [&]() { return InputError(name + ": expected a whole number " + expected + ", got '" + text + "'"); };
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) throw bad();
  uint64_t n = 0;
  for (char c : text) {
    const uint64_t digit = static_cast<uint64_t>(c - '0');
    if (n > (std::numeric_limits<uint64_t>::max() - digit) / 10) throw bad();
    n = 10 * n + digit;
  }
  if (n < lo || n > hi) throw bad();
  return n;
}

ArgParser::ArgParser(std::string command, std::string usage) : command_(std::move(command)), usage_(std::move(usage)) {}

ArgParser& ArgParser::Add(const std::string& name, Option o) {
  if (options_.count(name) || alias_of_.count(name) || name == "--help" || name == "-h")
    throw std::logic_error("ArgParser: " + name + " declared twice");
  options_[name] = std::move(o);
  return *this;
}

ArgParser& ArgParser::Value(const std::string& name, Handler f) {
  Option o;
  o.on_value = std::move(f);
  return Add(name, std::move(o));
}

ArgParser& ArgParser::Value(const std::string& name, std::string* v) {
  return Value(name, [v](const std::string&, const std::string& text) { *v = text; });
}

ArgParser& ArgParser::ValueOnce(const std::string& name, std::string* v, const std::string& one) {
  auto seen = std::make_shared<bool>(false);
  return Value(name, [v, one, seen](const std::string& as, const std::string& text) {
    if (*seen) throw InputError(as + ": given twice; expected " + one);
    *seen = true;
    *v = text;
  });
}

ArgParser& ArgParser::Repeated(const std::string& name, std::vector<std::string>* v) {
  return Value(name, [v](const std::string&, const std::string& text) { v->push_back(text); });
}

ArgParser& ArgParser::List(const std::string& name, std::vector<std::string>* v) {
  return Value(name, [v](const std::string&, const std::string& text) {
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) v->push_back(item);
  });
}

ArgParser& ArgParser::Number(const std::string& name, double* v, const std::string& interval) {
  ParseInterval(interval);  // a malformed interval fails at declaration, not on some user's input
  return Value(name, [v, interval](const std::string& as, const std::string& text) {
    *v = ParseNumberArg(as, text, interval);
  });
}

ArgParser& ArgParser::Flag(const std::string& name, bool* v) {
  Option o;
  o.takes_value = false;
  o.on_flag = [v]() { *v = true; };
  return Add(name, std::move(o));
}

ArgParser& ArgParser::Alias(const std::string& alias, const std::string& name) {
  if (!options_.count(name)) throw std::logic_error("ArgParser: alias " + alias + " of undeclared " + name);
  if (options_.count(alias) || alias_of_.count(alias) || alias == "--help" || alias == "-h")
    throw std::logic_error("ArgParser: " + alias + " declared twice");
  alias_of_[alias] = name;
  return *this;
}

ArgParser& ArgParser::Positional(std::string* v, const std::string& what) {
  one_positional_ = v;
  one_positional_what_ = what;
  return *this;
}

ArgParser& ArgParser::Positionals(std::vector<std::string>* v) {
  positionals_ = v;
  return *this;
}

void ArgParser::TakePositional(const std::string& word) {
  if (positionals_) {
    positionals_->push_back(word);
  } else if (positionals_seen_ == 0) {
    *one_positional_ = word;
  } else {
    throw InputError(word + ": unexpected argument; '" + command_ + "' takes " + one_positional_what_);
  }
  ++positionals_seen_;
}

bool ArgParser::Parse(const std::vector<std::string>& args) {
  given_.clear();
  positionals_seen_ = 0;
  const bool has_positionals = positionals_ || one_positional_;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& word = args[i];
    if (word == "--help" || word == "-h") {
      std::cout << usage_;
      return false;
    }
    const auto alias = alias_of_.find(word);
    const std::string& name = alias == alias_of_.end() ? word : alias->second;
    const auto it = options_.find(name);
    if (it == options_.end()) {
      const bool option_like = !word.empty() && word[0] == '-';
      if (has_positionals && !option_like) {
        TakePositional(word);
        continue;
      }
      throw InputError(word + ": unknown " + (has_positionals ? "option" : "argument") + " of '" + command_ +
                       "' (see --help)");
    }
    given_.insert(name);
    const Option& o = it->second;
    if (!o.takes_value) {
      o.on_flag();
      continue;
    }
    if (i + 1 >= args.size()) throw InputError(word + ": expected a value after " + word);
    o.on_value(word, args[++i]);
  }
  return true;
}

}  // namespace gvo::tools
