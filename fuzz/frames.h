// The input of the state-machine fuzz targets: a sequence of messages, each
// with who sent it (or which link it came on), the time since the previous
// one and its encoded bytes. make_seeds writes real runs in this form; the
// fuzzer mutates the bytes, the senders, the timing and the order.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vrc::fuzz {

struct Frame {
  std::uint8_t who = 0;
  double dt_s = 0;
  std::string_view bytes;
};

// [who][dt in 10 ms][length, 4 bytes little-endian][bytes] ...; a length past
// the end takes what is left.
inline std::vector<Frame> split_frames(const std::uint8_t* data, std::size_t size) {
  std::vector<Frame> out;
  std::size_t at = 0;
  while (size - at >= 6) {
    Frame f;
    f.who = data[at];
    f.dt_s = data[at + 1] * 0.01;
    std::uint32_t n = 0;
    for (int i = 0; i < 4; ++i) n |= std::uint32_t{data[at + 2 + i]} << (8 * i);
    at += 6;
    const std::size_t take = std::min<std::size_t>(n, size - at);
    f.bytes = std::string_view(reinterpret_cast<const char*>(data + at), take);
    at += take;
    out.push_back(f);
  }
  return out;
}

inline void append_frame(std::string& out, std::uint8_t who, std::uint8_t dt_10ms, const std::string& bytes) {
  out += static_cast<char>(who);
  out += static_cast<char>(dt_10ms);
  for (int i = 0; i < 4; ++i) out += static_cast<char>((bytes.size() >> (8 * i)) & 0xff);
  out += bytes;
}

}  // namespace vrc::fuzz
