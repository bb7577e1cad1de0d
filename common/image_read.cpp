#include "image_read.h"

#include <stdexcept>

#include <OpenImageIO/imageio.h>

namespace vrc {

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
