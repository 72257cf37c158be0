// Enums written by name in files: a list of names in the enum's order (index i names the value
// i), the name of a value, and the value of a name. The readers (tools/io/yaml_util.h) and the
// writers (run.json, solution.json) take the same list, so a name is spelt once.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace gvo {

template <class E>
const std::string& EnumName(E v, const std::vector<std::string>& names) {
  return names.at(static_cast<size_t>(v));
}

// False (and *v untouched) for a name not in the list.
template <class E>
bool EnumFromName(const std::string& name, const std::vector<std::string>& names, E* v) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) {
      *v = static_cast<E>(i);
      return true;
    }
  return false;
}

}  // namespace gvo
