// Extreme volumes and transfer functions against analytic answers: one-voxel
// axes, anisotropic spacing, huge and constant values, transfer functions of
// one point, all clear or all opaque.
#include <doctest/doctest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <nlohmann/json.hpp>

#include "common/render/ray_caster.h"
#include "common/volume/volume_io.h"
#include "tests/support/extreme_helpers.h"
#include "tests/support/volume_files.h"

using namespace vrc;

namespace {
Camera orbit(const VolumeMeta& m, double azimuth, double elevation, Projection p) {
  OrbitSpec o;
  o.azimuth_deg = azimuth;
  o.elevation_deg = elevation;
  o.projection = p;
  return orbit_camera(m, o, 7.0 / 5.0);
}

// A camera looking along +axis `a` at the volume centre, orthographic, one pixel per ray we ask for.
Camera ortho_along(const VolumeMeta& m, int a, double height) {
  Camera c;
  c.projection = Projection::Orthographic;
  c.center = volume_center(m);
  c.eye = c.center;
  c.eye[a] -= 10.0 * volume_radius(m) + 10.0;
  c.up = a == 2 ? glm::dvec3{0, 1, 0} : glm::dvec3{0, 0, 1};
  c.ortho_height = height;
  return c;
}

TransferFunction grey_ramp(double lo, double hi, double alpha) {
  TransferFunction tf;
  tf.name = "ramp";
  tf.color = {{lo, {0, 0, 0}}, {hi, {1, 1, 1}}};
  tf.opacity = {{lo, alpha}, {hi, alpha}};
  return tf;
}
}  // namespace

TEST_CASE("volumes with one-voxel axes (1x1x1, 1xNxN, Nx1x1, ...) are boxes of their spacing from every side") {
  for (const auto& dims :
       {std::array<std::int64_t, 3>{1, 1, 1}, {1, 9, 9}, {9, 1, 1}, {1, 1, 9}, {9, 9, 1}, {1, 9, 1}}) {
    const BrickedVolume vol = make_bricks(constant_volume(dims, {0.5, 1.0, 2.0}, 5.0f), 4);
    for (const Projection p : {Projection::Perspective, Projection::Orthographic})
      for (double az : {0.0, 37.0, 90.0})
        for (double el : {0.0, 25.0, 90.0}) {
          CAPTURE(dims[0]);
          CAPTURE(dims[1]);
          CAPTURE(dims[2]);
          CAPTURE(az);
          CAPTURE(el);
          const auto r = test::check_homogeneous(vol, orbit(vol.meta, az, el, p), 7, 5, 0.3);
          CHECK(r.hits > 0);
          CHECK(r.max_error < 1e-6);
        }
  }
}

TEST_CASE("a 1x1x1 volume renders its constant colour exactly where rays hit its box, and the background elsewhere") {
  const BrickedVolume vol = make_bricks(constant_volume({1, 1, 1}, {2, 2, 2}, 7.0f), 32);
  RenderSettings s = test::unshaded_exact();
  s.background = {0.1, 0.1, 0.1};
  // 8x8 pixels over 4 mm: pixel centres at +-0.25, 0.75, 1.25, 1.75 mm; the box is [-1, 1].
  const FrameSetup f(vol.meta, test::constant_tf(test::kRgb, 1.0), s, ortho_along(vol.meta, 1, 4.0), 8, 8);
  const Image img = test::render_checked(f, vol.bricks, 1);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const PixelColor& p = img.pixels[y * 8 + x];
      const bool hit = x >= 2 && x < 6 && y >= 2 && y < 6;
      CAPTURE(x);
      CAPTURE(y);
      CHECK(p.r == doctest::Approx(hit ? test::kRgb.r : 0.1).epsilon(1e-6));
      CHECK(p.b == doctest::Approx(hit ? test::kRgb.b : 0.1).epsilon(1e-6));
      CHECK(p.a == (hit ? 1.0f : 0.0f));
    }
  // Shaded, the gradient of a single voxel is zero: the ambient term alone, no NaN.
  RenderSettings lit = s;
  lit.shading.enabled = true;
  const FrameSetup fl(vol.meta, test::constant_tf(test::kRgb, 1.0), lit, ortho_along(vol.meta, 1, 4.0), 8, 8);
  const PixelColor p = test::render_checked(fl, vol.bricks, 1).pixels[3 * 8 + 3];
  CHECK(p.g == doctest::Approx(test::kRgb.g * lit.shading.ambient).epsilon(1e-6));
}

