#include "common/config/endpoint.h"

#include <algorithm>
#include <cctype>
#include <regex>
#include <string>

namespace vrc {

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

bool valid_slave_name(std::string_view name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

}  // namespace vrc
