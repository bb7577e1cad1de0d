// --master's check, for every command that takes one: the form a ZeroMQ
// connect takes, said at once (libzmq would only say "Invalid argument").
#pragma once

#include <string>

#include "common/config/endpoint.h"

namespace vrc::cli {

inline std::string check_endpoint(const std::string& e) {
  return valid_endpoint(e) ? std::string() : "'" + e + "' is not an endpoint: give tcp://HOST:PORT or ipc://PATH";
}

}  // namespace vrc::cli
