// The ray loop reuses a cell's voxels and central differences for a sample
// in the cell of the sample before (CellCache in ray_caster.cpp). A ray
// advanced one cost unit per call starts every call with nothing to reuse,
// so each of its samples reads its own voxels: the direct computation. Both
// must give the same bytes, for the 16-bit cells and the generic ones, with
// and without pre-integration, where rays cross cells and bricks, and where
// they leap over transparent blocks into another brick.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "common/render/ray_caster.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {
constexpr int kW = 48, kH = 40;

// A smooth field with structure in every direction, so gradients vary within cells.
Volume wavy(ScalarType type) {
  return function_volume({30, 26, 22}, {1.0, 1.2, 1.7}, type, [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return 120.0 + 60.0 * std::sin(0.45 * i) * std::cos(0.3 * j) + 50.0 * std::sin(0.55 * k + 0.2 * i);
  });
}
}  // namespace

TEST_CASE("a sample reusing the cell before gives the bytes of one reading its own voxels") {
  RenderSettings plain, pre;
  pre.preintegrate = true;
  struct Case {
    std::string name;
    Volume vol;
    TransferFunction tf;
  };
  Case cases[] = {{"int16 phantom", shepp_logan_volume(40), test::constant_tf({0.9, 0.6, 0.3}, 0.03)},
                  // Skipped blocks between visible ones: the next sample may lie in another brick.
                  {"int16 phantom, skipping", shepp_logan_volume(40), load_transfer_function("ct-skin-bone")},
                  {"uint8 field", wavy(ScalarType::UInt8), test::constant_tf({0.4, 0.8, 0.5}, 0.04)},
                  {"float32 field", wavy(ScalarType::Float32), test::constant_tf({0.7, 0.7, 0.9}, 0.04)}};
  for (const Case& c : cases) {
    for (int brick_size : {8, 16}) {
      const BrickedVolume vol = make_bricks(Volume(c.vol), brick_size);
      for (const RenderSettings& s : {plain, pre}) {
        OrbitSpec o;
        o.azimuth_deg = 37;
        o.elevation_deg = 23;
        const FrameSetup f(vol.meta, c.tf, s, orbit_camera(vol.meta, o, static_cast<double>(kW) / kH), kW, kH);
        int long_rays = 0, same = 0;
        for (std::uint32_t pixel = 0; pixel < f.pixel_count(); ++pixel) {
          RayState whole, stepped;
          BrickId need = kNoBrick;
          begin_ray(whole, f, pixel);
          advance_ray(whole, f, vol.bricks, UINT32_MAX, &need);
          begin_ray(stepped, f, pixel);
          while (advance_ray(stepped, f, vol.bricks, 1, &need) == RayStatus::OutOfBudget) {
          }
          const PixelColor a = finish_ray(whole, f), b = finish_ray(stepped, f);
          long_rays += whole.samples >= 20;
          same += std::memcmp(&a, &b, sizeof a) == 0 && whole.cost == stepped.cost;
        }
        CAPTURE(c.name);
        CAPTURE(brick_size);
        CAPTURE(s.preintegrate);
        CHECK(long_rays > static_cast<int>(f.pixel_count()) / 8);  // many rays cross many cells
        CHECK(same == static_cast<int>(f.pixel_count()));
      }
    }
  }
}
