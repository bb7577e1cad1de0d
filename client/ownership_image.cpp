#include "ownership_image.h"

#include "common/png_write.h"

namespace vrc::cli {

namespace {
// Tableau 10, then its light variants: neighbours (positions i and i+1, whose
// pixels meet in the image) always differ clearly in hue.
constexpr std::array<std::array<std::uint8_t, 3>, 20> kPalette{{
    {31, 119, 180},  {255, 127, 14},  {44, 160, 44},   {214, 39, 40},   {148, 103, 189},
    {140, 86, 75},   {227, 119, 194}, {127, 127, 127}, {188, 189, 34},  {23, 190, 207},
    {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {255, 152, 150}, {197, 176, 213},
    {196, 156, 148}, {247, 182, 210}, {199, 199, 199}, {219, 219, 141}, {158, 218, 229},
}};
}  // namespace

std::array<std::uint8_t, 3> owner_color(std::uint8_t position) {
  if (position == 255) return {0, 0, 0};
  return kPalette[position % kPalette.size()];
}

void write_ownership_image(const std::string& path, int width, int height, std::span<const std::uint8_t> owners) {
  // A palette PNG indexed by the owner bytes themselves: no pass to expand
  // them, and a third of the bytes to compress.
  std::vector<std::array<std::uint8_t, 3>> palette(256);
  for (int i = 0; i < 256; ++i) palette[static_cast<std::size_t>(i)] = owner_color(static_cast<std::uint8_t>(i));
  write_png_palette(path, width, height, owners.data(), palette);
}

}  // namespace vrc::cli
