#include "endpoint.h"

#include <regex>
#include <string>

namespace vrc::proto {

bool valid_endpoint(std::string_view endpoint) {
  static const std::regex tcp(R"(tcp://([A-Za-z0-9]([A-Za-z0-9.-]{0,252})|\[[0-9A-Fa-f:.]{2,45}\]):([0-9]{1,5}))");
  static const std::regex ipc(R"(ipc://[^\x00-\x1f]{1,200})");
  if (endpoint.size() > 300) return false;
  const std::string s(endpoint);
  std::smatch m;
  if (std::regex_match(s, m, tcp)) {
    const int port = std::stoi(m[3].str());
    return port >= 1 && port <= 65535;
  }
  return std::regex_match(s, ipc);
}

}  // namespace vrc::proto
