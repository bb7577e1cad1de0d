#include "common/image/orientation_marker.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace vrc {

namespace {

char letter_of(const glm::dvec3& d) {
  int a = 0;
  for (int b = 1; b < 3; ++b)
    if (std::abs(d[b]) > std::abs(d[a])) a = b;
  static constexpr char positive[] = {'L', 'P', 'S'}, negative[] = {'R', 'A', 'I'};
  return d[a] >= 0 ? positive[a] : negative[a];
}

// 5x7 glyphs, a row a byte, the high of the low five bits leftmost.
const std::array<std::uint8_t, 7>& glyph(char c) {
  static constexpr std::array<std::uint8_t, 7> A{0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11},
      I{0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, L{0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F},
      P{0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}, R{0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11},
      S{0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E};
  switch (c) {
    case 'A':
      return A;
    case 'I':
      return I;
    case 'L':
      return L;
    case 'P':
      return P;
    case 'R':
      return R;
    default:
      return S;
  }
}

bool lit(char c, int gx, int gy) {
  return gx >= 0 && gx < 5 && gy >= 0 && gy < 7 && (glyph(c)[static_cast<std::size_t>(gy)] >> (4 - gx) & 1);
}

// Glyph c with its top-left corner at (x0, y0), `scale` pixels a glyph pixel,
// and a black outline of one glyph pixel around it.
void draw_letter(std::span<std::uint8_t> rgb, int w, int h, char c, int x0, int y0, int scale) {
  for (int gy = -1; gy <= 7; ++gy)
    for (int gx = -1; gx <= 5; ++gx) {
      bool on = lit(c, gx, gy), near = false;
      for (int dy = -1; dy <= 1 && !on && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx) near = lit(c, gx + dx, gy + dy);
      if (!on && !near) continue;
      const std::uint8_t v = on ? 255 : 0;
      for (int py = 0; py < scale; ++py)
        for (int px = 0; px < scale; ++px) {
          const int x = x0 + gx * scale + px, y = y0 + gy * scale + py;
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const std::size_t at =
              3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x));
          rgb[at] = rgb[at + 1] = rgb[at + 2] = v;
        }
    }
}

}  // namespace

EdgeLetters edge_letters(const Camera& cam) {
  const ImagePlane p(cam, 1, 1);
  return {letter_of(-p.right), letter_of(p.right), letter_of(p.up), letter_of(-p.up)};
}

void draw_orientation_marker(std::span<std::uint8_t> rgb, int width, int height, const Camera& cam) {
  const int scale = std::max(1, std::min(width, height) / 128);
  const int gw = 7 * scale, gh = 9 * scale;  // a glyph with its outline
  if (width < 3 * gw || height < 3 * gh || rgb.size() < 3 * static_cast<std::size_t>(width) * height) return;
  const EdgeLetters e = edge_letters(cam);
  const int margin = scale;  // outline pixels inside the image
  draw_letter(rgb, width, height, e.left, margin + scale, (height - 7 * scale) / 2, scale);
  draw_letter(rgb, width, height, e.right, width - 6 * scale - margin, (height - 7 * scale) / 2, scale);
  draw_letter(rgb, width, height, e.top, (width - 5 * scale) / 2, margin + scale, scale);
  draw_letter(rgb, width, height, e.bottom, (width - 5 * scale) / 2, height - 8 * scale - margin, scale);
}

}  // namespace vrc
