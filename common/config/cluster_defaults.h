// The cluster's defaults, defined once: the config starts from them, and so
// do the cores' options and the messages that carry them.
#pragma once

#include <cstdint>

namespace vrc {

inline constexpr std::uint32_t kDefaultHeartbeatMs = 1000;
inline constexpr std::uint32_t kDefaultLiveness = 3;                // heartbeats missed before a peer counts as lost
inline constexpr std::uint32_t kDefaultProcesses = 40;              // Number_Of_Processes per slave
inline constexpr std::uint32_t kDefaultMinimumCooperateLimit = 10;  // Minimum_Cooperate_Limit

}  // namespace vrc
