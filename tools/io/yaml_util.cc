#include "tools/io/yaml_util.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "sensors/common/error.h"

namespace gvo::tools {

namespace {
int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string Range(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

// Sees where each document starts, and nothing else.
class DocumentStarts : public YAML::EventHandler {
 public:
  int line = 0;  // 1-based, 0 = unknown
  void OnDocumentStart(const YAML::Mark& m) override { line = m.line >= 0 ? m.line + 1 : 0; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

YAML::Node ParseYaml(const std::string& text, const std::string& file) {
  try {
    // exactly one document: YAML::Load would silently drop a second one, and
    // at a token that cannot start a document (a stray ',') yaml-cpp 0.7
    // returns an empty document without consuming the token (Load returns
    // that empty document; LoadAll loops forever), so look at most two
    // documents ahead first
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts first, second;
    if (parser.HandleNextDocument(first) && parser.HandleNextDocument(second))
      throw InputError(Where(file, second.line,
                             "expected one YAML document; more starts here (a second '---' or a stray token)"));
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(Where(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "YAML syntax error: " + e.msg));
  }
}

StrictMap::StrictMap(const YAML::Node& node, const std::string& file, const std::string& path)
    : node_(node), file_(file), path_(path) {
  if (node_ && !node_.IsNull() && !node_.IsMap())
    throw InputError(ErrorAt(node_, path_.empty() ? "(document)" : path_, "expected a mapping of keys to values"));
  // yaml-cpp keeps duplicate keys and lookups return the first: refuse them
  if (node_ && node_.IsMap()) {
    std::map<std::string, int> seen;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) continue;
      const auto [it, fresh] = seen.emplace(kv.first.Scalar(), LineOf(kv.first));
      if (!fresh)
        throw InputError(ErrorAt(kv.first, Path(kv.first.Scalar()),
                                 "duplicate key (first given on line " + std::to_string(it->second) + ")"));
    }
  }
}

std::string StrictMap::ErrorAt(const YAML::Node& node, const std::string& key_path, const std::string& msg) const {
  return Where(file_, LineOf(node), key_path + ": " + msg);
}

std::string StrictMap::Error(const std::string& key, const std::string& msg) const {
  YAML::Node n = (node_ && node_.IsMap()) ? node_[key] : YAML::Node(YAML::NodeType::Undefined);
  return Where(file_, n ? LineOf(n) : LineOf(node_), Path(key) + ": " + msg);
}

bool StrictMap::Has(const std::string& key) const { return node_ && node_.IsMap() && node_[key]; }

YAML::Node StrictMap::Get(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  if (!Has(key)) return YAML::Node(YAML::NodeType::Undefined);
  used_.insert(key);
  return node_[key];
}

void StrictMap::Read(const std::string& key, double* v, double lo, double hi) {
  YAML::Node n = Get(key);
  if (!n) return;
  double x;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, x) || !std::isfinite(x))
    throw InputError(Error(key, "expected a number in " + Range(lo, hi)));
  if (x < lo || x > hi) throw InputError(Error(key, "value " + n.Scalar() + " is out of range " + Range(lo, hi)));
  *v = x;
}

void StrictMap::Read(const std::string& key, int* v, int lo, int hi) {
  YAML::Node n = Get(key);
  if (!n) return;
  long long x;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, x))
    throw InputError(Error(key, "expected a whole number in " + Range(lo, hi)));
  if (x < lo || x > hi) throw InputError(Error(key, "value " + n.Scalar() + " is out of range " + Range(lo, hi)));
  *v = static_cast<int>(x);
}

void StrictMap::Read(const std::string& key, double* v) {
  YAML::Node n = Get(key);
  if (!n) return;
  double x;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, x) || !std::isfinite(x))
    throw InputError(Error(key, "expected a number"));
  *v = x;
}

void StrictMap::Read(const std::string& key, int* v) {
  YAML::Node n = Get(key);
  if (!n) return;
  long long x;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, x) || x < INT_MIN || x > INT_MAX)
    throw InputError(Error(key, "expected a whole number"));
  *v = static_cast<int>(x);
}

void StrictMap::Read(const std::string& key, uint64_t* v) {
  YAML::Node n = Get(key);
  if (!n) return;
  const std::string& s = n.IsScalar() ? n.Scalar() : std::string();
  bool ok = !s.empty() && s.size() <= 20;
  for (char c : s) ok = ok && c >= '0' && c <= '9';
  uint64_t x = 0;
  if (ok) {
    try {
      x = std::stoull(s);
    } catch (...) {
      ok = false;
    }
  }
  if (!ok) throw InputError(Error(key, "expected a non-negative whole number (a seed)"));
  *v = x;
}

void StrictMap::Read(const std::string& key, bool* v) {
  YAML::Node n = Get(key);
  if (!n) return;
  bool x;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, x))
    throw InputError(Error(key, "expected true or false"));
  *v = x;
}

