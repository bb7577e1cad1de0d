#include "pixel_format.h"

#include <cstring>

namespace vrc {

std::uint8_t to_8bit(float v) {
  if (!(v > 0.0f)) return 0;  // also NaN
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(v * 255.0f + 0.5f);
}

void encode_pixel(PixelFormat f, const PixelColor& c, char* out) {
  if (f == PixelFormat::RgbaF32) {
    std::memcpy(out, &c, sizeof c);
    return;
  }
  out[0] = static_cast<char>(to_8bit(c.r));
  out[1] = static_cast<char>(to_8bit(c.g));
  out[2] = static_cast<char>(to_8bit(c.b));
}

}  // namespace vrc
