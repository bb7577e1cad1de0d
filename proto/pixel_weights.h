// Pixel weights (cost units, the paper's weights) as ComputationResult and
// FrameDelivery carry them: 2 bytes a pixel when every weight of the message
// fits in 16 bits, else 4, in the hosts' byte order as the colours. The
// sample CT's pixels cost at most a few hundred units, so a uint32 is mostly
// zeros: 16 bits take 0.5 MB off each 512 x 512 frame each way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vrc::proto {

inline constexpr std::uint8_t kNarrowWeightBytes = 2, kWideWeightBytes = 4;

inline bool valid_weight_bytes(std::uint8_t b) { return b == kNarrowWeightBytes || b == kWideWeightBytes; }
// The width a message of weights up to `max_weight` travels in.
inline std::uint8_t weight_bytes_for(std::uint32_t max_weight) {
  return max_weight <= 0xffffu ? kNarrowWeightBytes : kWideWeightBytes;
}

// Appends `w` in `bytes` (2 or 4) a weight; each must fit.
void append_weights(std::vector<char>& out, std::span<const std::uint32_t> w, std::uint8_t bytes);
// Reads `out.size()` weights of `bytes` a weight from `in`, which holds at least that many.
void read_weights(const char* in, std::uint8_t bytes, std::span<std::uint32_t> out);

}  // namespace vrc::proto
