// Strict YAML reading for scenarios and parameter files.
//
// StrictMap wraps one YAML mapping. Each Read*() consumes a key if present,
// checks its type and range, and leaves the default untouched if absent.
// Finish() throws if any key was never consumed, so a misspelt key is an
// error, not a silently ignored setting. A key given twice in one mapping is
// an error too (yaml-cpp would keep the first and drop the second). Every
// error names the file, the line (1-based) and the key path, and says what
// was expected.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "sensors/common/enum_names.h"
#include "sensors/common/validation.h"

namespace gvo::tools {

class StrictMap {
 public:
  // Throws InputError if node is not a mapping (a null node is an empty map).
  StrictMap(const YAML::Node& node, const std::string& file, const std::string& path);

  bool Has(const std::string& key) const;
  void Read(const std::string& key, double* v, double lo, double hi);
  void Read(const std::string& key, int* v, int lo, int hi);
  // Any finite number, any whole number: for options whose ranges their Check states
  // (sensors/common/validation.h); the reader then reports a violation with Throw.
  void Read(const std::string& key, double* v);
  void Read(const std::string& key, int* v);
  void Read(const std::string& key, uint64_t* v);
  void Read(const std::string& key, bool* v);
  void Read(const std::string& key, std::string* v);
  // One of the allowed words.
  void ReadEnum(const std::string& key, std::string* v, const std::vector<std::string>& allowed);
  // One of the names of an enum, stored as the value of that index (sensors/common/enum_names.h).
  template <class E>
  void ReadEnum(const std::string& key, E* v, const std::vector<std::string>& names) {
    std::string name;
    ReadEnum(key, &name, names);
    if (!name.empty()) EnumFromName(name, names, v);
  }
  // A list of numbers of fixed (n > 0) or any (n = 0) length.
  void ReadVector(const std::string& key, std::vector<double>* v, size_t n, double lo, double hi);
  void ReadVector(const std::string& key, std::vector<double>* v, size_t n);  // any finite numbers
  // A nested mapping (empty if absent).
  StrictMap Map(const std::string& key);
  // A raw node for lists of mappings; marks the key as used.
  YAML::Node Node(const std::string& key);
  // Throws on the first key that was never read.
  void Finish() const;

  // Throws the violation of an options Check whose keys are relative to this mapping, as
  // "FILE:LINE: PATH.KEY: value TEXT is out of range I" (the value as the file wrote it)
  // or "FILE:LINE: PATH.KEY: message".
  [[noreturn]] void Throw(const Violation& v) const;
  // "FILE:LINE: PATH.KEY: message"
  std::string Error(const std::string& key, const std::string& message) const;
  std::string ErrorAt(const YAML::Node& node, const std::string& key_path, const std::string& message) const;
  const std::string& file() const { return file_; }
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  YAML::Node Get(const std::string& key);
  YAML::Node node_;
  std::string file_, path_;
  std::set<std::string> used_;
  std::vector<std::string> known_;  // keys asked for, in order
};

// Parses a text holding exactly one YAML document; syntax errors, a second
// document and a stray token before the first key (which yaml-cpp reads as an
// empty document) become InputError with the line.
YAML::Node ParseYaml(const std::string& text, const std::string& file);

// over laid on base, both YAML texts of one document: maps merge key by key, at any depth;
// anything else in over (a scalar, a list, a map over a non-map) replaces base's. Returns the
// merged document as YAML text. Syntax errors name base_file or over_file.
std::string OverlayYaml(const std::string& base, const std::string& base_file, const std::string& over,
                        const std::string& over_file);

}  // namespace gvo::tools
