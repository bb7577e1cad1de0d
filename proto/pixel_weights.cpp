#include "pixel_weights.h"

#include <cstring>

namespace vrc::proto {

void append_weights(std::vector<char>& out, std::span<const std::uint32_t> w, std::uint8_t bytes) {
  const std::size_t at = out.size();
  out.resize(at + w.size() * bytes);
  char* to = out.data() + at;
  if (bytes == kWideWeightBytes) {
    std::memcpy(to, w.data(), w.size_bytes());
    return;
  }
  for (std::size_t i = 0; i < w.size(); ++i) {
    const auto v = static_cast<std::uint16_t>(w[i]);
    std::memcpy(to + i * sizeof v, &v, sizeof v);
  }
}

void read_weights(const char* in, std::uint8_t bytes, std::span<std::uint32_t> out) {
  if (bytes == kWideWeightBytes) {
    std::memcpy(out.data(), in, out.size_bytes());
    return;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::uint16_t v;
    std::memcpy(&v, in + i * sizeof v, sizeof v);
    out[i] = v;
  }
}

}  // namespace vrc::proto
