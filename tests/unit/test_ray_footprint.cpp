// The image footprint (ray_footprint.h): a pixel it leaves out has a ray that
// misses the volume box, or that reaches no block the transfer function leaves
// visible; and it leaves out most of the pixels that do miss.
#include <doctest/doctest.h>

#include <cstring>
#include <random>

#include "common/render/ray_caster.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {
// A random camera about (and sometimes inside) the volume: orbit or explicit,
// perspective or orthographic.
Camera random_camera(std::mt19937& rng, const VolumeMeta& m, double aspect) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Camera c;
  if (unit(rng) < 0.5) {
    OrbitSpec o;
    o.azimuth_deg = 360.0 * unit(rng);
    o.elevation_deg = -89.0 + 178.0 * unit(rng);
    o.fov_deg = 5.0 + 115.0 * unit(rng);
    const double r = unit(rng);
    o.distance = r < 0.4 ? 0.0 : volume_radius(m) * (r < 0.7 ? 0.05 + unit(rng) : 1.0 + 9.0 * unit(rng));
    o.projection = unit(rng) < 0.3 ? Projection::Orthographic : Projection::Perspective;
    c = orbit_camera(m, o, aspect);
    if (o.projection == Projection::Orthographic) c.ortho_height = volume_radius(m) * (0.2 + 3.0 * unit(rng));
  } else {
    const glm::dvec3 mid = volume_center(m);
    const double r = volume_radius(m);
    auto around = [&](double spread) {
      return mid + spread * r * glm::dvec3(2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0);
    };
    c.eye = around(unit(rng) < 0.3 ? 0.8 : 4.0);
    c.center = around(0.5);
    c.up = glm::dvec3(2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0);
    c.fov_deg = 5.0 + 115.0 * unit(rng);
    if (unit(rng) < 0.3) {
      c.projection = Projection::Orthographic;
      c.ortho_height = r * (0.2 + 3.0 * unit(rng));
    }
  }
  return c;
}

bool same_entry(const RayState& a, const RayState& b) {
  return a.pixel == b.pixel && a.done == b.done && a.cost == b.cost && a.count == b.count && a.entry == b.entry &&
         a.dir == b.dir && a.world_dir == b.world_dir && a.last_ds == b.last_ds;
}
}  // namespace

TEST_CASE("a pixel the footprint leaves out has a ray that misses the volume box") {
  std::mt19937 rng(11);
  const struct {
    std::array<std::int64_t, 3> dims;
    glm::dvec3 spacing, origin;
  } volumes[] = {{{40, 40, 40}, {1.0, 1.0, 1.0}, {0.0, 0.0, 0.0}},
                 {{64, 30, 12}, {0.7, 0.9, 2.5}, {-120.0, 35.0, -8.0}},
                 {{2, 90, 33}, {3.0, 0.4, 1.1}, {1e3, -1e3, 0.5}}};
  RenderSettings s;
  s.skip_empty = false;  // nothing skippable: the footprint is that of the volume box
  const TransferFunction tf = test::constant_tf({1.0, 1.0, 1.0}, 0.5);
  std::uint64_t missed = 0, left_out = 0;
  for (const auto& v : volumes) {
    BrickedVolume vol = make_bricks(constant_volume(v.dims, v.spacing, 1.0f), 32);
    vol.meta.origin = v.origin;
    for (int k = 0; k < 60; ++k) {
      std::uniform_int_distribution<int> side(1, 48);
      const int w = side(rng), h = side(rng);
      const Camera cam = random_camera(rng, vol.meta, static_cast<double>(w) / h);
      const FrameSetup f(vol.meta, tf, s, cam, w, h);
      for (std::uint32_t p = 0; p < f.pixel_count(); ++p) {
        const int x = static_cast<int>(p % w), y = static_cast<int>(p / w);
        RayState exact, fast;
        begin_ray_in_box(exact, f, p);
        begin_ray(fast, f, p);
        missed += exact.done;
        if (f.footprint.may_see(x, y)) {
          CHECK(same_entry(exact, fast));
          continue;
        }
        ++left_out;
        CAPTURE(k);
        CAPTURE(x);
        CAPTURE(y);
        REQUIRE(exact.done);
        CHECK(fast.done);
        CHECK(fast.cost == exact.cost);
        CHECK(same_entry(exact, fast));
      }
    }
  }
  // Rays a column beside the box's outline are kept, so not every miss is left out.
  CAPTURE(missed);
  CAPTURE(left_out);
  CHECK(left_out > 0.8 * static_cast<double>(missed));
}

