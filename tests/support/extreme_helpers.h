// Oracles for the extreme-case tests: the path length of any ray through a
// volume's box, worked out in world space in long double independently of the
// ray caster, and checks that hold for every pixel of every image.
#pragma once

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/render/frame_setup.h"
#include "common/render/render_image.h"
#include "common/volume/bricks.h"
#include "tests/support/render_helpers.h"

namespace vrc::test {

// Length in mm of the part of `ray` (from its origin on) inside the volume's
// box, [origin - s/2, origin + (N - 1/2) s] per axis; 0 if it misses.
inline long double world_path_length(const VolumeMeta& m, const Ray& ray) {
  long double t0 = 0.0L, t1 = std::numeric_limits<long double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const long double s = m.spacing[a], o = m.origin[a];
    const long double lo = o - 0.5L * s, hi = o + (static_cast<long double>(m.dims()[a]) - 0.5L) * s;
    const long double p = ray.origin[a], d = ray.dir[a];
    if (d == 0.0L) {
      if (p < lo || p > hi) return 0.0L;
      continue;
    }
    long double ta = (lo - p) / d, tb = (hi - p) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0 ? t1 - t0 : 0.0L;
}

// Opacity of a homogeneous medium of opacity alpha per unit_length over d mm (Beer-Lambert).
inline double beer_lambert_opacity(double alpha, double unit_length, long double d) {
  return static_cast<double>(-std::expm1(d / unit_length * std::log1p(-static_cast<long double>(alpha))));
}

// Every channel of every pixel finite and within [0, 1]; names the first that is not.
inline std::string invalid_pixel(const std::vector<PixelColor>& pixels) {
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const PixelColor& p = pixels[i];
    for (float c : {p.r, p.g, p.b, p.a})
      if (!(c >= 0.0f && c <= 1.0f))
        return "pixel " + std::to_string(i) + " has " + std::to_string(p.r) + " " + std::to_string(p.g) + " " +
               std::to_string(p.b) + " " + std::to_string(p.a);
  }
  return {};
}

// render_image, checking that every pixel is finite and within [0, 1].
inline Image render_checked(const FrameSetup& f, const BrickSet& bricks, int threads = 2,
                            RenderCounters* counters = nullptr) {
  Image img = render_image(f, bricks, threads, counters);
  const std::string bad = invalid_pixel(img.pixels);
  CHECK_MESSAGE(bad.empty(), bad);
  return img;
}

struct HomogeneousCheck {
  double max_error = 0.0;  // over every pixel and channel
  std::size_t hits = 0;    // pixels whose ray crosses the box
};

// Renders a homogeneous volume (a constant_volume) unshaded, without early
// termination, over a black background, under a transfer function of
// constant colour kRgb and opacity alpha per unit_length, and compares every
// pixel with Beer-Lambert over the oracle's path length of its ray: pixels
// that miss must be the background exactly.
inline constexpr glm::dvec3 kRgb{0.3, 0.6, 0.9};
inline HomogeneousCheck check_homogeneous(const BrickedVolume& vol, const Camera& cam, int w, int h, double alpha,
                                          double unit_length = 1.0, double step_mm = 0.0) {
  RenderSettings s = unshaded_exact();
  s.step_mm = step_mm;
  const FrameSetup f(vol.meta, constant_tf(kRgb, alpha, unit_length), s, cam, w, h);
  const Image img = render_checked(f, vol.bricks);
  HomogeneousCheck out;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const long double d = world_path_length(vol.meta, f.rays.ray(x, y));
      const double a = d > 0 ? beer_lambert_opacity(alpha, unit_length, d) : 0.0;
      const PixelColor& p = img.pixels[static_cast<std::size_t>(y) * w + x];
      for (double e : {p.a - a, p.r - a * kRgb.r, p.g - a * kRgb.g, p.b - a * kRgb.b})
        out.max_error = std::max(out.max_error, std::abs(e));
      out.hits += d > 0;
    }
  return out;
}

}  // namespace vrc::test
