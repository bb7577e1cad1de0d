// The double-precision reference of `vrc bench accuracy`: right on an
// analytic case, and the limit the fast path (which it measures) converges to.
#include <doctest/doctest.h>

#include <cmath>
#include <optional>
#include <string>

#include "common/render/reference_render.h"
#include "image_error.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

TEST_CASE("the reference gives Beer-Lambert through a homogeneous slab to double precision") {
  const double alpha = 0.05, sigma = -std::log(1.0 - alpha);
  for (const auto& [n, spacing, step] : {std::tuple{20, 1.0, 0.5}, {33, 0.7, 0.11}, {7, 2.5, 1.9}}) {
    Volume v = constant_volume({n, 8, 8}, {spacing, 1.0, 1.0}, 5.0f);
    const BrickedVolume vol = make_bricks(Volume(v), 16);
    RenderSettings s = test::unshaded_exact();
    s.step_mm = step;
    const FrameSetup f(vol.meta, test::constant_tf({1, 1, 1}, alpha), s, test::ortho_along_x(vol.meta), 3, 3);
    const PixelColor p = reference_render(f, v, 1).pixels[4];
    CAPTURE(n);
    CAPTURE(step);
    CHECK(std::abs((1.0 - p.r) - std::exp(-sigma * n * spacing)) < 1e-6);  // float output
    CHECK(std::abs(p.a - (1.0 - std::exp(-sigma * n * spacing))) < 1e-6);
  }
}

// Point sampling converges to it, and pre-integration, the same ramp model
// with a table and in float, is close at any step (unshaded: shading blends
// the gradient across a step instead of reading it in each piece).
TEST_CASE("the fast path converges to the reference") {
  Volume v = shepp_logan_volume(40);
  const BrickedVolume vol = make_bricks(Volume(v), 8);
  OrbitSpec o;
  o.azimuth_deg = 30;
  o.elevation_deg = 20;
  const Camera cam = orbit_camera(vol.meta, o, 1.0);
  const TransferFunction tf = load_transfer_function("ct-skin-bone");
  for (bool shading : {false, true}) {
    auto setup = [&](double step, bool pre) {
      RenderSettings s = test::unshaded_exact();
      s.shading.enabled = shading;
      s.step_mm = step;
      s.preintegrate = pre;
      return FrameSetup(vol.meta, tf, s, cam, 40, 40);
    };
    const Image ref = reference_render(setup(1.0 / 16, false), v, 2);
    auto error = [&](double step, bool pre) {
      return cli::image_error(render_image(setup(step, pre), vol.bricks, 2), ref);
    };
    const auto p4 = error(0.25, false), p16 = error(1.0 / 16, false), q4 = error(0.25, true),
               q16 = error(1.0 / 16, true);
    const auto same =
        cli::image_error(render_image(setup(0.25, true), vol.bricks, 2), reference_render(setup(0.25, false), v, 2));
    CAPTURE(shading);
    MESSAGE("shading " << shading << ": RMSE point 1/4 " << p4.linear.rmse << " 1/16 " << p16.linear.rmse
                       << ", pre 1/4 " << q4.linear.rmse << " 1/16 " << q16.linear.rmse
                       << "; pre 1/4 against the reference at 1/4 " << same.linear.rmse << " max "
                       << same.linear.max_abs);
    CHECK(p16.linear.rmse < 0.25 * p4.linear.rmse);
    CHECK(p16.linear.rmse < 5e-4);
    CHECK(q16.linear.rmse < 5e-4);
    if (!shading) {
      CHECK(q16.linear.rmse < 1e-4);
      CHECK(same.linear.rmse < 3e-4);
      CHECK(same.linear.max_abs < 3e-3);
    }
  }
}

// The shader takes the view vector for a light at a perspective camera's eye
// (exact there) and the light's own direction everywhere else: both converge
// to the reference, which always computes the light's direction.
TEST_CASE("shading converges to the reference with the light off the eye and with an orthographic camera") {
  Volume v = shepp_logan_volume(40);
  const BrickedVolume vol = make_bricks(Volume(v), 8);
  const TransferFunction tf = load_transfer_function("ct-skin-bone");
  OrbitSpec o;
  o.azimuth_deg = 30;
  o.elevation_deg = 20;
  OrbitSpec ortho = o;
  ortho.projection = Projection::Orthographic;
  const Camera persp_cam = orbit_camera(vol.meta, o, 1.0), ortho_cam = orbit_camera(vol.meta, ortho, 1.0);
  struct Case {
    const char* name;
    Camera cam;
    std::optional<glm::dvec3> light;
  };
  for (const Case& c : {Case{"light beside the volume", persp_cam, glm::dvec3(-30.0, 10.0, 60.0)},
                        Case{"orthographic, light at the eye", ortho_cam, std::nullopt}}) {
    auto setup = [&](double step) {
      RenderSettings s = test::unshaded_exact();
      s.shading.enabled = true;
      s.shading.light_position = c.light;
      s.step_mm = step;
      return FrameSetup(vol.meta, tf, s, c.cam, 40, 40);
    };
    const Image ref = reference_render(setup(1.0 / 16), v, 2);
    const auto coarse = cli::image_error(render_image(setup(0.25), vol.bricks, 2), ref);
    const auto fine = cli::image_error(render_image(setup(1.0 / 16), vol.bricks, 2), ref);
    const std::string name = c.name;
    CAPTURE(name);
    CAPTURE(coarse.linear.rmse);
    CAPTURE(fine.linear.rmse);
    // Measured: 0.0031 and 0.0039 at 1/4 voxel, 0.00054 and 0.00059 at 1/16.
    CHECK(fine.linear.rmse < 0.25 * coarse.linear.rmse);
    CHECK(fine.linear.rmse < 1e-3);
  }
  // A light put at the eye by hand is the default headlight, to the byte.
  RenderSettings at_eye = test::unshaded_exact(), headlight = at_eye;
  at_eye.shading.enabled = headlight.shading.enabled = true;
  at_eye.shading.light_position = persp_cam.eye;
  CHECK(test::same_bytes(render_image(FrameSetup(vol.meta, tf, at_eye, persp_cam, 40, 40), vol.bricks, 1).pixels,
                         render_image(FrameSetup(vol.meta, tf, headlight, persp_cam, 40, 40), vol.bricks, 1).pixels));
}
