#include "frame_assembly.h"

#include <algorithm>
#include <cstring>
#include <span>

#include "proto/pixel_weights.h"

namespace vrc::master {

FrameAssembly::FrameAssembly(std::uint32_t width, std::uint32_t height, PixelFormat format)
    : bpp_(bytes_per_pixel(format)),
      colors_(std::size_t{width} * height * bpp_),
      weights_(std::size_t{width} * height),
      held_(weights_.size(), 0) {}

std::string FrameAssembly::add(const proto::ComputationResult& r, std::uint8_t position) {
  std::uint64_t total = 0;
  for (const auto& range : r.ranges) {
    if (std::uint64_t{range.first} + range.count > held_.size()) return "pixel range outside the image";
    total += range.count;
  }
  if (!proto::valid_weight_bytes(r.weight_bytes)) return "weights are 2 or 4 bytes a pixel";
  if (r.colors.size() != total * bpp_ || r.weights.size() != total * r.weight_bytes)
    return "colour or weight bytes do not match the pixel ranges";
  std::size_t i = 0;  // the result's pixel at range pixel p
  for (const auto& range : r.ranges) {
    const std::uint32_t end = range.first + range.count;
    // Copied in runs of pixels not yet held: nearly always the whole range.
    for (std::uint32_t p = range.first; p < end;) {
      if (held_[p]) {
        ++p, ++i;
        continue;
      }
      std::uint32_t q = p;
      while (q < end && !held_[q]) ++q;
      const std::size_t n = q - p;
      std::memcpy(&colors_[p * bpp_], r.colors.data() + i * bpp_, n * bpp_);
      proto::read_weights(r.weights.data() + i * r.weight_bytes, r.weight_bytes, std::span(&weights_[p], n));
      std::fill_n(&held_[p], n, std::uint8_t{1});
      runs_.push_back({p, static_cast<std::uint32_t>(n), position});
      received_ += static_cast<std::uint32_t>(n);
      computed_[position] += static_cast<std::uint32_t>(n);
      i += n;
      p = q;
    }
  }
  return {};
}

proto::PixelRange FrameAssembly::missing_span() const {
  const auto first = std::find(held_.begin(), held_.end(), 0);
  if (first == held_.end()) return {0, 0};
  const auto last = std::find(held_.rbegin(), held_.rend(), 0).base();
  return {static_cast<std::uint32_t>(first - held_.begin()), static_cast<std::uint32_t>(last - first)};
}

std::vector<proto::OwnerRun> FrameAssembly::owner_runs() const {
  std::vector<proto::OwnerRun> sorted = runs_;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<proto::OwnerRun> out;
  for (const auto& run : sorted) {
    if (!out.empty() && out.back().position == run.position && out.back().first + out.back().count == run.first)
      out.back().count += run.count;
    else
      out.push_back(run);
  }
  return out;
}

}  // namespace vrc::master
