// Render tests against analytic answers (pbrt style): Beer-Lambert through a
// homogeneous slab, constant colour, step-size independence.
#include <doctest/doctest.h>

#include <cmath>

#include "common/render/ray_caster.h"
#include "common/volume/bricks.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {
// The centre pixel of a 3x3 orthographic view along +x of an N-voxel slab.
PixelColor centre_pixel(const TransferFunction& tf, double step, std::int64_t n, double spacing) {
  BrickedVolume vol = make_bricks(constant_volume({n, 8, 8}, {spacing, 1.0, 1.0}, 5.0f), 16);
  RenderSettings s = test::unshaded_exact();
  s.step_mm = step;
  const FrameSetup f(vol.meta, tf, s, test::ortho_along_x(vol.meta), 3, 3);
  return render_image(f, vol.bricks, 1).pixels[4];
}
}  // namespace

TEST_CASE("a homogeneous slab gives the Beer-Lambert transmittance exp(-sigma d)") {
  const double alpha = 0.05, unit = 1.0;
  const double sigma = -std::log(1.0 - alpha) / unit;
  for (const auto& [n, spacing, step] : {std::tuple{20, 1.0, 0.5}, {20, 1.0, 0.37}, {33, 0.7, 0.11}, {7, 2.5, 1.9}}) {
    const double d = n * spacing;  // the box spans [-0.5, N - 0.5] voxels
    const PixelColor p = centre_pixel(test::constant_tf({1, 1, 1}, alpha, unit), step, n, spacing);
    CAPTURE(n);
    CAPTURE(step);
    CHECK(std::abs((1.0 - p.r) - std::exp(-sigma * d)) < 1e-4);
    CHECK(std::abs(p.a - (1.0 - std::exp(-sigma * d))) < 1e-4);
  }
}

TEST_CASE("opacity correction makes a homogeneous medium independent of the step") {
  const auto tf = test::constant_tf({0.3, 0.6, 0.9}, 0.2, 2.0);
  const PixelColor ref = centre_pixel(tf, 0.05, 16, 1.0);
  for (double step : {0.1, 0.33, 0.5, 1.0, 3.0, 40.0}) {
    const PixelColor p = centre_pixel(tf, step, 16, 1.0);
    CAPTURE(step);
    CHECK(std::abs(p.r - ref.r) < 1e-5);
    CHECK(std::abs(p.g - ref.g) < 1e-5);
    CHECK(std::abs(p.b - ref.b) < 1e-5);
    CHECK(std::abs(p.a - ref.a) < 1e-5);
  }
}

TEST_CASE("a constant-colour opaque volume gives its colour") {
  const PixelColor p = centre_pixel(test::constant_tf({0.2, 0.5, 0.8}, 1.0), 0.5, 10, 1.0);
  CHECK(p.r == doctest::Approx(0.2).epsilon(1e-6));
  CHECK(p.g == doctest::Approx(0.5).epsilon(1e-6));
  CHECK(p.b == doctest::Approx(0.8).epsilon(1e-6));
  CHECK(p.a == 1.0f);
}

TEST_CASE("a ray that misses the volume is the background and costs only the ray-box test") {
  BrickedVolume vol = make_bricks(constant_volume({4, 4, 4}, {1, 1, 1}, 1.0f), 8);
  RenderSettings s = test::unshaded_exact();
  s.background = {0.1, 0.2, 0.3};
  Camera c = test::ortho_along_x(vol.meta);
  c.center += glm::dvec3(0, 100, 0);  // look past the volume
  c.eye += glm::dvec3(0, 100, 0);
  const FrameSetup f(vol.meta, test::constant_tf({1, 1, 1}, 0.5), s, c, 2, 2);
  const Image img = render_image(f, vol.bricks, 1);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    CHECK(img.pixels[i].r == doctest::Approx(0.1));
    CHECK(img.pixels[i].b == doctest::Approx(0.3));
    CHECK(img.pixels[i].a == 0.0f);
    CHECK(img.cost[i] == kRayBoxCost);
  }
}

TEST_CASE("the projections pick the largest, the smallest and the mean value on the ray") {
  // Values rise along x from 0 to 200; grey runs from 0.1 at 0 to 0.9 at 200,
  // fully opaque. The ray along x samples the middles of unit steps from
  // -0.5 to 20.5 voxels, clamped into the volume at both ends: symmetric about
  // the middle, so their mean is the value there, 100.
  BrickedVolume vol = make_bricks(
      function_volume({21, 5, 5}, {1, 1, 1}, ScalarType::UInt8, [](auto i, auto, auto) { return 10.0 * i; }), 8);
  TransferFunction tf;
  tf.color = {{0, {0.1, 0.1, 0.1}}, {200, {0.9, 0.9, 0.9}}};
  tf.opacity = {{0, 1.0}, {200, 1.0}};
  for (const auto& [blend, grey] : {std::pair{Blend::Mip, 0.9}, {Blend::MinIp, 0.1}, {Blend::Average, 0.5}}) {
    CAPTURE(blend_name(blend));
    tf.blend = blend;
    const FrameSetup f(vol.meta, tf, test::unshaded_exact(), test::ortho_along_x(vol.meta), 3, 3);
    const PixelColor p = render_image(f, vol.bricks, 1).pixels[4];
    CHECK(p.r == doctest::Approx(grey).epsilon(1e-6));
    CHECK(p.a == 1.0f);
  }
}
