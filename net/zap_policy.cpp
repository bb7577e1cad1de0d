#include "net/zap_policy.h"

#include "net/curve_keys.h"

namespace vrc::net {

void AllowedKeys::add(const std::string& z85, const std::string& name) {
  const auto [it, added] = names_.emplace(decode_key(z85, "the public key of " + name), name);
  // A shared key would make two peers one and the same to every check.
  if (!added) throw KeyError("the public key of " + name + " is listed for " + it->second + " too: give each its own");
}

const std::string* AllowedKeys::find(const std::string& binary32) const {
  const auto it = names_.find(binary32);
  return it == names_.end() ? nullptr : &it->second;
}

ZapDecision decide_zap(const std::vector<std::string>& request, const AllowedKeys& allowed) {
  // RFC 27 frame positions.
  enum { kVersion, kRequestId, kDomain, kAddress, kRoutingId, kMechanism, kCredentials };
  ZapDecision d;
  auto answer = [&](const char* code, const std::string& text) {
    d.reply = {"1.0", request.size() > kRequestId ? request[kRequestId] : "", code, text, d.name, ""};
    return d;
  };
  if (request.size() < kCredentials) return answer("500", "malformed ZAP request");
  if (request[kVersion] != "1.0") return answer("500", "unsupported ZAP version");
  d.address = request[kAddress];
  if (request[kMechanism] != "CURVE") return answer("400", "only CURVE connections are accepted");
  if (request.size() != kCredentials + 1 || request[kCredentials].size() != 32)
    return answer("400", "malformed CURVE credentials");
  d.key = encode_key(request[kCredentials]);
  const std::string* name = allowed.find(request[kCredentials]);
  if (!name) return answer("400", "public key not listed in the cluster config");
  d.accepted = true;
  d.name = *name;
  return answer("200", "OK");
}

}  // namespace vrc::net