TEST_CASE("1xNxN and Nx1x1 volumes: the value seen through the one-voxel axis is the ramp along the other") {
  // Value 10 j along the long axis, a grey ramp 0..100 and opaque: the pixel is j / 10 where its ray crosses j.
  const auto tf = grey_ramp(0, 100, 1.0);
  for (const auto& [dims, long_axis, view_axis] :
       {std::tuple{std::array<std::int64_t, 3>{1, 11, 11}, 1, 0}, {std::array<std::int64_t, 3>{11, 1, 1}, 0, 1}}) {
    const int la = long_axis;
    const BrickedVolume vol =
        make_bricks(function_volume(dims, {1, 1, 1}, ScalarType::Float32,
                                    [la](auto i, auto j, auto k) { return 10.0 * (la == 0 ? i : (la == 1 ? j : k)); }),
                    4);
    const FrameSetup f(vol.meta, tf, test::unshaded_exact(), ortho_along(vol.meta, view_axis, 13.0), 13, 13);
    const Image img = test::render_checked(f, vol.bricks, 1);
    int hits = 0;
    for (int y = 0; y < 13; ++y)
      for (int x = 0; x < 13; ++x) {
        const Ray ray = f.rays.ray(x, y);
        if (test::world_path_length(vol.meta, ray) == 0) continue;
        ++hits;
        const double j = std::clamp(ray.origin[la], 0.0, 10.0);  // rays in the rim see the edge voxel
        CAPTURE(x);
        CAPTURE(y);
        CHECK(img.pixels[y * 13 + x].r == doctest::Approx(j / 10.0).epsilon(1e-5));
        CHECK(img.pixels[y * 13 + x].a == 1.0f);
      }
    CHECK(hits >= 11);
  }
}

TEST_CASE("anisotropic spacing 0.3 x 0.3 x 5 mm: path lengths and shading normals in world space") {
  const glm::dvec3 spacing{0.3, 0.3, 5.0};
  const BrickedVolume flat = make_bricks(constant_volume({16, 16, 4}, spacing, 5.0f), 8);
  for (double az : {0.0, 20.0, 90.0})
    for (double el : {0.0, 45.0, 89.0}) {
      CAPTURE(az);
      CAPTURE(el);
      const auto r = test::check_homogeneous(flat, orbit(flat.meta, az, el, Projection::Perspective), 7, 5, 0.05);
      CHECK(r.hits > 0);
      CHECK(r.max_error < 1e-6);
    }
  // v = i + k: the world gradient is (1 / 0.3, 0, 1 / 5) per mm. A headlight on a one-pixel view
  // lights along the ray, so diffuse = |n . d| and specular = |n . d|^shininess.
  const BrickedVolume ramp = make_bricks(
      function_volume({12, 12, 12}, spacing, ScalarType::Float32, [](auto i, auto, auto k) { return double(i + k); }),
      4);
  TransferFunction tf;
  tf.color = {{0, {0.5, 0.5, 0.5}}};
  tf.opacity = {{10, 0.0}, {10.5, 1.0}};  // first reached well inside the volume
  RenderSettings s = test::unshaded_exact();
  s.shading.enabled = true;
  const glm::dvec3 g = glm::normalize(glm::dvec3{1 / 0.3, 0, 1 / 5.0});
  for (int a : {0, 2}) {
    CAPTURE(a);
    const FrameSetup f(ramp.meta, tf, s, ortho_along(ramp.meta, a, 1.0), 1, 1);
    const PixelColor p = test::render_checked(f, ramp.bricks, 1).pixels[0];
    const double nd = std::abs(g[a]);
    const double want =
        0.5 * (s.shading.ambient + s.shading.diffuse * nd) + s.shading.specular * std::pow(nd, s.shading.shininess);
    CHECK(p.r == doctest::Approx(want).epsilon(1e-4));
    CHECK(p.a == 1.0f);
  }
}

