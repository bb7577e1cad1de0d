// Image files: PNG through libpng, EXR through the OpenImageIO module (exr_write.h).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/render/camera.h"
#include "common/render/pixel_format.h"
#include "common/render/render_image.h"

namespace vrc {

// Throw std::runtime_error unless the name ends in .png or .exr, or in .png
// (any case).
void check_color_image_path(const std::string& path);
void check_png_path(const std::string& path);
// PNG (8-bit RGB, or RGBA with `png` Rgba8) or, by extension .exr, float
// RGBA. Throws std::runtime_error. With `marker`, an RGB PNG gets the
// orientation marker of that camera (orientation_marker.h).
void write_color_image(const std::string& path, const Image& img, const Camera* marker = nullptr,
                       PixelFormat png = PixelFormat::Rgb8);
// Pixel weights as grey levels, darker for costlier pixels (the paper's
// Figure 4). This and write_rgb8 write PNG and want a .png name.
void write_weight_image(const std::string& path, int width, int height, std::span<const std::uint32_t> cost);
// 8-bit RGB pixels as given (with `marker`, the orientation marker drawn over a copy).
void write_rgb8(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb,
                const Camera* marker = nullptr);
// The bytes an RGB PNG of these pixels holds, as write_color_image and
// write_rgb8 write them (with `marker`, the orientation marker drawn): what
// a video of the frames shows (video_write.h).
std::vector<std::uint8_t> png_rgb8(const Image& img, const Camera* marker = nullptr);
std::vector<std::uint8_t> marked_rgb8(std::span<const std::uint8_t> rgb, int width, int height, const Camera* marker);
// 8-bit RGBA pixels as given, straight (not premultiplied) alpha.
void write_rgba8(const std::string& path, int width, int height, std::span<const std::uint8_t> rgba);

}  // namespace vrc
