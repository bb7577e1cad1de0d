// The pictures of one delivered frame: frame_NNNN.png (the same bytes
// `vrc render` writes for that camera), ownership_NNNN.png (which slave
// computed each pixel), weights_NNNN.png (each pixel's cost) and, for a job
// whose colours come as float RGBA, frame_NNNN.exr.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/render/camera.h"
#include "common/render/pixel_format.h"
#include "frame_pixels.h"

namespace vrc::cli {

struct FrameFiles {
  std::string frame, ownership, weights, exr;  // exr: empty unless written
  std::uint32_t weights_max = 0;               // the cost the weights image shows black
};

// Empty if the delivery is in `format`, its buffers fit its width x height
// and its owner runs tile the image in pixel order, else what is wrong.
std::string check_delivery(const DeliveredFrame& d, PixelFormat format);

// Writes the files into `dir`; throws std::runtime_error.
// With `marker`, the frame's PNG gets the orientation marker of that camera (as vrc render draws it).
// The PNG of float RGBA pixels is RGBA with `png` Rgba8, else RGB.
FrameFiles write_frame_files(const std::filesystem::path& dir, const DeliveredFrame& d, PixelFormat format,
                             const Camera* marker = nullptr, PixelFormat png = PixelFormat::Rgb8);

// The 8-bit RGB of the frame's PNG (with `marker`, as write_frame_files
// draws it): what a video of the orbit shows. For Rgb8 and RgbaF32 frames.
std::vector<std::uint8_t> frame_rgb8(const DeliveredFrame& d, PixelFormat format, const Camera* marker);

// The files an orbit job writes that are already in `dir` (frame_NNNN.png
// and .exr, ownership_NNNN.png, weights_NNNN.png, stats.json), in name order:
// an earlier job's, which a new one would leave beside its own.
std::vector<std::filesystem::path> job_files_in(const std::filesystem::path& dir);

}  // namespace vrc::cli
