#include "image_write.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <OpenImageIO/imageio.h>

namespace vrc {

std::uint8_t to_8bit(float v) {
  if (!(v > 0.0f)) return 0;  // also NaN
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(v * 255.0f + 0.5f);
}

namespace {

void write_pixels(const std::string& path, int width, int height, int channels, OIIO::TypeDesc type,
                  const void* data) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": cannot write this image format (" + OIIO::geterror() + ")");
  OIIO::ImageSpec spec(width, height, channels, type);
  // An orbit writes three PNGs a frame on the cores that render it. zlib's
  // fastest level with libpng's Up filter alone (0x20) wrote a 512x512 CT
  // frame in a third of the time of the defaults (level 6, every filter
  // tried per row), for a file 11% larger. The pixels are the same.
  spec.attribute("png:compressionLevel", 1);
  spec.attribute("png:filter", 0x20);
  if (!out->open(path, spec) || !out->write_image(type, data) || !out->close())
    throw std::runtime_error(path + ": " + out->geterror());
}

bool is_exr(const std::string& path) {
  auto ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".exr";
}

}  // namespace

void write_color_image(const std::string& path, const Image& img) {
  if (is_exr(path)) {
    write_pixels(path, img.width, img.height, 4, OIIO::TypeDesc::FLOAT, img.pixels.data());
    return;
  }
  std::vector<std::uint8_t> rgb(img.pixels.size() * 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    rgb[3 * i] = to_8bit(img.pixels[i].r);
    rgb[3 * i + 1] = to_8bit(img.pixels[i].g);
    rgb[3 * i + 2] = to_8bit(img.pixels[i].b);
  }
  write_rgb8(path, img.width, img.height, rgb);
}

void write_weight_image(const std::string& path, int width, int height, const std::vector<std::uint32_t>& cost) {
  const std::uint32_t hi = cost.empty() ? 1 : std::max<std::uint32_t>(1, *std::max_element(cost.begin(), cost.end()));
  std::vector<std::uint8_t> grey(cost.size());
  for (std::size_t i = 0; i < cost.size(); ++i)
    grey[i] = static_cast<std::uint8_t>(255 - (static_cast<std::uint64_t>(cost[i]) * 255 + hi / 2) / hi);
  write_pixels(path, width, height, 1, OIIO::TypeDesc::UINT8, grey.data());
}

void write_rgb8(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  write_pixels(path, width, height, 3, OIIO::TypeDesc::UINT8, rgb.data());
}

std::vector<std::uint8_t> read_rgb8(const std::string& path, int* width, int* height) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read (" + OIIO::geterror() + ")");
  const auto& spec = in->spec();
  *width = spec.width;
  *height = spec.height;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(spec.width) * spec.height * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, rgb.data())) throw std::runtime_error(path + ": " + in->geterror());
  return rgb;
}

}  // namespace vrc
