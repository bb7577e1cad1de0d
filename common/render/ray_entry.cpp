// The ray caster's entry points (ray_caster.h): a ray's two ends, and
// advance_ray(), which hands the ray to the build of the ray loop for this
// CPU (cpu_variant.h).
#include <algorithm>
#include <cmath>

#include "common/render/cpu_variant.h"
#include "common/render/ray_caster.h"
#include "common/render/ray_loop.h"

namespace vrc {

namespace {
// std::ceil for x > 0 (a library call on baseline x86-64): the same double.
inline double ceil_positive(double x) {
  if (!(x < 4503599627370496.0)) return std::ceil(x);  // 2^52: from here on, x is an integer (or inf, NaN)
  const auto i = static_cast<std::int64_t>(x);
  return static_cast<double>(i) < x ? static_cast<double>(i + 1) : static_cast<double>(i);
}
}  // namespace

void begin_ray(RayState& ray, const FrameSetup& frame, std::uint32_t pixel) {
  const auto w = static_cast<std::uint32_t>(frame.width);
  if (frame.may_see(pixel))
    return begin_kept_ray(ray, frame, pixel, static_cast<int>(pixel % w), static_cast<int>(pixel / w));
  ray = RayState{};
  ray.pixel = pixel;
  ray.cost = kRayBoxCost;
}

void begin_ray_in_box(RayState& ray, const FrameSetup& frame, std::uint32_t pixel) {
  const auto w = static_cast<std::uint32_t>(frame.width);
  begin_ray_in_box(ray, frame, pixel, static_cast<int>(pixel % w), static_cast<int>(pixel / w));
}

namespace {
// begin_ray_in_box(); the distance along the camera ray at which it enters
// the box, if it does.
double enter_box(RayState& ray, const FrameSetup& frame, std::uint32_t pixel, int x, int y) {
  ray = RayState{};
  ray.pixel = pixel;
  ray.cost = kRayBoxCost;
  const Ray world = frame.rays.ray(x, y);
  const VolumeMeta& m = frame.meta;
  const RayBox& box = frame.box;
  const glm::dvec3 d = world.dir * box.inv_spacing;
  // The ray's origin in index space, and the box sides measured from it.
  glm::dvec3 o;
  const double *to_lo, *to_hi;
  double own_lo[3], own_hi[3];
  if (box.from_eye) {
    o = box.eye;
    to_lo = box.eye_lo;
    to_hi = box.eye_hi;
  } else {
    o = (world.origin - m.origin) * box.inv_spacing;
    for (int a = 0; a < 3; ++a) {
      own_lo[a] = box.lo - o[a];
      own_hi[a] = box.hi[a] - o[a];
    }
    to_lo = own_lo;
    to_hi = own_hi;
  }

  // Slab test against the box (ray_frame_consts.h), unrolled (as a loop GCC shuffles registers on every axis).
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  glm::dvec3 inv_d{0.0};
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < box.lo || o[a] > box.hi[a]) return 0.0;
      continue;
    }
    inv_d[a] = 1.0 / d[a];
    double ta = to_lo[a] * inv_d[a], tb = to_hi[a] * inv_d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    // t0 only grows and t1 only shrinks: a ray that misses stops paying here.
    if (!(t1 - t0 > 0.0)) return 0.0;
  }
  const double length = t1 - t0;
  if (!(length > 0.0)) return 0.0;
  const double steps = ceil_positive(length * box.inv_step);
  ray.count = static_cast<std::uint64_t>(std::max(1.0, steps));
  ray.last_ds = length - static_cast<double>(ray.count - 1) * frame.step_mm;
  if (ray.last_ds <= 0.0) {  // rounding put the exit on a segment boundary
    ray.count -= 1;
    ray.last_ds = length - static_cast<double>(ray.count - 1) * frame.step_mm;
  }
  ray.entry = o + t0 * d;
  ray.dir = d;
  ray.inv_dir = inv_d;
  ray.world_dir = world.dir;
  ray.done = false;
  return t0;
}
}  // namespace

void begin_ray_in_box(RayState& ray, const FrameSetup& frame, std::uint32_t pixel, int x, int y) {
  enter_box(ray, frame, pixel, x, y);
}

void begin_kept_ray(RayState& ray, const FrameSetup& frame, std::uint32_t pixel, int x, int y) {
  const double t0 = enter_box(ray, frame, pixel, x, y);
  if (ray.done) return;
  const ImageFootprint::Depths depths = frame.footprint.depths(x, y);
  const double near = depths.near, far = depths.far;
  if (near <= t0 && far == INFINITY) return;  // nothing to cut
  // The ray loop's samples lie at t0 + (i + offset) step along the camera
  // ray, i < count. Those before `first` and from `end` on lie at least a
  // step outside the bounds, which are themselves a cell wider than the
  // visible blocks: no rounding can cut a sample that reads one. They are
  // counted as skipped, as the blocks they lie in would have been.
  const bool pre = frame.preintegration != nullptr;
  const double offset = sample_offset(pre);
  const std::uint64_t count = sample_count(ray, pre);
  const double inv_step = frame.box.inv_step;
  const double from = (near - t0) * inv_step - offset - 1.0, to = (far - t0) * inv_step - offset + 2.0;
  std::uint64_t first = 0, end = count;
  if (from > 0.0) first = from < static_cast<double>(count) ? static_cast<std::uint64_t>(from) : count;
  if (to < static_cast<double>(count)) end = to > 0.0 ? static_cast<std::uint64_t>(to) : 0;
  if (end < first) end = first;
  ray.next = first;
  ray.end = end;
  ray.samples_skipped = first;
}

RayMarch ray_march_for(const FrameSetup& frame) {
#if defined(__x86_64__)
  if (ray_cpu_variant() == CpuVariant::X86_64_V3) return cpu_x86_64_v3::ray_march_for(frame);
#endif
  return cpu_baseline::ray_march_for(frame);
}

RayStatus advance_ray(RayState& ray, const FrameSetup& frame, const BrickSet& bricks, std::uint32_t budget,
                      BrickId* needed, std::vector<std::uint8_t>* used) {
  if (ray.done) return RayStatus::Done;
  return ray_march_for(frame)(ray, frame, bricks, budget, needed, used);
}

PixelColor finish_ray(const RayState& ray, const FrameSetup& frame) {
  const glm::dvec3 bg = frame.settings.background;
  if (is_projection(frame.blend)) {
    const bool none =
        frame.blend == Blend::Average ? ray.samples == 0 : ray.extreme == -std::numeric_limits<float>::infinity();
    if (none) return {static_cast<float>(bg.r), static_cast<float>(bg.g), static_cast<float>(bg.b), 0.0f};
    const double v = frame.blend == Blend::Mip     ? ray.extreme
                     : frame.blend == Blend::MinIp ? -ray.extreme
                                                   : ray.sum / ray.samples;
    const glm::dvec3 c = frame.tf.color_at(v);
    const double a = frame.tf.opacity_at(v);
    const glm::dvec3 out = a * c + (1.0 - a) * bg;
    return {static_cast<float>(out.r), static_cast<float>(out.g), static_cast<float>(out.b), static_cast<float>(a)};
  }
  const double t = ray.transmittance;
  return {static_cast<float>(ray.r + t * bg.r), static_cast<float>(ray.g + t * bg.g),
          static_cast<float>(ray.b + t * bg.b), static_cast<float>(1.0 - t)};
}

}  // namespace vrc