TEST_CASE("constant volumes of every voxel type have zero gradients: shading gives the ambient term, never NaN") {
  for (ScalarType t :
       {ScalarType::UInt8, ScalarType::Int16, ScalarType::UInt16, ScalarType::Float32, ScalarType::Float64}) {
    CAPTURE(scalar_name(t));
    const BrickedVolume vol =
        make_bricks(function_volume({9, 8, 7}, {1, 1, 1}, t, [](auto, auto, auto) { return 50.0; }), 4);
    RenderSettings s;  // shaded, early termination on
    s.shading.ambient = 0.4;
    const FrameSetup f(vol.meta, test::constant_tf(test::kRgb, 1.0), s,
                       orbit(vol.meta, 30, 20, Projection::Perspective), 7, 5);
    const Image img = test::render_checked(f, vol.bricks, 1);
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 7; ++x) {
        if (test::world_path_length(vol.meta, f.rays.ray(x, y)) == 0) continue;
        const PixelColor& p = img.pixels[y * 7 + x];
        CHECK(p.r == doctest::Approx(0.4 * test::kRgb.r).epsilon(1e-6));
        CHECK(p.b == doctest::Approx(0.4 * test::kRgb.b).epsilon(1e-6));
      }
  }
}

TEST_CASE("float32 values up to 3e38 interpolate, classify and shade: huge gradients keep their normals") {
  // A ramp 0 .. 3e38 along x: neighbours 3e37 apart, gradients of 3e37 per mm whose squares overflow float.
  const double big = 3e38;
  const BrickedVolume vol = make_bricks(
      function_volume({11, 6, 6}, {1, 1, 1}, ScalarType::Float32, [&](auto i, auto, auto) { return big * i / 10.0; }),
      4);
  const FrameSetup grey(vol.meta, grey_ramp(0, big, 1.0), test::unshaded_exact(), ortho_along(vol.meta, 1, 3.0), 11, 3);
  const Image img = test::render_checked(grey, vol.bricks, 1);
  // Opaque: each pixel is the grey level of the value where its ray enters, v = big i / 10.
  for (int x = 0; x < 11; ++x) {
    CAPTURE(x);
    CHECK(img.pixels[11 + x].r ==
          doctest::Approx(std::clamp(grey.rays.ray(x, 1).origin.x, 0.0, 10.0) / 10.0).epsilon(1e-5));
  }
  // White and opaque, shaded with a headlight: looking along the gradient the diffuse term is
  // full, looking across it there is none.
  RenderSettings s = test::unshaded_exact();
  s.shading.enabled = true;
  s.shading.ambient = 0.2;
  s.shading.diffuse = 0.5;
  s.shading.specular = 0.0;
  for (const auto& [view_axis, want] : {std::pair{0, 0.7}, {1, 0.2}}) {
    CAPTURE(view_axis);
    const FrameSetup f(vol.meta, test::constant_tf({1, 1, 1}, 1.0), s, ortho_along(vol.meta, view_axis, 1.0), 1, 1);
    CHECK(test::render_checked(f, vol.bricks, 1).pixels[0].r == doctest::Approx(want).epsilon(1e-5));
  }
}

TEST_CASE("transfer functions of one point are constant: a homogeneous medium of that opacity") {
  const BrickedVolume vol = make_bricks(constant_volume({10, 8, 6}, {1, 1, 1}, 5.0f), 4);
  const TransferFunction one = parse_transfer_function(
      nlohmann::json::parse(R"({"color": [[-300, 0.3, 0.6, 0.9]], "opacity": [[2000, 0.2]]})"), "one point");
  const FrameSetup f(vol.meta, one, test::unshaded_exact(), orbit(vol.meta, 30, 20, Projection::Perspective), 7, 5);
  const Image img = test::render_checked(f, vol.bricks, 1);
  const auto ref = test::check_homogeneous(vol, orbit(vol.meta, 30, 20, Projection::Perspective), 7, 5, 0.2);
  CHECK(ref.hits > 0);
  CHECK(ref.max_error < 1e-6);
  // The same bytes as the two-point constant function check_homogeneous used.
  const FrameSetup g(vol.meta, test::constant_tf(test::kRgb, 0.2), test::unshaded_exact(),
                     orbit(vol.meta, 30, 20, Projection::Perspective), 7, 5);
  CHECK(test::same_bytes(img.pixels, test::render_checked(g, vol.bricks, 1).pixels));
}

