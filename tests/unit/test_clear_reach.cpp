// Leaping over empty space: the reach it reads is exact, and a ray
// that leaps takes exactly the samples it would take block by block, in any
// budget slices, while visiting far fewer blocks.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>

#include "common/render/clear_reach.h"
#include "common/render/ray_caster.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {
// The definition, by brute force: the largest forward cube of skippable
// blocks (or blocks outside the grid), at most 255.
ClearReach brute_force(const BrickGrid& g, const std::vector<unsigned char>& skippable) {
  const int n[3] = {g.blocks(0), g.blocks(1), g.blocks(2)};
  auto clear = [&](int x, int y, int z) {
    return x < 0 || y < 0 || z < 0 || x >= n[0] || y >= n[1] || z >= n[2] || skippable[g.block_id(x, y, z)];
  };
  ClearReach r;
  for (int o = 0; o < 8; ++o) {
    const int s[3] = {o & 1 ? -1 : 1, o & 2 ? -1 : 1, o & 4 ? -1 : 1};
    r[o].assign(skippable.size(), 0);
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          // Past the grid's largest side the cube holds no more blocks: then 255.
          const int big = std::max({n[0], n[1], n[2]});
          int k = 0;
          for (bool all = true; all && k <= big; k += all) {
            for (int i = 0; i <= k && all; ++i)
              for (int j = 0; j <= k && all; ++j)
                for (int l = 0; l <= k && all; ++l) all = clear(x + s[0] * i, y + s[1] * j, z + s[2] * l);
          }
          if (k > big) k = 255;
          r[o][g.block_id(x, y, z)] = static_cast<std::uint8_t>(k);
        }
  }
  return r;
}

BrickGrid grid_of(std::array<std::int64_t, 3> dims, int brick) {
  BrickGrid g;
  g.dims = dims;
  g.brick_size = brick;
  return g;
}
}  // namespace

TEST_CASE("a block's clear reach per octant is the side of the largest all-skippable cube ahead of it") {
  std::mt19937 rng(7);
  for (const auto& [dims, density] : {std::pair{std::array<std::int64_t, 3>{96, 72, 40}, 0.02},
                                      {{64, 64, 64}, 0.002},
                                      {{8, 200, 16}, 0.05},
                                      {{40, 40, 40}, 0.0}}) {
    const BrickGrid g = grid_of(dims, 32);
    std::vector<unsigned char> skippable(g.block_count());
    std::bernoulli_distribution visible(density);
    for (auto& s : skippable) s = visible(rng) ? 0 : 1;
    CAPTURE(dims[0]);
    CAPTURE(density);
    CHECK(clear_reach(g, skippable) == brute_force(g, skippable));
  }
}

TEST_CASE("a ray leaps over empty space: the same pixel and cost in any budget slices, far fewer block visits") {
  // A small ball in a large empty volume: blocks far from it are tens of blocks clear.
  BrickedVolume vol = make_bricks(sphere_volume(160, 1000.0f, -1000.0f, 0.15), 32);
  const TransferFunction tf = load_transfer_function("ct-bone");
  OrbitSpec o;
  o.azimuth_deg = 23;
  o.elevation_deg = 17;
  constexpr int kW = 40, kH = 40;
  const FrameSetup f(vol.meta, tf, RenderSettings{}, orbit_camera(vol.meta, o, 1.0), kW, kH);
  for (const auto& octant : f.clear) REQUIRE(*std::max_element(octant.begin(), octant.end()) >= 8);

  RenderSettings off;
  off.skip_empty = false;
  off.early_termination = 1.0;
  RenderSettings on = off;
  on.skip_empty = true;
  const FrameSetup f_on(vol.meta, tf, on, f.camera, kW, kH), f_off(vol.meta, tf, off, f.camera, kW, kH);
  CHECK(test::same_bytes(render_image(f_on, vol.bricks, 1).pixels, render_image(f_off, vol.bricks, 1).pixels));

  std::uint64_t visits = 0, blocks_crossed = 0;
  for (std::uint32_t pixel = 0; pixel < f.pixel_count(); pixel += 7) {
    RayState whole;
    BrickId need = kNoBrick;
    begin_ray(whole, f, pixel);
    REQUIRE(advance_ray(whole, f, vol.bricks, UINT32_MAX, &need) == RayStatus::Done);
    for (std::uint32_t budget : {1u, 3u, 17u}) {
      RayState sliced;
      begin_ray(sliced, f, pixel);
      while (advance_ray(sliced, f, vol.bricks, budget, &need) == RayStatus::OutOfBudget) {
      }
      const PixelColor a = finish_ray(whole, f), b = finish_ray(sliced, f);
      CAPTURE(pixel);
      CAPTURE(budget);
      CHECK(std::memcmp(&a, &b, sizeof a) == 0);
      CHECK(whole.cost == sliced.cost);
      CHECK(whole.samples_skipped == sliced.samples_skipped);
    }
    if (whole.count == 0) continue;
    // Cost is the box, the samples taken and the blocks visited.
    visits += whole.cost - kRayBoxCost - whole.samples;
    // The blocks a ray's path crosses, at least: its length over the block diagonal.
    const double length_cells =
        static_cast<double>(whole.count - whole.samples_terminated) * f.step_mm / vol.meta.spacing.x;
    blocks_crossed += static_cast<std::uint64_t>(length_cells / (8.0 * std::sqrt(3.0)));
  }
  CAPTURE(visits);
  CAPTURE(blocks_crossed);
  CHECK(visits * 2 < blocks_crossed);
}
