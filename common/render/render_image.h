// Whole images in one process: loops the resumable ray to the end for each
// pixel, on as many threads as asked. Used by `vrc render` and as the
// reference every cluster frame must equal byte for byte.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "common/render/ray_caster.h"

namespace vrc {

struct RenderCounters {
  std::uint64_t samples = 0;             // samples taken
  std::uint64_t samples_skipped = 0;     // samples jumped over in transparent blocks
  std::uint64_t samples_terminated = 0;  // sample positions left behind by early termination
  std::uint64_t blocks_skipped = 0;      // block visits skipped
  std::uint64_t cost = 0;                // sum of pixel costs
  std::uint32_t bricks_read = 0;         // bricks some ray read (render_image only: a union, not a sum)

  void add(const RayState& r);
  RenderCounters& operator+=(const RenderCounters& o);
};

struct Image {
  int width = 0, height = 0;
  std::vector<PixelColor> pixels;   // row-major, y = 0 the top row
  std::vector<std::uint32_t> cost;  // per-pixel weight
};

// An image of the frame's size, every pixel and cost zero.
Image frame_image(const FrameSetup& frame);

// Renders pixels [first, first + count) into out[0..count) (and cost[0..count)
// if given); used[id], if given, is set for every brick a ray reads.
RenderCounters render_pixels(const FrameSetup& frame, const BrickSet& bricks, std::uint32_t first, std::uint32_t count,
                             PixelColor* out, std::uint32_t* cost, std::vector<std::uint8_t>* used = nullptr);

// threads <= 0: all cores.
Image render_image(const FrameSetup& frame, const BrickSet& bricks, int threads, RenderCounters* counters = nullptr);

int default_threads();

// Calls work(first, count) for chunks covering pixels [0, n), on `threads`
// threads (<= 0: all cores) taking chunks from a shared counter; rethrows the
// first exception a chunk threw.
void for_pixel_chunks(std::uint32_t n, int threads, const std::function<void(std::uint32_t, std::uint32_t)>& work);

}  // namespace vrc