void StrictMap::Read(const std::string& key, std::string* v) {
  YAML::Node n = Get(key);
  if (!n) return;
  if (!n.IsScalar()) throw InputError(Error(key, "expected a string"));
  *v = n.Scalar();
}

void StrictMap::ReadEnum(const std::string& key, std::string* v, const std::vector<std::string>& allowed) {
  YAML::Node n = Get(key);
  if (!n) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (!n.IsScalar()) throw InputError(Error(key, "expected one of: " + list));
  for (const auto& a : allowed)
    if (n.Scalar() == a) {
      *v = a;
      return;
    }
  throw InputError(Error(key, "'" + n.Scalar() + "' is not one of: " + list));
}

void StrictMap::ReadVector(const std::string& key, std::vector<double>* v, size_t len, double lo, double hi) {
  YAML::Node n = Get(key);
  if (!n) return;
  const std::string what = len ? "a list of " + std::to_string(len) + " numbers" : "a list of numbers";
  if (!n.IsSequence() || (len && n.size() != len)) throw InputError(Error(key, "expected " + what));
  std::vector<double> out;
  for (const auto& e : n) {
    double x;
    if (!e.IsScalar() || !YAML::convert<double>::decode(e, x) || !std::isfinite(x))
      throw InputError(ErrorAt(e, Path(key), "expected " + what));
    if (x < lo || x > hi)
      throw InputError(ErrorAt(e, Path(key), "value " + e.Scalar() + " is out of range " + Range(lo, hi)));
    out.push_back(x);
  }
  *v = out;
}

void StrictMap::ReadVector(const std::string& key, std::vector<double>* v, size_t len) {
  ReadVector(key, v, len, -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
}

void StrictMap::Throw(const Violation& v) const {
  // the node of the key path, as deep as the file has it
  YAML::Node n;
  n.reset(node_);
  bool found = true;
  size_t start = 0;
  while (start <= v.key.size()) {
    const size_t dot = std::min(v.key.find('.', start), v.key.size());
    std::string part = v.key.substr(start, dot - start);
    // "name[i]": the i-th entry of the list under name
    long index = -1;
    const size_t bracket = part.find('[');
    if (bracket != std::string::npos && part.back() == ']') {
      index = std::strtol(part.c_str() + bracket + 1, nullptr, 10);
      part = part.substr(0, bracket);
    }
    if (n && n.IsMap() && n[part] && (index < 0 || (n[part].IsSequence() && index < long(n[part].size())))) {
      // reset rebinds n; n = ... would assign into the document (yaml-cpp's reference semantics)
      const YAML::Node next = index < 0 ? n[part] : n[part][static_cast<size_t>(index)];
      n.reset(next);
    } else {
      found = false;
      break;
    }
    start = dot + 1;
  }
  const std::string path = Path(v.key);
  if (found && !v.interval.empty()) {
    const Interval in = ParseInterval(v.interval);
    if (n.IsScalar()) throw InputError(ErrorAt(n, path, "value " + n.Scalar() + " is out of range " + v.interval));
    if (n.IsSequence())
      for (const auto& e : n) {
        double x;
        if (e.IsScalar() && YAML::convert<double>::decode(e, x) && !in.Contains(x))
          throw InputError(ErrorAt(e, path, "value " + e.Scalar() + " is out of range " + v.interval));
      }
  }
  throw InputError(found ? ErrorAt(n, path, v.message) : Where(file_, LineOf(node_), path + ": " + v.message));
}

StrictMap StrictMap::Map(const std::string& key) {
  YAML::Node n = Get(key);
  return StrictMap(n, file_, Path(key));
}

YAML::Node StrictMap::Node(const std::string& key) { return Get(key); }

void StrictMap::Finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "(a non-scalar key)";
    if (kv.first.IsScalar() && used_.count(k)) continue;
    std::string list;
    for (const auto& a : known_) list += (list.empty() ? "" : ", ") + a;
    throw InputError(ErrorAt(kv.first, Path(k), "unknown key; expected one of: " + list));
  }
}

namespace {

YAML::Node Overlaid(const YAML::Node& base, const YAML::Node& over) {
  if (!over.IsMap() || !base.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    out[key] = out[key] ? Overlaid(out[key], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

}  // namespace

std::string OverlayYaml(const std::string& base, const std::string& base_file, const std::string& over,
                        const std::string& over_file) {
  const YAML::Node b = ParseYaml(base, base_file), o = ParseYaml(over, over_file);
  YAML::Node merged = o.IsNull() ? YAML::Clone(b) : b.IsNull() ? YAML::Clone(o) : Overlaid(b, o);
  YAML::Emitter out;
  out << merged;
  std::string text = out.c_str();
  if (text.empty() || text == "~") text = "{}";
  return text + "\n";
}

}  // namespace gvo::tools
