#include "frame_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <regex>
#include <stdexcept>

#include "common/image/image_write.h"
#include "ownership_image.h"

namespace vrc::cli {

namespace {
// A message's byte buffer as the unsigned bytes an image writer takes (no copy).
std::span<const std::uint8_t> bytes(const std::vector<char>& v) {
  return {reinterpret_cast<const std::uint8_t*>(v.data()), v.size()};
}
// A float RGBA frame as the image writers take it.
Image float_image(const DeliveredFrame& d) {
  Image img;
  img.width = static_cast<int>(d.width);
  img.height = static_cast<int>(d.height);
  img.pixels.resize(std::size_t{d.width} * d.height);
  std::memcpy(img.pixels.data(), d.colors.data(), d.colors.size());
  return img;
}
}  // namespace

std::string check_delivery(const DeliveredFrame& d, PixelFormat format) {
  const std::uint64_t pixels = std::uint64_t{d.width} * d.height;
  if (d.width < 1 || d.height < 1 || pixels > (std::uint64_t{1} << 31))
    return fmt::format("size {}x{}", d.width, d.height);
  if (d.pixel_format != static_cast<std::uint8_t>(format))
    return fmt::format("pixel format {} where {} was asked for", d.pixel_format, static_cast<int>(format));
  if (d.colors.size() != pixels * bytes_per_pixel(format))
    return fmt::format("{} colour bytes for {} pixels", d.colors.size(), pixels);
  std::uint64_t covered = 0;  // the runs must tile the image in pixel order
  for (const auto& run : d.owners) {
    if (run.first != covered || run.count == 0 || run.count > pixels - covered)
      return fmt::format("an owner run of pixels {}+{} where pixel {} of {} was due", run.first, run.count, covered,
                         pixels);
    covered += run.count;
  }
  if (covered != pixels) return fmt::format("owner runs cover {} of {} pixels", covered, pixels);
  if (d.weights.size() != pixels) return fmt::format("{} weights for {} pixels", d.weights.size(), pixels);
  return {};
}

FrameFiles write_frame_files(const std::filesystem::path& dir, const DeliveredFrame& d, PixelFormat format,
                             const Camera* marker, PixelFormat png) {
  if (const std::string bad = check_delivery(d, format); !bad.empty())
    throw std::runtime_error(fmt::format("frame {} from the master is malformed: {}", d.frame, bad));
  const auto w = static_cast<int>(d.width), h = static_cast<int>(d.height);
  const std::size_t pixels = std::size_t{d.width} * d.height;
  FrameFiles f;
  const auto name = [&](const char* what, const char* ext) {
    return (dir / fmt::format("{}_{:04d}.{}", what, d.frame, ext)).string();
  };
  f.frame = name("frame", "png");
  f.ownership = name("ownership", "png");
  f.weights = name("weights", "png");
  if (format == PixelFormat::Rgb8) {
    // Already the PNG's bytes, quantised by the slaves.
    write_rgb8(f.frame, w, h, bytes(d.colors), marker);
  } else if (format == PixelFormat::Rgba8) {
    write_rgba8(f.frame, w, h, bytes(d.colors));
  } else {
    const Image img = float_image(d);
    f.exr = name("frame", "exr");
    write_color_image(f.frame, img, marker, png);
    write_color_image(f.exr, img);
  }
  std::vector<std::uint8_t> owners(pixels);
  for (const auto& run : d.owners) std::fill_n(owners.begin() + run.first, run.count, cli::owner_index(run.position));
  write_ownership_image(f.ownership, w, h, owners);
  write_weight_image(f.weights, w, h, d.weights);
  f.weights_max = d.weights.empty() ? 0 : *std::max_element(d.weights.begin(), d.weights.end());
  return f;
}

std::vector<std::uint8_t> frame_rgb8(const DeliveredFrame& d, PixelFormat format, const Camera* marker) {
  if (format == PixelFormat::Rgb8)
    return marked_rgb8(bytes(d.colors), static_cast<int>(d.width), static_cast<int>(d.height), marker);
  if (format != PixelFormat::RgbaF32) throw std::logic_error("frame_rgb8: not a frame of RGB colours");
  return png_rgb8(float_image(d), marker);
}

std::vector<std::filesystem::path> job_files_in(const std::filesystem::path& dir) {
  const std::regex numbered("(frame|ownership|weights)_[0-9]{4,}[.](png|exr)");
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(dir, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name == "stats.json" || std::regex_match(name, numbered)) out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vrc::cli
