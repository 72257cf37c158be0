#include "sensors/common/validation.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace gvo {

namespace {

double ParseBound(const std::string& s, const std::string& spec) {
  if (s == "inf") return INFINITY;
  if (s == "-inf") return -INFINITY;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(x))
    throw std::logic_error("interval '" + spec + "': bound '" + s + "' is not a number");
  return x;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(' '), b = s.find_last_not_of(' ');
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

}  // namespace

bool Interval::Contains(double x) const {
  if (std::isnan(x)) return false;
  const bool above = lo_open ? x > lo : x >= lo;
  const bool below = hi_open ? x < hi : x <= hi;
  return above && below;
}

Interval ParseInterval(const std::string& spec) {
  const size_t comma = spec.find(',');
  if (spec.size() < 5 || comma == std::string::npos || spec.find(',', comma + 1) != std::string::npos ||
      (spec.front() != '[' && spec.front() != '(') || (spec.back() != ']' && spec.back() != ')'))
    throw std::logic_error("interval '" + spec + "': expected [lo, hi] with ( or ) for an open end");
  Interval i;
  i.lo_open = spec.front() == '(';
  i.hi_open = spec.back() == ')';
  i.lo = ParseBound(Trim(spec.substr(1, comma - 1)), spec);
  i.hi = ParseBound(Trim(spec.substr(comma + 1, spec.size() - comma - 2)), spec);
  if (!(i.lo <= i.hi)) throw std::logic_error("interval '" + spec + "': lo above hi");
  return i;
}

Checker::Checker() : first_(std::make_shared<std::optional<Violation>>()) {}

Checker Checker::Scope(const std::string& prefix) const {
  Checker c = *this;
  c.prefix_ = Key(prefix);
  return c;
}

void Checker::Fail(Violation v) const {
  if (!first_->has_value()) *first_ = std::move(v);
}

void Checker::Range(const std::string& key, double v, const std::string& spec) const {
  if (ParseInterval(spec).Contains(v)) return;
  std::ostringstream m;
  m << "value " << v << " is out of range " << spec;
  Fail({Key(key), m.str(), spec});
}

void Checker::Require(const std::string& key, bool ok, const std::string& message) const {
  if (!ok) Fail({Key(key), message, ""});
}

std::string Checker::Why() const { return ok() ? std::string() : first().key + ": " + first().message; }

}  // namespace gvo
