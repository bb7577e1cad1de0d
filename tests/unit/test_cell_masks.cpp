#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "common/render/cell_masks.h"
#include "common/render/classification.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {
// Transparent up to 100, opaque from 101 on: the bone-like step of a CT preset.
TransferFunction step_tf(glm::dvec3 rgb) {
  TransferFunction tf;
  tf.name = "step";
  tf.color = {{0.0, rgb}, {255.0, rgb}};
  tf.opacity = {{0.0, 0.0}, {100.0, 0.0}, {101.0, 0.5}, {255.0, 0.5}};
  return tf;
}
}  // namespace

TEST_CASE("a cell is marked transparent exactly when its 8 corners classify to opacity 0") {
  // One bright voxel at (2, 2, 2) in a dark 5^3 volume: only the 8 cells that
  // have it as a corner can yield a visible sample.
  Volume v = function_volume({5, 5, 5}, {1, 1, 1}, ScalarType::UInt8,
                             [](auto i, auto j, auto k) { return i == 2 && j == 2 && k == 2 ? 200.0 : 10.0; });
  const BrickedVolume b = make_bricks(std::move(v), 32);
  const ClassificationTable table(step_tf({1, 1, 1}), 0.5);
  const CellMasks masks(b.meta, table);
  const Brick& br = *b.bricks.find(0);
  const std::uint64_t* bits = masks.of(br);
  CHECK(masks.of(br) == bits);  // computed once
  int visible = 0;
  for (std::int64_t z = 0; z + 1 < br.size[2]; ++z)
    for (std::int64_t y = 0; y + 1 < br.size[1]; ++y)
      for (std::int64_t x = 0; x + 1 < br.size[0]; ++x) {
        // Stored voxel (x, y, z) is global voxel (x, y, z) + origin.
        const std::int64_t gx = x + br.origin[0], gy = y + br.origin[1], gz = z + br.origin[2];
        const bool touches = gx >= 1 && gx <= 2 && gy >= 1 && gy <= 2 && gz >= 1 && gz <= 2;
        const bool clear = cell_transparent(bits, x + br.size[0] * (y + br.size[1] * z));
        CHECK_MESSAGE(clear == !touches, "cell " << gx << "," << gy << "," << gz);
        visible += !clear;
      }
  CHECK(visible == 8);

  // A brick that is not the volume's is refused, not read past the table's end.
  Brick stranger = br;
  stranger.id = b.meta.grid.brick_count();
  CHECK_THROWS_AS(masks.of(stranger), std::out_of_range);
}

TEST_CASE("cell masks are kept across frames only while the transparency is the same") {
  Volume v = function_volume({6, 6, 6}, {1, 1, 1}, ScalarType::UInt8, [](auto i, auto, auto) { return 40.0 * i; });
  const BrickedVolume b = make_bricks(std::move(v), 4);
  const ClassificationTable table(step_tf({1, 0, 0}), 0.5);
  const CellMasks masks(b.meta, table);
  CHECK(masks.fits(b.meta, ClassificationTable(step_tf({0, 1, 0}), 0.25)));  // other colour and step, same zeros
  TransferFunction wider = step_tf({1, 0, 0});
  wider.opacity[1].value = 50.0;
  wider.opacity[2].value = 51.0;
  CHECK_FALSE(masks.fits(b.meta, ClassificationTable(wider, 0.5)));
  // A frame setup takes the earlier masks when they fit and makes new ones when not.
  const Camera cam = test::ortho_along_x(b.meta);
  const FrameSetup first(b.meta, step_tf({1, 0, 0}), RenderSettings{}, cam, 4, 4);
  REQUIRE(first.cells);
  const FrameSetup same(b.meta, step_tf({1, 1, 0}), RenderSettings{}, cam, 4, 4, first.cells);
  CHECK(same.cells == first.cells);
  const FrameSetup other(b.meta, wider, RenderSettings{}, cam, 4, 4, first.cells);
  CHECK(other.cells != first.cells);
  RenderSettings off;
  off.skip_empty = false;
  CHECK_FALSE(FrameSetup(b.meta, wider, off, cam, 4, 4).cells);
}

