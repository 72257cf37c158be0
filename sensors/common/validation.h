// Options validation with every range stated once. An options struct's Check(Checker) names
// each key and its interval; its IsValid and the file readers (tools/io/yaml_util.h) both
// report through it, so that a range is written in one place and an error names the key:
//
//   void TdcpOptions::Check(Checker c) const { c.Range("window_s", window_s, "[1, 600]"); ... }
//   bool TdcpOptions::IsValid(std::string* why) const { return IsValidBy(*this, "tdcp", why); }
//
// Intervals are written as in the docs: "[1, 600]", "(0, 10]", "(0.5, 1)", "[0, inf)". A NaN
// is in no interval.
#pragma once

#include <memory>
#include <optional>
#include <string>

namespace gvo {

struct Interval {
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;
  bool Contains(double x) const;
};

// Parses "[lo, hi]" with either bracket open or closed; lo and hi are numbers, -inf or inf.
// A malformed spec is a programming error (std::logic_error).
Interval ParseInterval(const std::string& spec);

// The first check that failed.
struct Violation {
  std::string key;       // the dotted key path, e.g. "tdcp.window_s", "frontend.klt_window_px"
  std::string message;   // what is wrong, without the key: "value 0.5 is out of range [1, 600]"
  std::string interval;  // for a range check: the spec ("[1, 600]"); empty otherwise
};

class Checker {
 public:
  Checker();
  // A checker that records into this one, with "prefix." before each key.
  Checker Scope(const std::string& prefix) const;
  // v must lie in the interval spec.
  void Range(const std::string& key, double v, const std::string& spec) const;
  // ok must hold; message says what was expected.
  void Require(const std::string& key, bool ok, const std::string& message) const;
  bool ok() const { return !first_->has_value(); }
  // The first violation (only when !ok()).
  const Violation& first() const { return **first_; }
  // "KEY: MESSAGE" of the first violation.
  std::string Why() const;

 private:
  std::string Key(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  void Fail(Violation v) const;
  std::shared_ptr<std::optional<Violation>> first_;
  std::string prefix_;
};

// An options struct's IsValid through its Check: on failure *why (if given) gets Why() under
// prefix (empty: no prefix).
template <class Options>
bool IsValidBy(const Options& o, const std::string& prefix, std::string* why) {
  Checker c;
  o.Check(prefix.empty() ? c : c.Scope(prefix));
  if (!c.ok() && why) *why = c.Why();
  return c.ok();
}

}  // namespace gvo