TEST_CASE("an all-clear transfer function gives the background and takes no sample: a ray costs its ray-box test") {
  const BrickedVolume vol = make_bricks(shepp_logan_volume(32), 8);
  RenderSettings s;
  s.background = {0.2, 0.4, 0.6};
  const FrameSetup f(vol.meta, test::constant_tf(test::kRgb, 0.0), s, orbit(vol.meta, 30, 20, Projection::Perspective),
                     24, 20);
  RenderCounters c;
  const Image img = test::render_checked(f, vol.bricks, 2, &c);
  for (const PixelColor& p : img.pixels) {
    CHECK(p.r == 0.2f);
    CHECK(p.b == 0.6f);
    CHECK(p.a == 0.0f);
  }
  CHECK(c.samples == 0);
  CHECK(f.transparent_bricks() == vol.meta.grid.brick_count());
  // No block is visible, so the footprint keeps no pixel: no ray enters a block.
  CHECK(f.visible.empty);
  CHECK(c.samples_skipped == 0);
  CHECK(c.blocks_skipped == 0);
  CHECK(c.cost == kRayBoxCost * f.pixel_count());
}

TEST_CASE("an all-opaque transfer function: one sample per ray, the colour of the first sample") {
  // v = 100 (i - 8) under a grey ramp over -1000..1000: the pixel is the grey level where its ray enters.
  const BrickedVolume vol = make_bricks(
      function_volume({17, 12, 10}, {1, 1, 1}, ScalarType::Int16, [](auto i, auto, auto) { return 100.0 * (i - 8); }),
      8);
  RenderSettings s;  // early termination at 0.99
  s.shading.enabled = false;
  const TransferFunction tf = grey_ramp(-1000, 1000, 1.0);
  const Camera cam = ortho_along(vol.meta, 1, 8.0);
  const FrameSetup f(vol.meta, tf, s, cam, 9, 9);
  RenderCounters c;
  const Image img = test::render_checked(f, vol.bricks, 1, &c);
  CHECK(c.samples == f.pixel_count());  // every ray hits, and stops at its first sample
  CHECK(c.samples_skipped == 0);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 9; ++x) {
      const double v = 100.0 * (std::clamp(f.rays.ray(x, y).origin.x, 0.0, 16.0) - 8.0);
      CHECK(img.pixels[y * 9 + x].r == doctest::Approx((v + 1000.0) / 2000.0).epsilon(1e-5));
      CHECK(img.pixels[y * 9 + x].a == 1.0f);
    }
  // Without early termination every sample is taken, and adds nothing once the ray is opaque.
  RenderSettings all = s;
  all.early_termination = 1.0;
  const FrameSetup g(vol.meta, tf, all, cam, 9, 9);
  RenderCounters ca;
  const Image full = test::render_checked(g, vol.bricks, 1, &ca);
  CHECK(ca.samples > 20 * c.samples);
  CHECK(test::same_bytes(full.pixels, img.pixels));
}

TEST_CASE("a NIfTI scaling that takes values beyond float32 is refused at load, naming the value") {
  test::TempDir dir;
  const test::Sample s = test::make_sample(ScalarType::Int16);
  const auto path = dir.file("scaled.nii");
  test::write_nifti(path, test::nifti_header(s, false, {.slope = 1e36f, .inter = 0.0f}), s, false, false);
  const std::string want = path + ": scaled voxel value";
  CHECK_THROWS_WITH_AS(load_volume(path), doctest::Contains(want.c_str()), VolumeError);
  CHECK_THROWS_WITH_AS(load_volume(path), doctest::Contains("is beyond float32's range"), VolumeError);
  // Within range the same file loads: 1e30 times values of a few thousand.
  test::write_nifti(path, test::nifti_header(s, false, {.slope = 1e30f, .inter = 0.0f}), s, false, false);
  CHECK(load_volume(path).value_scale == doctest::Approx(1e30).epsilon(1e-6));
}
