// How a frame's colours travel from the slaves through the master to the
// client. A job that writes only PNGs needs the 8-bit RGB a PNG holds: 3
// bytes a pixel instead of the 16 of float RGBA, which an EXR needs. The
// slave quantises with the same to_8bit() that writes `vrc render`'s PNG,
// so the cluster's PNG stays byte-identical to the single-process one. A
// PNG with a transparent background takes 8-bit RGBA, 4 bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "common/render/ray_caster.h"

namespace vrc {

enum class PixelFormat : std::uint8_t { Rgb8 = 0, RgbaF32 = 1, Rgba8 = 2 };

inline bool valid_pixel_format(std::uint8_t v) { return v <= static_cast<std::uint8_t>(PixelFormat::Rgba8); }
inline std::size_t bytes_per_pixel(PixelFormat f) {
  return f == PixelFormat::Rgb8 ? 3 : f == PixelFormat::Rgba8 ? 4 : sizeof(PixelColor);
}

// 8-bit value of a colour channel: clamp to [0, 1], scale, round to nearest.
// Inline, as encode_pixel: both run once a pixel on the slaves' cores.
inline std::uint8_t to_8bit(float v) {
  if (!(v > 0.0f)) return 0;  // also NaN
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(v * 255.0f + 0.5f);
}

// Writes bytes_per_pixel(f) bytes at `out`.
inline void encode_pixel(PixelFormat f, const PixelColor& c, char* out) {
  if (f == PixelFormat::RgbaF32) {
    std::memcpy(out, &c, sizeof c);
    return;
  }
  if (f == PixelFormat::Rgba8) {
    // Rendered over black, the colour is premultiplied by its alpha; a PNG's
    // is not (the PNG specification): divided back, where there is any.
    const float k = c.a > 0.0f ? 1.0f / c.a : 0.0f;
    out[0] = static_cast<char>(to_8bit(c.r * k));
    out[1] = static_cast<char>(to_8bit(c.g * k));
    out[2] = static_cast<char>(to_8bit(c.b * k));
    out[3] = static_cast<char>(to_8bit(c.a));
    return;
  }
  out[0] = static_cast<char>(to_8bit(c.r));
  out[1] = static_cast<char>(to_8bit(c.g));
  out[2] = static_cast<char>(to_8bit(c.b));
}

}  // namespace vrc
