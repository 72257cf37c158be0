#include "tools/config/method.h"

namespace gvo::tools {

const std::vector<std::string>& MethodNames() {
  static const std::vector<std::string> names = {"spp", "doppler", "tdcp", "tdcp_batch", "vo", "tdcp+vo",
                                                 "tdcp+vo_tight"};
  return names;
}

const std::string& MethodName(Method m) {
  static const std::string external = "external";
  return m == Method::kExternal ? external : MethodNames()[static_cast<size_t>(m)];
}

std::string MethodList() {
  std::string s;
  for (const auto& n : MethodNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool ParseMethod(const std::string& name, Method* m) {
  const auto& names = MethodNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) {
      *m = static_cast<Method>(i);
      return true;
    }
  return false;
}

bool NeedsStereo(Method m) { return m == Method::kVo || m == Method::kTdcpVo || m == Method::kTdcpVoTight; }

bool NeedsStereo(const std::string& method) {
  Method m;
  return ParseMethod(method, &m) && NeedsStereo(m);
}

}  // namespace gvo::tools
