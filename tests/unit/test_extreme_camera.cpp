// Extreme camera poses against analytic answers: every pixel of a homogeneous
// volume must be Beer-Lambert over its ray's path through the box (an oracle
// in long double, world space), for rays along the axes, in the faces and
// edges of the box, through its corners, from inside it, from very far and
// very near, and for fields of view near 0 and 180 degrees.
#include <doctest/doctest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "common/render/ray_caster.h"
#include "tests/support/extreme_helpers.h"

using namespace vrc;

namespace {
constexpr double kAlpha = 0.05;  // per mm

Camera perspective(glm::dvec3 eye, glm::dvec3 center, glm::dvec3 up, double fov_deg) {
  Camera c;
  c.eye = eye;
  c.center = center;
  c.up = up;
  c.fov_deg = fov_deg;
  return c;
}

Camera orthographic(glm::dvec3 eye, glm::dvec3 center, glm::dvec3 up, double height) {
  Camera c = perspective(eye, center, up, 30.0);
  c.projection = Projection::Orthographic;
  c.ortho_height = height;
  return c;
}

glm::dvec3 axis(int a, double sign) {
  glm::dvec3 v{0.0};
  v[a] = sign;
  return v;
}

// Spacings are powers of two so that world and index coordinates convert exactly.
BrickedVolume box_volume() { return make_bricks(constant_volume({12, 9, 7}, {0.5, 1.0, 2.0}, 5.0f), 4); }

double extent(const VolumeMeta& m, int a) { return static_cast<double>(m.dims()[a]) * m.spacing[a]; }

PixelColor one_pixel(const BrickedVolume& vol, const Camera& cam, std::uint32_t* cost = nullptr) {
  const FrameSetup f(vol.meta, test::constant_tf(test::kRgb, kAlpha), test::unshaded_exact(), cam, 1, 1);
  const Image img = test::render_checked(f, vol.bricks, 1);
  if (cost) *cost = img.cost[0];
  return img.pixels[0];
}
}  // namespace

TEST_CASE("rays parallel to each axis, either way, through a homogeneous box give exp(-sigma d)") {
  const BrickedVolume vol = box_volume();
  const glm::dvec3 c = volume_center(vol.meta);
  for (int a = 0; a < 3; ++a)
    for (double sign : {1.0, -1.0}) {
      CAPTURE(a);
      CAPTURE(sign);
      const glm::dvec3 eye = c - 100.0 * axis(a, sign), up = axis((a + 1) % 3, 1.0);
      const double cross = std::min(extent(vol.meta, (a + 1) % 3), extent(vol.meta, (a + 2) % 3));
      const auto ortho = test::check_homogeneous(vol, orthographic(eye, c, up, 0.5 * cross), 5, 3, kAlpha);
      CHECK(ortho.hits == 15);
      CHECK(ortho.max_error < 1e-6);
      // The centre pixel of an odd image looks straight down the axis.
      const PixelColor p = one_pixel(vol, perspective(eye, c, up, 10.0));
      CHECK(p.a == doctest::Approx(test::beer_lambert_opacity(kAlpha, 1.0, extent(vol.meta, a))).epsilon(1e-6));
      const auto persp = test::check_homogeneous(vol, perspective(eye, c, up, 3.0), 3, 3, kAlpha);
      CHECK(persp.hits == 9);
      CHECK(persp.max_error < 1e-6);
    }
}

TEST_CASE("a ray in a face or along an edge of the box runs its whole length; one just outside misses") {
  // 8 voxels of 1 mm: the box is [-0.5, 7.5] on every axis.
  const BrickedVolume vol = make_bricks(constant_volume({8, 8, 8}, {1, 1, 1}, 5.0f), 4);
  const double full = test::beer_lambert_opacity(kAlpha, 1.0, 8.0L);
  auto along_x = [&](double y, double z, std::uint32_t* cost = nullptr) {
    return one_pixel(vol, orthographic({-10.0, y, z}, {0.0, y, z}, {0, 0, 1}, 1.0), cost);
  };
  for (const auto& [y, z] : {std::pair{-0.5, 3.0}, {7.5, 3.0}, {3.0, -0.5}, {-0.5, -0.5}, {7.5, 7.5}, {-0.5, 7.5}}) {
    CAPTURE(y);
    CAPTURE(z);
    const PixelColor p = along_x(y, z);
    CHECK(p.a == doctest::Approx(full).epsilon(1e-6));
    CHECK(p.r == doctest::Approx(full * test::kRgb.r).epsilon(1e-6));
  }
  for (const auto& [y, z] : {std::pair{std::nextafter(-0.5, -1.0), 3.0}, {std::nextafter(7.5, 8.0), 7.5}}) {
    std::uint32_t cost = 0;
    const PixelColor p = along_x(y, z, &cost);
    CHECK(p.a == 0.0f);
    CHECK(cost == kRayBoxCost);
  }
  // Diagonal in the plane z = 3, touching the box only along its edge x = y = -0.5: no length, no colour.
  const PixelColor touch = one_pixel(vol, orthographic({-4.5, 3.5, 3.0}, {-0.5, -0.5, 3.0}, {0, 0, 1}, 1.0));
  CHECK(touch.a < 1e-12);
}

