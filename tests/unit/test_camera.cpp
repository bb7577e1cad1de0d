#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "common/image/orientation_marker.h"
#include "common/render/camera.h"
#include "common/render/visible_box.h"
#include "common/volume/bricks.h"
#include "common/volume/synthetic_volumes.h"

using namespace vrc;

namespace {
VolumeMeta meta_of(std::array<std::int64_t, 3> dims, glm::dvec3 spacing) {
  VolumeMeta m;
  m.grid.dims = dims;
  m.spacing = spacing;
  m.origin = {10.0, -5.0, 3.0};
  return m;
}

// Image position of a world point, by intersecting with the image plane.
glm::dvec2 project(const Camera& c, glm::dvec3 p, int w, int h) {
  const glm::dvec3 f = glm::normalize(c.center - c.eye);
  const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
  const glm::dvec3 u = glm::cross(r, f);
  const glm::dvec3 d = p - c.eye;
  const double t = std::tan(c.fov_deg * M_PI / 360.0);
  const double x = glm::dot(d, r) / glm::dot(d, f) / (t * w / h), y = glm::dot(d, u) / glm::dot(d, f) / t;
  return {(x + 1.0) * 0.5 * w, (1.0 - y) * 0.5 * h};
}
}  // namespace

TEST_CASE("orbit poses: azimuth 0 looks from -y, 90 from +x, elevation 90 from above; distance is kept") {
  const VolumeMeta m = meta_of({64, 64, 40}, {1.0, 1.0, 2.0});
  const glm::dvec3 c = volume_center(m);
  OrbitSpec o;
  o.distance = 500.0;
  auto eye_dir = [&](double az, double el) {
    o.azimuth_deg = az;
    o.elevation_deg = el;
    const Camera cam = orbit_camera(m, o, 1.0);
    CHECK(glm::length(cam.eye - c) == doctest::Approx(500.0));
    CHECK(cam.center == c);
    CHECK(std::abs(glm::dot(glm::normalize(cam.up), glm::normalize(cam.center - cam.eye))) < 1e-12);
    return glm::normalize(cam.eye - c);
  };
  const auto d0 = eye_dir(0, 0), d90 = eye_dir(90, 0), d180 = eye_dir(180, 0), top = eye_dir(0, 90);
  CHECK(d0.y == doctest::Approx(-1.0));
  CHECK(d90.x == doctest::Approx(1.0));
  CHECK(d180.y == doctest::Approx(1.0));
  CHECK(top.z == doctest::Approx(1.0));
  // Turning by a fixed step keeps the eye on a circle about the up axis.
  const auto d5 = eye_dir(5, 0);
  CHECK(std::acos(glm::dot(d0, d5)) * 180.0 / M_PI == doctest::Approx(5.0));
}

TEST_CASE("orbit keeps the up axis: it projects upwards in the image") {
  for (const char* axis : {"z", "-z", "y", "x"}) {
    const VolumeMeta m = meta_of({32, 48, 20}, {1, 1, 1});
    OrbitSpec o;
    o.up_axis = parse_axis(axis);
    o.azimuth_deg = 33;
    o.elevation_deg = 15;
    const Camera cam = orbit_camera(m, o, 1.0);
    CAPTURE(axis);
    CHECK(glm::dot(cam.up, o.up_axis) > 0.9);
    const auto a = project(cam, cam.center, 100, 100), b = project(cam, cam.center + o.up_axis, 100, 100);
    CHECK(b.y < a.y);
    CHECK(std::abs(b.x - a.x) < 1e-9);
  }
}

TEST_CASE("the fitted orbit distance keeps the whole volume in view and centred") {
  for (double aspect : {1.0, 2.0, 0.5}) {
    const VolumeMeta m = meta_of({256, 256, 108}, {0.957, 0.957, 1.5});
    OrbitSpec o;
    o.azimuth_deg = 37;
    o.elevation_deg = 25;
    const Camera cam = orbit_camera(m, o, aspect);
    const int w = static_cast<int>(200 * aspect), h = 200;
    const auto mid = project(cam, volume_center(m), w, h);
    CHECK(mid.x == doctest::Approx(w / 2.0));
    CHECK(mid.y == doctest::Approx(h / 2.0));
    for (int corner = 0; corner < 8; ++corner) {
      glm::dvec3 p = m.origin;
      for (int a = 0; a < 3; ++a)
        if (corner & (1 << a)) p[a] += (m.dims()[a] - 1) * m.spacing[a];
      const auto q = project(cam, p, w, h);
      CAPTURE(aspect);
      CAPTURE(corner);
      CHECK(q.x >= 0);
      CHECK(q.x <= w);
      CHECK(q.y >= 0);
      CHECK(q.y <= h);
    }
  }
}

TEST_CASE("pixel rays go through pixel centres; the centre ray hits the centre") {
  Camera cam;
  cam.eye = {0, -10, 0};
  cam.center = {0, 0, 0};
  cam.up = {0, 0, 1};
  cam.fov_deg = 90;
  const CameraRays rays(cam, 3, 3);
  const Ray mid = rays.ray(1, 1);
  CHECK(mid.dir.y == doctest::Approx(1.0));
  // With a 90 degree field of view, the top-left pixel centre sits at (-2/3, +2/3) on the plane y = 1.
  const Ray tl = rays.ray(0, 0);
  CHECK(tl.dir.x / tl.dir.y == doctest::Approx(-2.0 / 3.0));
  CHECK(tl.dir.z / tl.dir.y == doctest::Approx(2.0 / 3.0));
  CHECK(glm::length(tl.dir) == doctest::Approx(1.0));
}