TEST_CASE("cell masks from stored values equal the test on the corners' physical values, for every type and scale") {
  // 8- and 16-bit volumes take their extremes in stored values; the rest, and
  // this reference, in physical ones. Random voxels straddle the step of the
  // transfer function at 100 (above: visible) under rising, falling and flat scales.
  std::uint64_t seed = 12345;
  auto next = [&] {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 33) / static_cast<double>(1ull << 31);
  };
  const ClassificationTable step(step_tf({1, 1, 1}), 0.5);
  // Opaque only around 150: a cell is visible where one of its extremes
  // lands on those entries, which only the right extreme of a falling scale finds.
  TransferFunction spike_tf = step_tf({1, 1, 1});
  spike_tf.opacity = {{0.0, 0.0}, {149.5, 0.0}, {150.0, 0.5}, {150.5, 0.0}, {255.0, 0.0}};
  const ClassificationTable spike(spike_tf, 0.5);
  struct Case {
    ScalarType type;
    double lo, hi, scale, offset;
  };
  const Case cases[] = {
      {ScalarType::UInt8, 0, 255, 1.0, 0.0},      {ScalarType::UInt8, 0, 255, -1.0, 255.0},
      {ScalarType::Int8, -128, 127, 2.0, 0.0},    {ScalarType::Int8, -128, 127, -0.75, 90.0},
      {ScalarType::Int16, -300, 500, 0.5, 60.0},  {ScalarType::Int16, -32768, 32767, -0.004, 100.5},
      {ScalarType::UInt16, 0, 65535, 0.003, 0.0}, {ScalarType::UInt16, 0, 400, 0.0, 100.25},
      {ScalarType::Int32, -300, 500, 0.5, 60.0},  {ScalarType::Float32, -300, 500, -0.5, 160.0},
  };
  for (const Case& c : cases)
    for (const ClassificationTable* tp : {&step, &spike}) {
      const ClassificationTable& table = *tp;
      CAPTURE(static_cast<int>(c.type));
      CAPTURE(c.scale);
      CAPTURE(tp == &spike);
      // Runs of equal values make whole transparent and opaque regions, not only mixed cells.
      double held = 0;
      Volume v = function_volume({13, 9, 11}, {1, 1, 1}, c.type, [&](auto, auto, auto) {
        if (next() < 0.7) held = std::floor(c.lo + next() * (c.hi - c.lo));
        return held;
      });
      v.value_scale = c.scale;
      v.value_offset = c.offset;
      const BrickedVolume b = make_bricks(std::move(v), 8);
      const CellMasks masks(b.meta, table);
      int clear = 0, visible = 0;
      for (BrickId id = 0; id < b.bricks.capacity(); ++id) {
        const Brick& br = *b.bricks.find(id);
        const std::uint64_t* bits = masks.of(br);
        auto physical = [&](std::int64_t i) {
          return with_scalar_type(br.type, [&](auto zero) {
            decltype(zero) s;
            std::memcpy(&s, br.data.data() + i * static_cast<std::int64_t>(sizeof s), sizeof s);
            return static_cast<float>(s) * static_cast<float>(c.scale) + static_cast<float>(c.offset);
          });
        };
        const std::int64_t sx = br.size[0], sxy = br.size[0] * br.size[1];
        for (std::int64_t z = 0; z + 1 < br.size[2]; ++z)
          for (std::int64_t y = 0; y + 1 < br.size[1]; ++y)
            for (std::int64_t x = 0; x + 1 < br.size[0]; ++x) {
              const std::int64_t i = x + sx * y + sxy * z;
              float lo = INFINITY, hi = -INFINITY;
              for (std::int64_t corner :
                   {i, i + 1, i + sx, i + sx + 1, i + sxy, i + sxy + 1, i + sxy + sx, i + sxy + sx + 1}) {
                lo = std::min(lo, physical(corner));
                hi = std::max(hi, physical(corner));
              }
              const bool expected = table.transparent(lo, hi);
              CHECK(cell_transparent(bits, i) == expected);
              (expected ? clear : visible) += 1;
            }
      }
      // Both kinds occur (a flat scale puts every voxel on one side).
      if (c.scale != 0.0) {
        CHECK(clear > 0);
        CHECK(visible > 0);
      }
    }
}