TEST_CASE("a ray through two opposite corners crosses the whole diagonal of an anisotropic box") {
  const BrickedVolume vol = box_volume();
  const glm::dvec3 c = volume_center(vol.meta);
  const glm::dvec3 diag{extent(vol.meta, 0), extent(vol.meta, 1), extent(vol.meta, 2)};
  const double want = test::beer_lambert_opacity(kAlpha, 1.0, glm::length(diag));
  for (double sign : {1.0, -1.0}) {
    const glm::dvec3 eye = c + sign * 10.0 * diag;
    CHECK(one_pixel(vol, perspective(eye, c, {0, 0, 1}, 20.0)).a == doctest::Approx(want).epsilon(1e-6));
    CHECK(one_pixel(vol, orthographic(eye, c, {0, 0, 1}, 1.0)).a == doctest::Approx(want).epsilon(1e-6));
    const auto all = test::check_homogeneous(vol, perspective(eye, c, {0, 0, 1}, 20.0), 9, 9, kAlpha);
    CHECK(all.max_error < 1e-6);
  }
}

TEST_CASE("a camera inside the volume sees only the medium between the eye and the box") {
  const BrickedVolume vol = make_bricks(constant_volume({16, 12, 10}, {1, 1, 1}, 5.0f), 8);
  const glm::dvec3 eye{3.25, 5.5, 4.5};
  // Straight along +x and -x the path ends at the faces x = 15.5 and x = -0.5.
  CHECK(one_pixel(vol, perspective(eye, eye + axis(0, 1), {0, 0, 1}, 90)).a ==
        doctest::Approx(test::beer_lambert_opacity(kAlpha, 1.0, 12.25L)).epsilon(1e-6));
  CHECK(one_pixel(vol, perspective(eye, eye - axis(0, 1), {0, 0, 1}, 90)).a ==
        doctest::Approx(test::beer_lambert_opacity(kAlpha, 1.0, 3.75L)).epsilon(1e-6));
  for (const glm::dvec3 look : {glm::dvec3{1, 0.3, -0.2}, glm::dvec3{-1, -1, 1}, glm::dvec3{0, 0, -1}}) {
    CAPTURE(look.x);
    CAPTURE(look.y);
    CAPTURE(look.z);
    const glm::dvec3 up = std::abs(look.z) > 0.9 ? glm::dvec3{0, 1, 0} : glm::dvec3{0, 0, 1};
    const auto r = test::check_homogeneous(vol, perspective(eye, eye + look, up, 90), 7, 5, kAlpha);
    CHECK(r.hits == 35);
    CHECK(r.max_error < 1e-6);
  }
}

TEST_CASE("a camera a million volume sizes away still hits the volume centre") {
  const BrickedVolume vol = box_volume();
  const glm::dvec3 c = volume_center(vol.meta);
  const double r = volume_radius(vol.meta), far = 1e6 * 2.0 * r;
  const glm::dvec3 eye = c - far * axis(1, 1);
  const double thickness = test::beer_lambert_opacity(kAlpha, 1.0, extent(vol.meta, 1));
  // A field of view that frames the volume, about 1e-4 degrees.
  const double fov = 2.0 * std::atan(1.2 * r / far) * 180.0 / 3.14159265358979323846;
  const auto framed = test::check_homogeneous(vol, perspective(eye, c, {0, 0, 1}, fov), 9, 9, kAlpha);
  CHECK(framed.hits > 9);
  CHECK(framed.max_error < 1e-5);
  CHECK(one_pixel(vol, perspective(eye, c, {0, 0, 1}, fov)).a == doctest::Approx(thickness).epsilon(1e-6));
  // At 30 degrees the volume is far below a pixel: only the centre ray meets it.
  const auto tiny = test::check_homogeneous(vol, perspective(eye, c, {0, 0, 1}, 30.0), 3, 3, kAlpha);
  CHECK(tiny.hits == 1);
  CHECK(tiny.max_error < 1e-5);
  const auto ortho = test::check_homogeneous(vol, orthographic(eye, c, {0, 0, 1}, 2.4 * r), 9, 9, kAlpha);
  CHECK(ortho.hits > 9);
  CHECK(ortho.max_error < 1e-5);
}

