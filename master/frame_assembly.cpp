#include "frame_assembly.h"

#include <algorithm>
#include <cstring>

namespace vrc::master {

FrameAssembly::FrameAssembly(std::uint32_t width, std::uint32_t height)
    : colors_(std::size_t{width} * height), weights_(colors_.size()), owners_(colors_.size(), 0) {}

std::string FrameAssembly::add(const proto::ComputationResult& r, std::uint8_t position) {
  std::uint64_t total = 0;
  for (const auto& range : r.ranges) {
    if (std::uint64_t{range.first} + range.count > colors_.size()) return "pixel range outside the image";
    total += range.count;
  }
  if (r.colors.size() != total * sizeof(PixelColor) || r.weights.size() != total * sizeof(std::uint32_t))
    return "colour or weight bytes do not match the pixel ranges";
  std::size_t i = 0;
  for (const auto& range : r.ranges)
    for (std::uint32_t p = range.first; p < range.first + range.count; ++p, ++i) {
      if (owners_[p]) continue;
      std::memcpy(&colors_[p], r.colors.data() + i * sizeof(PixelColor), sizeof(PixelColor));
      std::memcpy(&weights_[p], r.weights.data() + i * sizeof(std::uint32_t), sizeof(std::uint32_t));
      owners_[p] = static_cast<std::uint8_t>(position + 1);
      ++received_;
    }
  return {};
}

std::uint32_t FrameAssembly::computed_by(std::uint8_t position) const {
  return static_cast<std::uint32_t>(std::count(owners_.begin(), owners_.end(), static_cast<std::uint8_t>(position + 1)));
}

}  // namespace vrc::master

namespace vrc::master {

proto::PixelRange FrameAssembly::missing_span() const {
  const auto first = std::find(owners_.begin(), owners_.end(), 0);
  if (first == owners_.end()) return {0, 0};
  const auto last = std::find(owners_.rbegin(), owners_.rend(), 0).base();
  return {static_cast<std::uint32_t>(first - owners_.begin()), static_cast<std::uint32_t>(last - first)};
}

}  // namespace vrc::master
