// PNG files through libpng, which loads in a millisecond (OpenImageIO, which
// maps and relocates hundreds of libraries at start-up, is kept for EXR).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vrc {

// 8-bit grey (channels 1), RGB (3) or RGBA (4), rows top to bottom. Throws std::runtime_error.
void write_png(const std::string& path, int width, int height, int channels, const std::uint8_t* pixels);
// 8-bit indices into `palette` (at most 256 colours).
void write_png_palette(const std::string& path, int width, int height, const std::uint8_t* indices,
                       const std::vector<std::array<std::uint8_t, 3>>& palette);

}  // namespace vrc