TEST_CASE("a camera a nanometre from a face, or on it, sees the whole depth behind it") {
  const BrickedVolume vol = box_volume();
  const glm::dvec3 c = volume_center(vol.meta);
  const double face = vol.meta.origin.y - 0.5 * vol.meta.spacing.y;
  for (double gap : {1e-6, 0.0}) {
    CAPTURE(gap);
    const glm::dvec3 eye{c.x, face - gap, c.z};
    CHECK(one_pixel(vol, perspective(eye, c, {0, 0, 1}, 60)).a ==
          doctest::Approx(test::beer_lambert_opacity(kAlpha, 1.0, extent(vol.meta, 1))).epsilon(1e-6));
    const auto all = test::check_homogeneous(vol, perspective(eye, c, {0, 0, 1}, 60), 7, 7, kAlpha);
    CHECK(all.hits == 49);
    CHECK(all.max_error < 1e-6);
  }
}

TEST_CASE("a field of view near 0 degrees equals the orthographic view of the same size") {
  const BrickedVolume vol = make_bricks(shepp_logan_volume(32), 8);
  const TransferFunction tf = load_transfer_function("ct-skin-bone");
  const glm::dvec3 c = volume_center(vol.meta);
  const double fov = 1e-5, height = 20.0;  // mm, inside the volume's 32 mm
  const double far = 0.5 * height / std::tan(0.5 * fov * 3.14159265358979323846 / 180.0);
  const glm::dvec3 eye = c - far * glm::normalize(glm::dvec3{0.3, 1.0, 0.2});
  const FrameSetup fp(vol.meta, tf, test::unshaded_exact(), perspective(eye, c, {0, 0, 1}, fov), 15, 15);
  const FrameSetup fo(vol.meta, tf, test::unshaded_exact(), orthographic(eye, c, {0, 0, 1}, height), 15, 15);
  const Image p = test::render_checked(fp, vol.bricks, 2), o = test::render_checked(fo, vol.bricks, 2);
  double diff = 0.0, lit = 0.0;
  for (std::size_t i = 0; i < p.pixels.size(); ++i) {
    diff = std::max(
        {diff, std::abs(double(p.pixels[i].r) - o.pixels[i].r), std::abs(double(p.pixels[i].a) - o.pixels[i].a)});
    lit += o.pixels[i].a;
  }
  CHECK(lit > 10.0);  // the view shows the phantom, not an empty background
  CHECK(diff < 1e-4);
  const std::size_t centre = 7 * 15 + 7;
  CHECK(std::abs(p.pixels[centre].a - o.pixels[centre].a) < 1e-6);
}

TEST_CASE("a field of view near 180 degrees: nearly sideways rays still follow the box") {
  const BrickedVolume vol = box_volume();
  const glm::dvec3 c = volume_center(vol.meta);
  const auto inside = test::check_homogeneous(vol, perspective(c, c + axis(1, 1), {0, 0, 1}, 179.999), 9, 9, kAlpha);
  CHECK(inside.hits == 81);
  CHECK(inside.max_error < 1e-5);
  const glm::dvec3 near_face{c.x, vol.meta.origin.y - 1.0, c.z};
  const auto outside = test::check_homogeneous(vol, perspective(near_face, c, {0, 0, 1}, 179.999), 9, 9, kAlpha);
  CHECK(outside.hits > 0);
  CHECK(outside.hits < 81);  // the outermost rays run nearly along the face and pass beside the box
  CHECK(outside.max_error < 1e-5);
}

TEST_CASE(
    "an orthographic view larger than the volume: the box's shadow is Beer-Lambert, the rest costs a ray-box test") {
  const BrickedVolume vol = box_volume();
  const glm::dvec3 c = volume_center(vol.meta);
  const Camera cam = orthographic(c + glm::dvec3{-30, -40, 25}, c, {0, 0, 1}, 2.0 * 2.0 * volume_radius(vol.meta));
  const auto r = test::check_homogeneous(vol, cam, 16, 16, kAlpha);
  CHECK(r.hits > 8);
  CHECK(r.hits < 128);
  CHECK(r.max_error < 1e-6);
  const FrameSetup f(vol.meta, test::constant_tf(test::kRgb, kAlpha), test::unshaded_exact(), cam, 16, 16);
  const Image img = test::render_checked(f, vol.bricks, 1);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      if (test::world_path_length(vol.meta, f.rays.ray(x, y)) == 0) CHECK(img.cost[y * 16 + x] == kRayBoxCost);
}
