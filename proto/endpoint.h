// ZeroMQ endpoints as peers announce them: a slave's Hello names where its
// neighbours reach it, and every slave connects there, so the master accepts
// only the forms a connect can take.
#pragma once

#include <string_view>

namespace vrc::proto {

// tcp://HOST:PORT (HOST a name, an IPv4 address or [IPv6], PORT 1..65535) or ipc://PATH.
bool valid_endpoint(std::string_view endpoint);

}  // namespace vrc::proto