TEST_CASE("orthographic rays are parallel and offset on the image plane") {
  Camera cam;
  cam.eye = {0, -10, 0};
  cam.up = {0, 0, 1};
  cam.projection = Projection::Orthographic;
  cam.ortho_height = 4.0;
  const CameraRays rays(cam, 4, 2);
  const Ray a = rays.ray(0, 0), b = rays.ray(3, 1);
  CHECK(a.dir == b.dir);
  CHECK(a.origin.x == doctest::Approx(-3.0));  // half width 4, pixel centre at 1/8 of the width
  CHECK(a.origin.z == doctest::Approx(1.0));
  CHECK(b.origin.x == doctest::Approx(3.0));
}

TEST_CASE("an explicit camera whose up is parallel to the view is refused") {
  Camera cam;
  cam.eye = {0, 0, -5};
  cam.up = {0, 0, 1};
  CHECK_THROWS_AS(CameraRays(cam, 4, 4), std::invalid_argument);
  CHECK_THROWS_AS(parse_axis("w"), std::invalid_argument);
  CHECK(parse_axis("-y") == glm::dvec3(0, -1, 0));
  CHECK(parse_axis("1,2,3") == glm::dvec3(1, 2, 3));
}

TEST_CASE("--fit visible frames the bricks the transfer function shows, and the orbit turns about them") {
  // 33^3 voxels of air, bone in the corner x, y, z > 24 (bricks of 8 cells: the last brick on each axis).
  const BrickedVolume b =
      make_bricks(function_volume({33, 33, 33}, {1, 1, 1}, ScalarType::Int16,
                                  [](auto x, auto y, auto z) { return x > 24 && y > 24 && z > 24 ? 2000.0 : -1000.0; }),
                  8);
  const auto box = visible_box(b.meta, load_transfer_function("ct-bone"), RenderSettings{});
  REQUIRE(box);
  // The bricks whose values reach the bone: cells 24..32 on each axis (brick 3 takes cell 24's voxel 25 too).
  CHECK(box->lo == glm::dvec3(24, 24, 24));
  CHECK(box->hi == glm::dvec3(32, 32, 32));
  OrbitSpec o;
  o.fit = box;
  const Camera fitted = orbit_camera(b.meta, o, 1.0);
  CHECK(fitted.center == glm::dvec3(28, 28, 28));
  CHECK(glm::length(fitted.eye - fitted.center) <
        glm::length(orbit_camera(b.meta, OrbitSpec{}, 1.0).eye - volume_center(b.meta)) / 3);
  // Nothing visible: nothing to fit (the caller keeps the whole volume); MIP hides nothing.
  const auto nothing = visible_box(
      make_bricks(function_volume({9, 9, 9}, {1, 1, 1}, ScalarType::Int16, [](auto, auto, auto) { return -1000.0; }), 8)
          .meta,
      load_transfer_function("ct-bone"), RenderSettings{});
  CHECK_FALSE(nothing.has_value());
  const auto mip = visible_box(b.meta, load_transfer_function("mip-grey"), RenderSettings{});
  REQUIRE(mip);
  CHECK(mip->lo == glm::dvec3(0, 0, 0));
  CHECK(mip->hi == glm::dvec3(32, 32, 32));
}

TEST_CASE("--orientation-marker: each edge is labelled with the patient direction it faces") {
  const auto letters = [](const char* view) {
    OrbitSpec o;
    REQUIRE(patient_view(view, o.azimuth_deg, o.elevation_deg));
    const EdgeLetters e = edge_letters(orbit_orientation(o));
    return std::string{e.left, e.right, e.top, e.bottom};
  };
  // left, right, top, bottom: facing the patient their right is on the viewer's left.
  CHECK(letters("anterior") == "RLSI");
  CHECK(letters("posterior") == "LRSI");
  CHECK(letters("left") == "APSI");
  CHECK(letters("right") == "PASI");
  CHECK(letters("inferior") == "RLAP");  // as axial images are read
  CHECK(letters("superior") == "LRAP");
  // The letters land at the edges' middles; the centre and a too-small image are left alone.
  std::vector<std::uint8_t> rgb(64 * 48 * 3, 100);
  OrbitSpec o;
  draw_orientation_marker(rgb, 64, 48, orbit_orientation(o));
  const auto at = [&](int x, int y) { return rgb[3 * static_cast<std::size_t>(y * 64 + x)]; };
  CHECK(at(32, 24) == 100);
  int changed = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 10; ++x) changed += at(x, y) != 100;
  CHECK(changed > 20);
  std::vector<std::uint8_t> tiny(8 * 8 * 3, 100);
  draw_orientation_marker(tiny, 8, 8, orbit_orientation(o));
  CHECK(std::all_of(tiny.begin(), tiny.end(), [](std::uint8_t v) { return v == 100; }));
}

TEST_CASE("an explicit camera turned about its up vector through its centre, right-handed; 0 degrees leaves it") {
  Camera c;
  c.eye = {11.0, 2.0, 7.0};
  c.center = {1.0, 2.0, 3.0};
  c.up = {0.0, 0.0, 2.0};  // not unit: only its direction counts
  const Camera q = turned(c, 90.0);
  CHECK(q.eye.x == doctest::Approx(1.0));
  CHECK(q.eye.y == doctest::Approx(12.0));  // +x turned about +z goes to +y
  CHECK(q.eye.z == doctest::Approx(7.0));   // the height along up is kept
  CHECK(q.center == c.center);
  CHECK(q.up == c.up);
  const Camera full = turned(c, 360.0);
  CHECK(glm::length(full.eye - c.eye) < 1e-9);
  CHECK(turned(c, 0.0).eye == c.eye);
  // Two turns add up.
  CHECK(glm::length(turned(turned(c, 30.0), 45.0).eye - turned(c, 75.0).eye) < 1e-9);
}
