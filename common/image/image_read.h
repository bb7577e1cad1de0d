// Reading images back, for tests: through OpenImageIO, an independent
// decoder of what vrc writes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vrc {

// An image as 8-bit RGB (grey and palette images expanded). Throws std::runtime_error.
std::vector<std::uint8_t> read_rgb8(const std::string& path, int* width, int* height);
// An image as float RGBA (an EXR's own floats). Throws std::runtime_error.
std::vector<float> read_rgba_float(const std::string& path, int* width, int* height);

}  // namespace vrc
