#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <tuple>

#include "common/image/image_read.h"
#include "common/image/image_write.h"
#include "common/render/ray_frame_consts.h"
#include "common/volume/bricks.h"
#include "common/volume/synthetic_volumes.h"
#include "common/volume/volume_io.h"
#include "tests/support/data_files.h"
#include "tests/support/integration_files.h"

using namespace vrc;

TEST_CASE("a loaded volume costs about 1.3x its raw bytes: the real CT in 32^3 bricks") {
  const std::string path = test::data_file("cranium/cranium.nhdr");
  Volume v = load_volume(path);
  const std::size_t raw = v.byte_size();
  const BrickedVolume b = make_bricks(std::move(v), 32);
  CHECK(v.voxels.empty());  // the raw buffer is freed once bricked
  const double ratio = static_cast<double>(b.bricks.held_bytes()) / static_cast<double>(raw);
  MESSAGE("bricks / raw bytes = " << ratio);
  CHECK(ratio <= 1.32);
  const std::size_t meta =
      (b.meta.block_ranges.size() + b.meta.block_border_ranges.size() + b.meta.ranges.size()) * sizeof(BrickRange);
  CHECK(meta < raw / 50);
}

TEST_CASE("the master's brick source holds the volume once and cuts each brick as make_bricks does") {
  const std::string path = test::data_file("cranium/cranium.nhdr");
  const Volume v = load_volume(path);
  const BrickedVolume cut = make_bricks(Volume(v), 32);
  const BrickedVolume source = brick_source(Volume(v), 32);
  CHECK(source.bricks.held() == 0);
  CHECK(source.voxels.byte_size() == v.byte_size());
  CHECK(source.meta.content_hash == cut.meta.content_hash);
  CHECK(source.meta.block_ranges.size() == cut.meta.block_ranges.size());
  CHECK(std::memcmp(source.meta.block_ranges.data(), cut.meta.block_ranges.data(),
                    cut.meta.block_ranges.size() * sizeof(BrickRange)) == 0);
  CHECK(source.intensity.p99 == cut.intensity.p99);
  for (BrickId id = 0; id < cut.meta.grid.brick_count(); ++id) {
    const auto a = cut.brick(id), b = source.brick(id);
    CAPTURE(id);
    REQUIRE(a->data.size() == b->data.size());
    CHECK(a->origin == b->origin);
    CHECK(a->size == b->size);
    CHECK(a->size == cut.meta.grid.stored_size(id));
    CHECK(std::memcmp(a->data.data(), b->data.data(), a->data.size()) == 0);
  }
}

TEST_CASE("bricks carry ghost voxels clamped at the volume's edge, and ranges cover their blocks") {
  Volume v = function_volume({10, 7, 5}, {1, 1, 1}, ScalarType::Int16,
                             [](auto i, auto j, auto k) { return i + 10 * j + 100 * k; });
  const Volume copy = v;
  const BrickedVolume b = make_bricks(std::move(v), 4);
  const BrickGrid& g = b.meta.grid;
  CHECK(g.brick_count() == 3u * 2u * 1u);  // 9, 6 and 4 cells
  for (BrickId id = 0; id < g.brick_count(); ++id) {
    const Brick& br = *b.bricks.find(id);
    for (std::int64_t z = 0; z < br.size[2]; ++z)
      for (std::int64_t y = 0; y < br.size[1]; ++y)
        for (std::int64_t x = 0; x < br.size[0]; ++x) {
          const auto gx = std::clamp<std::int64_t>(br.origin[0] + x, 0, 9);
          const auto gy = std::clamp<std::int64_t>(br.origin[1] + y, 0, 6);
          const auto gz = std::clamp<std::int64_t>(br.origin[2] + z, 0, 4);
          std::int16_t val;
          std::memcpy(&val, br.data.data() + 2 * (x + br.size[0] * (y + br.size[1] * z)), 2);
          REQUIRE(val == copy.value_at(gx, gy, gz));
        }
  }
  CHECK(b.meta.ranges[0].min == 0);
  for (const auto& r : b.meta.block_ranges) CHECK(r.min <= r.max);
  // Block 0 has cells 0..3 (voxels 0..4); its border range reaches two voxels further, to 6, 6 and (clamped) 4.
  CHECK(b.meta.block_ranges[0].max == 4 + 40 + 400);
  CHECK(b.meta.block_border_ranges[0].min == 0);
  CHECK(b.meta.block_border_ranges[0].max == 6 + 60 + 400);
  for (std::uint32_t i = 0; i < g.block_count(); ++i) {
    CHECK(b.meta.block_border_ranges[i].min <= b.meta.block_ranges[i].min);
    CHECK(b.meta.block_border_ranges[i].max >= b.meta.block_ranges[i].max);
  }
}

