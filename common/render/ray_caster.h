// The one code path that renders a pixel: a resumable ray.
//
// A ray's whole state lives in RayState, so a caller can advance it by a
// budget of work, put it aside while a brick it needs is fetched, and resume
// it later with exactly the same result: the single-process renderer loops it
// to the end, a slave's ray processes (the paper's INITIALIZE, DATA_REQUEST,
// DATA_WAIT and COMPUTE steps) interleave many of them.
//
// Sample i sits at the middle of the i-th segment of length step_mm from the
// ray's entry into the volume box; the last segment is cut at the exit and its
// opacity corrected for its length, so a homogeneous slab of thickness d gives
// exactly (1 - alpha)^(d / unit_length). With pre-integration the samples sit
// at the segments' ends instead (count + 1 of them, the last at the exit) and
// each segment is classified from the values at its two ends.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <limits>

#include "common/render/frame_setup.h"
#include "common/volume/bricks.h"

namespace vrc {

// Cost units (the paper's pixel weights): deterministic, so tests can check them.
inline constexpr std::uint32_t kRayBoxCost = 4;  // camera ray and ray-box test
// plus 1 per sample taken and 1 per block entered (skipped or not; a leap
// over a clear cube of blocks counts as the block it starts from).

inline constexpr BrickId kNoBrick = std::numeric_limits<BrickId>::max();

struct RayState {
  std::uint32_t pixel = 0;
  bool done = true;
  glm::dvec3 entry{0.0};           // index space, where the ray enters the box
  glm::dvec3 dir{0.0};             // index space per world mm
  glm::dvec3 inv_dir{0.0};         // 1 / dir per axis, 0 where dir is 0
  glm::dvec3 world_dir{0.0};       // unit, world space
  double last_ds = 0.0;            // length of the final segment, (0, step]
  std::uint64_t next = 0;          // next sample
  std::uint64_t count = 0;         // steps on the ray (its samples; one more with pre-integration)
  std::uint64_t end = UINT64_MAX;  // the samples from here on (and those before the first `next`) lie in skipped blocks
  double r = 0.0, g = 0.0, b = 0.0, transmittance = 1.0;  // front-to-back accumulators
  float extreme =
      -std::numeric_limits<float>::infinity();  // MIP: the largest value so far; MinIP: the smallest, negated
  double sum = 0.0;                             // average: of the samples so far (`samples` of them)
  float front = 0.0f;                           // pre-integration: the previous sample's value,
  bool front_ok = false;                        // ... if it was taken,
  float front_grad[3] = {0.0f, 0.0f, 0.0f};     // ... and its gradient (shading),
  bool front_grad_ok = false;                   // ... if it was computed
  std::uint32_t cost = 0;
  std::uint32_t block = kNoBrick;  // block the last sample was in
  bool block_skipped = false;      // ... and whether it was skipped
  std::uint32_t samples = 0;       // samples taken (interpolated)
  std::uint32_t blocks_skipped = 0;
  std::uint64_t samples_skipped = 0;     // samples jumped over in skipped blocks
  std::uint64_t samples_terminated = 0;  // sample positions past where early termination stopped the ray
};

// Where a ray's samples lie (see the top of this file): sample i at
// (i + sample_offset) steps from the entry (the last one cut at the exit),
// sample_count of them. The ray loop and the cut of begin_kept_ray() must agree.
constexpr double sample_offset(bool preintegrated) { return preintegrated ? 0.0 : 0.5; }
constexpr std::uint64_t sample_count(const RayState& ray, bool preintegrated) {
  return ray.count + (preintegrated ? 1 : 0);
}

enum class RayStatus { Done, NeedBrick, OutOfBudget };

// INITIALIZE: camera ray, ray-box test, sample count. A ray that cannot see
// a block the transfer function leaves visible (frame.footprint) is done at
// once, as a ray that misses the box: it would end as the background.
void begin_ray(RayState& ray, const FrameSetup& frame, std::uint32_t pixel);
// The same against the volume box only, for every pixel (the reference render).
void begin_ray_in_box(RayState& ray, const FrameSetup& frame, std::uint32_t pixel);
// The same for the pixel's column x and row y, known to the caller.
void begin_ray_in_box(RayState& ray, const FrameSetup& frame, std::uint32_t pixel, int x, int y);
// begin_ray() for a pixel the footprint keeps, at column x and row y: the
// ray in the box, its samples cut to those that may meet a visible block.
void begin_kept_ray(RayState& ray, const FrameSetup& frame, std::uint32_t pixel, int x, int y);

// Advances by at most `budget` cost units. NeedBrick sets *needed to the
// brick the next sample reads, which `bricks` does not hold. If `used` is
// given, used[id] is set for every brick the ray reads (a slave's Movable flag).
RayStatus advance_ray(RayState& ray, const FrameSetup& frame, const BrickSet& bricks, std::uint32_t budget,
                      BrickId* needed, std::vector<std::uint8_t>* used = nullptr);
// advance_ray() for the rays of one frame with its dispatch done once: the
// ray loop built for this CPU, the frame's voxel type, blend, shading and
// pre-integration. For loops over many rays (render_pixels()); a ray handed
// to it must not be done.
using RayMarch = RayStatus (*)(RayState& ray, const FrameSetup& frame, const BrickSet& bricks, std::uint32_t budget,
                               BrickId* needed, std::vector<std::uint8_t>* used);
RayMarch ray_march_for(const FrameSetup& frame);

struct PixelColor {
  float r, g, b, a;
};
// The pixel of a finished ray, over the background.
PixelColor finish_ray(const RayState& ray, const FrameSetup& frame);

}  // namespace vrc
