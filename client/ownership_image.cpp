#include "ownership_image.h"

#include "common/image/png_write.h"

namespace vrc::cli {

namespace {
// Tableau 10, then its light variants: neighbours (positions i and i+1, whose
// pixels meet in the image) always differ clearly in hue.
constexpr std::array<std::array<std::uint8_t, 3>, kOwnerColors> kPalette{{
    {31, 119, 180},  {255, 127, 14},  {44, 160, 44},   {214, 39, 40},   {148, 103, 189},
    {140, 86, 75},   {227, 119, 194}, {127, 127, 127}, {188, 189, 34},  {23, 190, 207},
    {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {255, 152, 150}, {197, 176, 213},
    {196, 156, 148}, {247, 182, 210}, {199, 199, 199}, {219, 219, 141}, {158, 218, 229},
}};
}  // namespace

std::array<std::uint8_t, 3> owner_color(std::uint32_t position) { return kPalette[owner_index(position)]; }

void write_ownership_image(const std::string& path, int width, int height, std::span<const std::uint8_t> indices) {
  // A palette PNG indexed by the bytes themselves: no pass to expand them,
  // and a third of the bytes to compress.
  write_png_palette(path, width, height, indices.data(), {kPalette.begin(), kPalette.end()});
}

}  // namespace vrc::cli
