// Opacity correction and transmittance under stiff settings: tiny steps,
// opacities next to 0 and 1, millions of samples on one ray, all against
// Beer-Lambert worked out in long double.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "common/render/classification.h"
#include "common/render/ray_caster.h"
#include "tests/support/extreme_helpers.h"

using namespace vrc;

namespace {
long double exact_corrected(long double alpha, long double ratio) { return -std::expm1(ratio * std::log1p(-alpha)); }
}  // namespace

TEST_CASE("opacity correction keeps full relative precision for tiny steps and opacities near 0 and 1") {
  const double below_one = std::nextafter(1.0, 0.0);
  for (double alpha : {1e-200, 1e-12, 1e-6, 0.05, 0.5, 0.999, 1.0 - 1e-9, 1.0 - 1e-15, below_one}) {
    for (double ratio : {1e-12, 1e-8, 1e-4, 0.37, 1.0, 3.0, 1e4}) {
      const double got = corrected_opacity(alpha, ratio, 1.0);
      const long double want = exact_corrected(alpha, ratio);
      CAPTURE(alpha);
      CAPTURE(ratio);
      CAPTURE(got);
      REQUIRE(std::isfinite(got));
      CHECK(got >= 0.0);
      CHECK(got <= 1.0);
      CHECK(std::abs(got - want) <= 1e-13L * want + std::numeric_limits<double>::denorm_min());
    }
  }
  // The unit length scales the step: 1e-4 of a 2.5 mm unit is 2.5e-4 mm.
  CHECK(corrected_opacity(0.3, 2.5e-4, 2.5) ==
        doctest::Approx(static_cast<double>(exact_corrected(0.3, 1e-4))).epsilon(1e-13));
}

TEST_CASE("opacity correction at the end points: no log of zero, no 0 * inf, no NaN") {
  const double inf = std::numeric_limits<double>::infinity();
  for (double ds : {0.0, 1e-300, 1e-4, 1.0, 1e300, inf}) {
    CAPTURE(ds);
    CHECK(corrected_opacity(0.0, ds, 1.0) == 0.0);                     // log1p(-0) * inf would be NaN
    CHECK(corrected_opacity(1.0, ds, 1.0) == (ds > 0.0 ? 1.0 : 0.0));  // log(0) * 0 would be NaN
  }
  CHECK(corrected_opacity(0.5, inf, 1.0) == 1.0);
  CHECK(corrected_opacity(0.5, 1.0, inf) == 0.0);  // an infinite unit: any finite path is clear
  // A stiff opacity over a tiny step is neither 0 nor 1, and exact.
  const double stiff = 1.0 - 1e-15, a = corrected_opacity(stiff, 1e-4, 1.0);
  CHECK(a > 1e-3);
  CHECK(a < 1e-2);
  CHECK(a == doctest::Approx(static_cast<double>(exact_corrected(stiff, 1e-4L))).epsilon(1e-12));
}

TEST_CASE("a million samples of a tenth of a thousandth of a voxel do not drift from Beer-Lambert") {
  // 100 voxels of 1 mm along x at a step of 1e-4 mm: 1e6 samples per ray.
  const BrickedVolume vol = make_bricks(constant_volume({100, 4, 4}, {1, 1, 1}, 5.0f), 32);
  for (double alpha : {0.01, 0.05}) {
    CAPTURE(alpha);
    RenderSettings s = test::unshaded_exact();
    s.step_mm = 1e-4;
    const FrameSetup f(vol.meta, test::constant_tf({1, 1, 1}, alpha), s, test::ortho_along_x(vol.meta), 1, 1);
    RenderCounters c;
    const Image img = test::render_checked(f, vol.bricks, 1, &c);
    CHECK(std::abs(static_cast<double>(c.samples) - 1e6) <=
          1.0);  // 100 mm / 1e-4 mm, give or take the rounding of the last
    const double want = test::beer_lambert_opacity(alpha, 1.0, 100.0L);
    CHECK(std::abs(img.pixels[0].a - want) < 1e-6);
    CHECK(std::abs(img.pixels[0].r - want) < 1e-6);
  }
}

TEST_CASE("tiny steps and opacities near 1: every ray of a perspective view matches Beer-Lambert") {
  const BrickedVolume vol = make_bricks(constant_volume({6, 5, 4}, {1, 1, 1}, 5.0f), 8);
  OrbitSpec o;
  o.azimuth_deg = 30;
  o.elevation_deg = 20;
  const Camera cam = orbit_camera(vol.meta, o, 1.0);
  // 1e-4 of a voxel; then a medium that lets 1e-12 through per millimetre.
  const auto fine = test::check_homogeneous(vol, cam, 5, 5, 0.2, 1.0, 1e-4);
  CHECK(fine.hits > 0);
  CHECK(fine.max_error < 1e-5);
  const auto stiff = test::check_homogeneous(vol, cam, 5, 5, 1.0 - 1e-12, 1.0, 1e-4);
  CHECK(stiff.hits > 0);
  CHECK(stiff.max_error < 1e-5);
}

TEST_CASE("a step that would give a ray more than 2^30 samples is refused with a message, not overflowed") {
  const BrickedVolume vol = make_bricks(constant_volume({64, 64, 64}, {1, 1, 1}, 5.0f), 32);
  RenderSettings s = test::unshaded_exact();
  const Camera cam = test::ortho_along_x(vol.meta);
  for (double step : {1e-7, 1e-300}) {
    s.step_mm = step;
    CAPTURE(step);
    CHECK_THROWS_WITH_AS(FrameSetup(vol.meta, test::constant_tf({1, 1, 1}, 0.5), s, cam, 1, 1),
                         doctest::Contains("samples"), std::invalid_argument);
  }
  s.step_mm = 1e-4;  // about 1.1e6 samples on the longest ray: fine
  CHECK_NOTHROW(FrameSetup(vol.meta, test::constant_tf({1, 1, 1}, 0.5), s, cam, 1, 1));
}
