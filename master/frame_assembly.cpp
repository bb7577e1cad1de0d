#include "frame_assembly.h"

#include <algorithm>
#include <cstring>

namespace vrc::master {

FrameAssembly::FrameAssembly(std::uint32_t width, std::uint32_t height, PixelFormat format)
    : bpp_(bytes_per_pixel(format)),
      colors_(std::size_t{width} * height * bpp_),
      weights_(std::size_t{width} * height),
      owners_(weights_.size(), 0) {}

std::string FrameAssembly::add(const proto::ComputationResult& r, std::uint8_t position) {
  std::uint64_t total = 0;
  for (const auto& range : r.ranges) {
    if (std::uint64_t{range.first} + range.count > owners_.size()) return "pixel range outside the image";
    total += range.count;
  }
  if (r.colors.size() != total * bpp_ || r.weights.size() != total * sizeof(std::uint32_t))
    return "colour or weight bytes do not match the pixel ranges";
  const auto owner = static_cast<std::uint8_t>(position + 1);
  std::size_t i = 0;  // the result's pixel at range pixel p
  for (const auto& range : r.ranges) {
    const std::uint32_t end = range.first + range.count;
    // Copied in runs of pixels not yet held: nearly always the whole range.
    for (std::uint32_t p = range.first; p < end;) {
      if (owners_[p]) {
        ++p, ++i;
        continue;
      }
      std::uint32_t q = p;
      while (q < end && !owners_[q]) ++q;
      const std::size_t n = q - p;
      std::memcpy(&colors_[p * bpp_], r.colors.data() + i * bpp_, n * bpp_);
      std::memcpy(&weights_[p], r.weights.data() + i * sizeof(std::uint32_t), n * sizeof(std::uint32_t));
      std::fill_n(&owners_[p], n, owner);
      received_ += static_cast<std::uint32_t>(n);
      computed_[position] += static_cast<std::uint32_t>(n);
      i += n;
      p = q;
    }
  }
  return {};
}

proto::PixelRange FrameAssembly::missing_span() const {
  const auto first = std::find(owners_.begin(), owners_.end(), 0);
  if (first == owners_.end()) return {0, 0};
  const auto last = std::find(owners_.rbegin(), owners_.rend(), 0).base();
  return {static_cast<std::uint32_t>(first - owners_.begin()), static_cast<std::uint32_t>(last - first)};
}

}  // namespace vrc::master
