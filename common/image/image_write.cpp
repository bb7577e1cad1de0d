#include "common/image/image_write.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "common/image/exr_write.h"
#include "common/image/orientation_marker.h"
#include "common/image/png_write.h"

namespace vrc {

namespace {

std::string extension(const std::string& path) {
  auto ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// The same bytes a cluster's slaves send for a PNG job.
std::vector<std::uint8_t> encoded(const Image& img, PixelFormat f) {
  const std::size_t bpp = bytes_per_pixel(f);
  std::vector<std::uint8_t> bytes(img.pixels.size() * bpp);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    encode_pixel(f, img.pixels[i], reinterpret_cast<char*>(&bytes[bpp * i]));
  return bytes;
}

}  // namespace

// A name that says one format must not get another one's bytes.
void check_png_path(const std::string& path) {
  if (extension(path) != ".png") throw std::runtime_error(path + ": this image is written as PNG: name it .png");
}

void check_color_image_path(const std::string& path) {
  const std::string ext = extension(path);
  if (ext != ".png" && ext != ".exr")
    throw std::runtime_error(path + ": vrc writes .png (8-bit RGB) or .exr (float RGBA) images, not " +
                             (ext.empty() ? std::string("a name without an extension") : "'" + ext + "'"));
}

void write_color_image(const std::string& path, const Image& img, const Camera* marker, PixelFormat png) {
  check_color_image_path(path);
  if (extension(path) == ".exr") {
    write_exr(path, img);
    return;
  }
  if (png == PixelFormat::Rgba8) {
    write_rgba8(path, img.width, img.height, encoded(img, PixelFormat::Rgba8));
    return;
  }
  check_png_path(path);
  write_png(path, img.width, img.height, 3, png_rgb8(img, marker).data());
}

std::vector<std::uint8_t> png_rgb8(const Image& img, const Camera* marker) {
  std::vector<std::uint8_t> rgb = encoded(img, PixelFormat::Rgb8);
  if (marker) draw_orientation_marker(rgb, img.width, img.height, *marker);
  return rgb;
}

std::vector<std::uint8_t> marked_rgb8(std::span<const std::uint8_t> rgb, int width, int height, const Camera* marker) {
  std::vector<std::uint8_t> out(rgb.begin(), rgb.end());
  if (marker) draw_orientation_marker(out, width, height, *marker);
  return out;
}

void write_weight_image(const std::string& path, int width, int height, std::span<const std::uint32_t> cost) {
  const std::uint32_t hi = cost.empty() ? 1 : std::max<std::uint32_t>(1, *std::max_element(cost.begin(), cost.end()));
  const auto level = [hi](std::uint64_t c) { return static_cast<std::uint8_t>(255 - (c * 255 + hi / 2) / hi); };
  std::vector<std::uint8_t> grey(cost.size());
  // Costs are small numbers (a few hundred units for the sample CT): one
  // division per distinct cost instead of one per pixel.
  if (hi < cost.size()) {
    std::vector<std::uint8_t> of(std::size_t{hi} + 1);
    for (std::uint32_t c = 0; c <= hi; ++c) of[c] = level(c);
    for (std::size_t i = 0; i < cost.size(); ++i) grey[i] = of[cost[i]];
  } else {
    for (std::size_t i = 0; i < cost.size(); ++i) grey[i] = level(cost[i]);
  }
  check_png_path(path);
  write_png(path, width, height, 1, grey.data());
}

void write_rgb8(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb,
                const Camera* marker) {
  check_png_path(path);
  if (!marker) {
    write_png(path, width, height, 3, rgb.data());
    return;
  }
  write_png(path, width, height, 3, marked_rgb8(rgb, width, height, marker).data());
}

void write_rgba8(const std::string& path, int width, int height, std::span<const std::uint8_t> rgba) {
  check_png_path(path);
  write_png(path, width, height, 4, rgba.data());
}

}  // namespace vrc
