#include "frame_pixels.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <span>

#include "proto/pixel_packing.h"
#include "proto/pixel_weights.h"
#include "proto/stats_json.h"

namespace vrc::cli {

FramePixels::FramePixels(std::uint32_t width, std::uint32_t height, PixelFormat format)
    : width_(width),
      height_(height),
      format_(format),
      bpp_(bytes_per_pixel(format)),
      colors_(std::size_t{width} * height * bpp_),
      weights_(std::size_t{width} * height),
      placed_(std::size_t{width} * height, 0) {}

std::string FramePixels::add(proto::ComputationResult r) {
  const std::uint64_t image = std::uint64_t{width_} * height_, pixels = proto::pixel_count(r.ranges);
  if (const std::string bad = proto::unpack_result(r, image, bpp_); !bad.empty()) return bad;
  if (r.colors.size() != pixels * bpp_ || r.weights.size() != pixels * r.weight_bytes)
    return "colour or weight bytes do not match the pixel ranges";
  // Every range is checked before any pixel is placed: a bad result changes nothing.
  std::uint8_t* placed = placed_.data();
  for (std::size_t k = 0; k < r.ranges.size(); ++k) {
    const proto::PixelRange range = r.ranges[k];
    const bool inside = std::uint64_t{range.first} + range.count <= image;
    // Flagged as it goes, so that ranges of this result that overlap are caught too.
    if (inside && std::none_of(placed + range.first, placed + range.first + range.count, [](auto p) { return p; })) {
      std::fill_n(placed + range.first, range.count, 1);
      continue;
    }
    for (std::size_t u = 0; u < k; ++u) std::fill_n(placed + r.ranges[u].first, r.ranges[u].count, 0);
    return inside ? fmt::format("pixels {}+{} came twice", range.first, range.count)
                  : std::string("a pixel range outside the image");
  }
  std::size_t i = 0;
  for (const auto& range : r.ranges) {
    // By pointer, not index: an empty range may begin at the image's end.
    std::memcpy(colors_.data() + std::size_t{range.first} * bpp_, r.colors.data() + i * bpp_,
                std::size_t{range.count} * bpp_);
    proto::read_weights(r.weights.data() + i * r.weight_bytes, r.weight_bytes,
                        std::span(weights_.data() + range.first, range.count));
    i += range.count;
  }
  count_ += pixels;
  return {};
}

std::string FramePixels::finish(proto::FrameDelivery d, DeliveredFrame& out) {
  if (d.width != width_ || d.height != height_ || d.pixel_format != static_cast<std::uint8_t>(format_))
    return fmt::format("its size or pixel format ({}x{}, {}) is not the job's", d.width, d.height, d.pixel_format);
  if (count_ != std::uint64_t{width_} * height_)
    return fmt::format("{} of its {} pixels came", count_, std::uint64_t{width_} * height_);
  std::string stats = proto::frame_stats_json(d);
  out = {d.job,
         d.frame,
         d.width,
         d.height,
         d.pixel_format,
         std::move(colors_),
         std::move(weights_),
         std::move(d.owners),
         std::move(stats)};
  return {};
}

}  // namespace vrc::cli
