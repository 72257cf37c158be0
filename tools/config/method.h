// The estimators a scenario, a job or a tuning space may name, as one enum.
#pragma once

#include <string>
#include <vector>

namespace gvo::tools {

// kExternal: a user's own estimator, a command run on the dataset (tools/pipeline/external.h);
// it has no name in MethodNames(), so `estimators: [external]` is not a method.
enum class Method { kSpp, kDoppler, kTdcp, kTdcpBatch, kVo, kTdcpVo, kTdcpVoTight, kExternal };

// spp, doppler, tdcp, tdcp_batch, vo, tdcp+vo, tdcp+vo_tight: in enum order (the built-in ones).
const std::vector<std::string>& MethodNames();
// The name of a method; "external" for kExternal.
const std::string& MethodName(Method m);
// "spp, doppler, ..., tdcp+vo_tight": the names for a message.
std::string MethodList();
// False for a name that is none of MethodNames().
bool ParseMethod(const std::string& name, Method* m);

// The methods that run VO on the dataset's stereo images (vo, tdcp+vo, tdcp+vo_tight).
bool NeedsStereo(Method m);
// The same for a method's name (false for an unknown name).
bool NeedsStereo(const std::string& method);

}  // namespace gvo::tools
