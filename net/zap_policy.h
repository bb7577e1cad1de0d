// Who may connect to a CURVE server socket: the decision of the ZAP handler
// (ZeroMQ RFC 27), as a pure function of the request's frames, so it is tested
// without sockets. Only CURVE, and only the public keys listed in the config.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace vrc::net {

// Public keys by their 32 bytes, each with the name it is listed under ("slave
// slave-2", "client alice"), which becomes the connection's ZAP user id.
class AllowedKeys {
 public:
  // Throws KeyError if `z85` is not a key or is listed already.
  void add(const std::string& z85, const std::string& name);
  const std::string* find(const std::string& binary32) const;
  std::size_t size() const { return names_.size(); }

 private:
  std::map<std::string, std::string> names_;
};

struct ZapDecision {
  bool accepted = false;
  std::string address;             // the peer's IP address, for the log
  std::string key;                 // its public key in Z85, if it offered one
  std::string name;                // its listed name, if accepted
  std::vector<std::string> reply;  // the six frames to send back; [3] is the reason
};

// `request`: version, request id, domain, address, routing id, mechanism, credentials...
ZapDecision decide_zap(const std::vector<std::string>& request, const AllowedKeys& allowed);

}  // namespace vrc::net
