#include "image_read.h"

#include <stdexcept>

#include <OpenImageIO/imageio.h>

namespace vrc {

namespace {

// The first `channels` channels of every pixel, as `type`.
template <class T>
std::vector<T> read_pixels(const std::string& path, int channels, OIIO::TypeDesc type, int* width, int* height) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read (" + OIIO::geterror() + ")");
  const auto& spec = in->spec();
  *width = spec.width;
  *height = spec.height;
  std::vector<T> px(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!in->read_image(0, 0, 0, channels, type, px.data())) throw std::runtime_error(path + ": " + in->geterror());
  return px;
}

}  // namespace

std::vector<std::uint8_t> read_rgb8(const std::string& path, int* width, int* height) {
  return read_pixels<std::uint8_t>(path, 3, OIIO::TypeDesc::UINT8, width, height);
}

std::vector<float> read_rgba_float(const std::string& path, int* width, int* height) {
  return read_pixels<float>(path, 4, OIIO::TypeDesc::FLOAT, width, height);
}

}  // namespace vrc