TEST_CASE("a pixel the footprint leaves out reaches no visible block: skipping draws it as the background") {
  // A small ball in a large empty volume: most rays that enter the box cross only transparent blocks.
  const BrickedVolume vol = make_bricks(sphere_volume(96, 1000.0f, -1000.0f, 0.25), 16);
  const TransferFunction tf = load_transfer_function("ct-bone");
  std::mt19937 rng(5);
  for (bool pre : {false, true}) {
    RenderSettings on;
    on.early_termination = 1.0;
    on.preintegrate = pre;
    RenderSettings off = on;
    off.skip_empty = false;
    std::uint64_t into_box = 0;
    for (int k = 0; k < 12; ++k) {
      constexpr int kW = 48, kH = 40;
      const Camera cam = random_camera(rng, vol.meta, static_cast<double>(kW) / kH);
      const FrameSetup f_on(vol.meta, tf, on, cam, kW, kH), f_off(vol.meta, tf, off, cam, kW, kH);
      REQUIRE_FALSE(f_on.visible.empty);
      const Image a = render_image(f_on, vol.bricks, 1), b = render_image(f_off, vol.bricks, 1);
      CAPTURE(pre);
      CAPTURE(k);
      CHECK(test::same_bytes(a.pixels, b.pixels));
      for (std::uint32_t p = 0; p < f_on.pixel_count(); ++p) {
        if (f_on.may_see(p)) continue;
        // The whole ray, with skipping on, as it would run without the footprint.
        RayState ray;
        begin_ray_in_box(ray, f_on, p);
        BrickId need = kNoBrick;
        REQUIRE(advance_ray(ray, f_on, vol.bricks, UINT32_MAX, &need) == RayStatus::Done);
        into_box += ray.count > 0;
        CAPTURE(p);
        CHECK(ray.samples == 0);
        CHECK(ray.transmittance == 1.0);
        CHECK(a.cost[p] == kRayBoxCost);
      }
    }
    // The footprint is the visible blocks', not the volume box's.
    CHECK(into_box > 1000);
  }
}

