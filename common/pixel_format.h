// How a frame's colours travel from the slaves through the master to the
// client. A job that writes only PNGs needs the 8-bit RGB a PNG holds: 3
// bytes a pixel instead of the 16 of float RGBA, which an EXR needs. The
// slave quantises with the same to_8bit() that writes `vrc render`'s PNG,
// so the cluster's PNG stays byte-identical to the single-process one.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ray_caster.h"

namespace vrc {

enum class PixelFormat : std::uint8_t { Rgb8 = 0, RgbaF32 = 1 };

inline bool valid_pixel_format(std::uint8_t v) { return v <= static_cast<std::uint8_t>(PixelFormat::RgbaF32); }
inline std::size_t bytes_per_pixel(PixelFormat f) { return f == PixelFormat::Rgb8 ? 3 : sizeof(PixelColor); }

// 8-bit value of a colour channel: clamp to [0, 1], scale, round to nearest.
std::uint8_t to_8bit(float v);

// Writes bytes_per_pixel(f) bytes at `out`.
void encode_pixel(PixelFormat f, const PixelColor& c, char* out);

}  // namespace vrc
