// ZeroMQ endpoints and slave names as configs and peers give them: a slave's
// Hello names where its neighbours reach it, and every slave connects there,
// so only the forms a connect can take are accepted; names go into logs,
// JSON and routing ids.
#pragma once

#include <string_view>

namespace vrc {

// tcp://HOST:PORT (HOST a name, an IPv4 address or [IPv6], PORT 1..65535) or ipc://PATH.
bool valid_endpoint(std::string_view endpoint);
// 1..64 letters, digits, '-', '_' and '.'.
bool valid_slave_name(std::string_view name);

}  // namespace vrc
