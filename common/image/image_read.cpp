#include "common/image/image_read.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <stdexcept>

namespace vrc {

namespace {

// Up to `channels` channels of every pixel, as `type`; *got says how many
// the file has of them (OpenImageIO hands over only the file's own).
template <class T>
std::vector<T> read_pixels(const std::string& path, int channels, OIIO::TypeDesc type, int* width, int* height,
                           int* got) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read (" + OIIO::geterror() + ")");
  const auto& spec = in->spec();
  *width = spec.width;
  *height = spec.height;
  *got = std::min(channels, spec.nchannels);
  std::vector<T> px(static_cast<std::size_t>(spec.width) * spec.height * *got);
  if (!in->read_image(0, 0, 0, *got, type, px.data())) throw std::runtime_error(path + ": " + in->geterror());
  return px;
}

}  // namespace

std::vector<std::uint8_t> read_rgb8(const std::string& path, int* width, int* height) {
  int got = 0;
  std::vector<std::uint8_t> px = read_pixels<std::uint8_t>(path, 3, OIIO::TypeDesc::UINT8, width, height, &got);
  if (got == 3) return px;
  // Grey, or grey and alpha: the grey level into all three.
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(*width) * *height * 3);
  for (std::size_t i = 0; i < rgb.size() / 3; ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = px[i * got];
  return rgb;
}

std::vector<float> read_rgba_float(const std::string& path, int* width, int* height) {
  int got = 0;
  std::vector<float> px = read_pixels<float>(path, 4, OIIO::TypeDesc::FLOAT, width, height, &got);
  if (got != 4) throw std::runtime_error(path + ": not an RGBA image");
  return px;
}

}  // namespace vrc
