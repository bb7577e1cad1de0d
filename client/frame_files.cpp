#include "frame_files.h"

#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "common/image_write.h"
#include "ownership_image.h"

namespace vrc::cli {

std::string check_delivery(const proto::FrameDelivery& d) {
  const std::uint64_t pixels = std::uint64_t{d.width} * d.height;
  if (d.width < 1 || d.height < 1 || pixels > (std::uint64_t{1} << 31)) return fmt::format("size {}x{}", d.width, d.height);
  if (d.colors.size() != pixels * sizeof(PixelColor))
    return fmt::format("{} colour bytes for {} pixels", d.colors.size(), pixels);
  if (d.owners.size() != pixels) return fmt::format("{} owner bytes for {} pixels", d.owners.size(), pixels);
  if (d.weights.size() != pixels * sizeof(std::uint32_t))
    return fmt::format("{} weight bytes for {} pixels", d.weights.size(), pixels);
  return {};
}

FrameFiles write_frame_files(const std::filesystem::path& dir, const proto::FrameDelivery& d) {
  if (const std::string bad = check_delivery(d); !bad.empty())
    throw std::runtime_error(fmt::format("frame {} from the master is malformed: {}", d.frame, bad));
  const auto w = static_cast<int>(d.width), h = static_cast<int>(d.height);
  Image img;
  img.width = w;
  img.height = h;
  img.pixels.resize(static_cast<std::size_t>(w) * h);
  std::memcpy(img.pixels.data(), d.colors.data(), d.colors.size());
  img.cost.resize(img.pixels.size());
  std::memcpy(img.cost.data(), d.weights.data(), d.weights.size());
  std::vector<std::uint8_t> owners(d.owners.begin(), d.owners.end());

  FrameFiles f;
  f.frame = (dir / fmt::format("frame_{:04d}.png", d.frame)).string();
  f.ownership = (dir / fmt::format("ownership_{:04d}.png", d.frame)).string();
  f.weights = (dir / fmt::format("weights_{:04d}.png", d.frame)).string();
  write_color_image(f.frame, img);
  write_ownership_image(f.ownership, w, h, owners);
  write_weight_image(f.weights, w, h, img.cost);
  return f;
}

}  // namespace vrc::cli
