// What `--version` prints, for the client and both daemons: the release and
// the protocol it speaks (a peer of another protocol is refused).
#pragma once

#include <string>

#include "messages.h"

namespace vrc::proto {

inline std::string version_text(const std::string& program) {
  return program + " " + VRC_VERSION + " (protocol " + std::to_string(kProtocolVersion) + ")";
}

}  // namespace vrc::proto
