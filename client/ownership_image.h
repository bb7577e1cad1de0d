// Which slave computed each pixel, as a picture (the paper's Figures 3, 5, 6
// and 7): one fixed, distinct colour per slave position, up to down.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vrc::cli {

// The colour of the slave at `position` (0: the top of the image). Twenty
// distinct colours, then they repeat; 255 (no owner) is black.
std::array<std::uint8_t, 3> owner_color(std::uint8_t position);

// Writes a row-major owner map as a PNG of those colours. Throws std::runtime_error.
void write_ownership_image(const std::string& path, int width, int height, std::span<const std::uint8_t> owners);

}  // namespace vrc::cli