TEST_CASE("a kept pixel's ray skips the samples before and after where it may meet a visible block") {
  // Two boxes of bone in air, int16 with unequal spacings, laid on the
  // blocks (8 cells) so that their cells fill their blocks to the faces:
  // the near bound then leaves the cut little slack beyond its margins (a
  // cell and a step), and a cut 3 steps too deep there changes colours. The
  // far bound, a box's farthest corner, leaves more: it takes 11 steps.
  auto in = [](std::int64_t c, std::int64_t lo, std::int64_t hi) { return c > lo && c < hi; };
  Volume v = function_volume({96, 64, 56}, {0.8, 1.0, 1.5}, ScalarType::Int16, [&](auto x, auto y, auto z) {
    const bool a = in(x, 16, 40) && in(y, 8, 32) && in(z, 16, 40), b = in(x, 56, 88) && in(y, 32, 56) && in(z, 8, 32);
    return a || b ? 1000.0 : -1000.0;
  });
  const BrickedVolume vol = make_bricks(std::move(v), 32);
  const TransferFunction tf = load_transfer_function("ct-bone");
  std::mt19937 rng(23);
  for (bool pre : {false, true}) {
    RenderSettings s;
    s.early_termination = 1.0;  // every ray runs its whole length: the cut is all that differs
    s.preintegrate = pre;
    std::uint64_t cut = 0, outside = 0, bounded = 0, cost_whole = 0, cost_part = 0;
    for (int k = 0; k < 16; ++k) {
      constexpr int kW = 40, kH = 36;
      const Camera cam = random_camera(rng, vol.meta, static_cast<double>(kW) / kH);
      const FrameSetup f(vol.meta, tf, s, cam, kW, kH);
      for (std::uint32_t p = 0; p < f.pixel_count(); ++p) {
        if (!f.may_see(p)) continue;
        RayState whole, part;
        begin_ray_in_box(whole, f, p);
        begin_ray(part, f, p);
        REQUIRE(same_entry(whole, part));
        if (part.done) continue;
        const std::uint64_t samples = sample_count(whole, pre);
        const std::uint64_t first = part.next, end = std::min(part.end, samples);
        CHECK(first <= end);
        cut += first + (samples - end);
        bounded += part.end != RayState{}.end;
        BrickId need = kNoBrick;
        REQUIRE(advance_ray(whole, f, vol.bricks, UINT32_MAX, &need) == RayStatus::Done);
        REQUIRE(advance_ray(part, f, vol.bricks, UINT32_MAX, &need) == RayStatus::Done);
        outside += whole.samples_skipped;
        CAPTURE(pre);
        CAPTURE(k);
        CAPTURE(p);
        const PixelColor a = finish_ray(whole, f), b = finish_ray(part, f);
        CHECK(std::memcmp(&a, &b, sizeof a) == 0);
        // The cut samples are counted as skipped, and none of the others changes.
        CHECK(part.samples == whole.samples);
        CHECK(part.samples_skipped == whole.samples_skipped);
        cost_whole += whole.cost;
        cost_part += part.cost;
      }
    }
    // The cut is a good part of what the skipped blocks hold. A ray cut
    // short may pay a visit more than the whole ray (its first block's clear
    // cube may be smaller than the one the whole ray leapt from), but fewer
    // in all.
    CAPTURE(pre);
    CAPTURE(cut);
    CAPTURE(outside);
    CAPTURE(bounded);
    CAPTURE(cost_whole);
    CAPTURE(cost_part);
    CHECK(bounded > 1000);
    CHECK(cut > outside / 6);
    CHECK(cost_part < cost_whole);
  }
}

TEST_CASE("a row outside the tabled ones gets the same depths from its outlines, and renders the same bytes") {
  // A slave tables only its own rows (ray_footprint.h); help pixels of other rows look their depths up.
  const BrickedVolume vol = make_bricks(sphere_volume(96, 1000.0f, -1000.0f, 0.25), 16);
  const TransferFunction tf = load_transfer_function("ct-bone");
  std::mt19937 rng(11);
  RenderSettings s;
  s.early_termination = 1.0;
  int narrowed = 0;
  for (int k = 0; k < 12; ++k) {
    constexpr int kW = 48, kH = 40;
    const Camera cam = random_camera(rng, vol.meta, static_cast<double>(kW) / kH);
    const FrameSetup all(vol.meta, tf, s, cam, kW, kH);
    for (const RowSpan rows : {RowSpan{0, 0}, RowSpan{7, 19}, RowSpan{30, 1000}}) {
      const FrameSetup some(all, cam, rows);
      CAPTURE(k);
      CAPTURE(rows.lo);
      CAPTURE(rows.hi);
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          const auto a = all.footprint.depths(x, y), b = some.footprint.depths(x, y);
          CHECK(std::memcmp(&a, &b, sizeof a) == 0);
          narrowed += a.near != 0.0f || a.far != INFINITY;
        }
      CHECK(test::same_bytes(render_image(all, vol.bricks, 1).pixels, render_image(some, vol.bricks, 1).pixels));
    }
  }
  CHECK(narrowed > 1000);  // the outlines bound most kept pixels' depths
}
