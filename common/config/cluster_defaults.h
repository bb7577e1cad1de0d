// The cluster's defaults, defined once: the config starts from them, and so
// do the cores' options and the messages that carry them.
#pragma once

#include <cstdint>

namespace vrc {

inline constexpr std::uint32_t kDefaultHeartbeatMs = 1000;
inline constexpr std::uint32_t kDefaultLiveness = 3;                // heartbeats missed before a peer counts as lost
inline constexpr std::uint32_t kDefaultProcesses = 40;              // Number_Of_Processes per slave
inline constexpr std::uint32_t kDefaultMinimumCooperateLimit = 10;  // Minimum_Cooperate_Limit

// cluster.pack_pixels: how slaves pack the colours and weights of their
// results, which the master relays so to the client (proto/pixel_packing.h,
// whose kPlain, kDeflated and kLz4 these are on the wire). LZ4 by default:
// a fifth of the bytes on the sample CT or less, for about 1 % of the
// slaves' CPU (perf) and 2-3.5 ms of the master's a 2048 x 2048 frame; at 64
// slaves over 10 Gbit/s it lifted bench/scale's E(64) from 0.41 to 0.50-0.52,
// and on loopback and a 1 Gbit/s LAN bench/network could not tell it from plain.
enum class PixelPacking : std::uint8_t { Plain = 0, Deflate = 1, Lz4 = 2 };
inline constexpr PixelPacking kDefaultPixelPacking = PixelPacking::Lz4;

}  // namespace vrc