TEST_CASE("the ray loop's block-to-brick table: each block's first and last cells lie in its brick") {
  for (const auto& [dims, brick] : {std::pair{std::array<std::int64_t, 3>{256, 256, 108}, 32},
                                    {std::array<std::int64_t, 3>{19, 11, 7}, 4},
                                    {std::array<std::int64_t, 3>{30, 17, 9}, 7},
                                    {std::array<std::int64_t, 3>{40, 25, 13}, 12},
                                    {std::array<std::int64_t, 3>{1, 9, 2}, 3}}) {
    BrickGrid g;
    g.dims = dims;
    g.brick_size = brick;
    const GridConsts k(g);
    REQUIRE(k.block_brick.size() == g.block_count());
    const int S = g.block_size();
    for (std::uint32_t b = 0; b < g.block_count(); ++b) {
      const auto c = g.block_coords(b);
      for (const std::int64_t off : {std::int64_t{0}, std::int64_t{S - 1}}) {
        int bc[3];
        for (int a = 0; a < 3; ++a) bc[a] = static_cast<int>(std::min(c[a] * S + off, g.cells(a) - 1) / brick);
        CHECK(k.block_brick[b] == g.id(bc[0], bc[1], bc[2]));
      }
    }
  }
}

// The ranges, by their definition: every voxel the block's cells interpolate
// (and kBorderVoxels more on each side), read one at a time as the ray caster
// converts it: stored -> float -> physical.
TEST_CASE("block ranges are the physical extremes of their voxels, for every type and a negative scale") {
  for (const auto& [type, scale, offset] : {std::tuple{ScalarType::Int16, 1.0, 0.0},
                                            {ScalarType::UInt8, -2.5, 7.0},
                                            {ScalarType::Float64, -1.0, -0.5},
                                            {ScalarType::Int32, 3.0, 1.0}}) {
    Volume v = function_volume({19, 11, 7}, {1.0, 1.0, 1.0}, type, [](auto i, auto j, auto k) {
      return static_cast<double>((i * 37 + j * 11 + k * 53) % 101);
    });
    v.value_scale = scale;
    v.value_offset = offset;
    const Volume copy = v;
    const BrickedVolume b = make_bricks(std::move(v), 4);
    const BrickGrid& g = b.meta.grid;
    const int S = g.block_size();
    auto physical = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      return with_scalar_type(type, [&](auto zero) {
        decltype(zero) s;
        std::memcpy(&s, copy.voxels.data() + (x + 19 * (y + 11 * z)) * sizeof s, sizeof s);
        return b.meta.physical(static_cast<float>(s));
      });
    };
    CAPTURE(scale);
    for (std::uint32_t blk = 0; blk < g.block_count(); ++blk) {
      const auto bc = g.block_coords(blk);
      for (int border : {0, kBorderVoxels}) {
        float lo = INFINITY, hi = -INFINITY;
        std::int64_t from[3], to[3];
        for (int a = 0; a < 3; ++a) {
          from[a] = std::max<std::int64_t>(std::int64_t{bc[a]} * S - border, 0);
          to[a] = std::min<std::int64_t>(std::min<std::int64_t>(std::int64_t{bc[a]} * S + S, g.cells(a)) + border,
                                         copy.dims[a] - 1);
        }
        for (auto z = from[2]; z <= to[2]; ++z)
          for (auto y = from[1]; y <= to[1]; ++y)
            for (auto x = from[0]; x <= to[0]; ++x) {
              lo = std::min(lo, physical(x, y, z));
              hi = std::max(hi, physical(x, y, z));
            }
        const BrickRange& r = border ? b.meta.block_border_ranges[blk] : b.meta.block_ranges[blk];
        CHECK(r.min == lo);
        CHECK(r.max == hi);
      }
    }
  }
}

TEST_CASE("images: PNG rounds to 8 bits, EXR keeps floats, weights darken with cost") {
  Image img;
  img.width = 2;
  img.height = 1;
  img.pixels = {{0.0f, 0.5f, 1.0f, 1.0f}, {2.0f, -1.0f, 0.25f, 0.5f}};
  const test::ScratchDir dir("images");  // its own folder: test runs may overlap
  const std::string png = dir.file("vrc_test.png"), exr = dir.file("vrc_test.exr");
  write_color_image(png, img);
  write_color_image(exr, img);
  int w, h;
  const auto rgb = read_rgb8(png, &w, &h);
  CHECK(w == 2);
  CHECK(rgb == std::vector<std::uint8_t>{0, 128, 255, 255, 0, 64});
  // Read back by OpenImageIO's own conversion to 8 bits: the module wrote the floats.
  CHECK(read_rgb8(exr, &w, &h) == rgb);
  write_weight_image(png, 2, 1, std::vector<std::uint32_t>{10, 40});
  const auto grey = read_rgb8(png, &w, &h);
  CHECK(grey[0] > grey[3]);  // costlier is darker
  CHECK(grey[3] == 0);
  // Many pixels of few distinct costs (the table the writer builds then)
  // give each the level of its own division.
  std::vector<std::uint32_t> many(32 * 8);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = static_cast<std::uint32_t>(i * 7 % 101);
  write_weight_image(png, 32, 8, many);
  const auto levels = read_rgb8(png, &w, &h);
  INFO("read back ", levels.size(), " bytes");
  for (std::size_t i = 0; i < many.size(); ++i) {
    CAPTURE(i);
    CHECK(levels[3 * i] == 255 - (std::uint64_t{many[i]} * 255 + 50) / 100);
  }
}
