// Which slave computed each pixel, as a picture (the paper's Figures 3, 5, 6
// and 7): one fixed, distinct colour per slave position, up to down.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vrc::cli {

// Twenty distinct colours, then they repeat: a frame may have thousands of
// slaves, and only neighbours' pixels meet.
inline constexpr std::uint8_t kOwnerColors = 20;

// The palette index of the slave at `position` (0: the top of the image).
inline std::uint8_t owner_index(std::uint32_t position) { return static_cast<std::uint8_t>(position % kOwnerColors); }
// The colour of the slave at `position`.
std::array<std::uint8_t, 3> owner_color(std::uint32_t position);

// Writes a row-major map of owner_index()es as a PNG of their colours. Throws std::runtime_error.
void write_ownership_image(const std::string& path, int width, int height, std::span<const std::uint8_t> indices);

}  // namespace vrc::cli
