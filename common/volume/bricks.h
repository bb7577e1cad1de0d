// The unit of the database, of requests and of the Movable flag: a brick of
// B x B x B interpolation cells plus the ghost voxels its samples need.
//
// A sample at index-space position p uses cell c = floor(p) (clamped into the
// volume): trilinear interpolation reads voxels c..c+1 and the interpolated
// central-difference gradient reads c-1..c+2. So a brick owning cells
// [b*B, b*B + n) stores voxels [b*B - 1, b*B + n + 1], n + 3 per axis, clamped
// to the volume's edge. Every sample reads exactly one brick, whichever node
// holds it, so a pixel comes out the same on every node.
//
// Bricks are cut again into blocks of S^3 cells (S the largest divisor of B
// up to 8) whose value ranges every node knows: rays skip blocks the transfer
// function makes transparent, and a brick none of whose visited blocks is
// visible is never fetched.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/volume/intensity_stats.h"
#include "common/volume/volume.h"

namespace vrc {

using BrickId = std::uint32_t;

struct BrickGrid {
  std::array<std::int64_t, 3> dims{1, 1, 1};  // voxels
  int brick_size = 32;                        // B, cells per brick edge

  // Cells per axis: a volume of N voxels has N - 1 cells, a single voxel one.
  std::int64_t cells(int axis) const { return dims[axis] > 1 ? dims[axis] - 1 : 1; }
  int bricks(int axis) const { return static_cast<int>((cells(axis) + brick_size - 1) / brick_size); }
  std::uint32_t brick_count() const { return static_cast<std::uint32_t>(bricks(0)) * bricks(1) * bricks(2); }
  BrickId id(int bx, int by, int bz) const { return static_cast<BrickId>(bx + bricks(0) * (by + bricks(1) * bz)); }
  std::array<int, 3> coords(BrickId id) const {
    const int nx = bricks(0), ny = bricks(1);
    return {static_cast<int>(id % nx), static_cast<int>((id / nx) % ny), static_cast<int>(id / (nx * ny))};
  }
  std::int64_t cell_begin(int /*axis*/, int b) const { return std::int64_t{b} * brick_size; }
  std::int64_t cell_end(int axis, int b) const {
    return std::min<std::int64_t>(cell_begin(axis, b) + brick_size, cells(axis));
  }

  // The voxels a brick stores per axis: its cells' and the ghosts (cut_brick()).
  std::array<std::int64_t, 3> stored_size(BrickId id) const {
    const auto bc = coords(id);
    std::array<std::int64_t, 3> n{};
    for (int a = 0; a < 3; ++a) n[a] = cell_end(a, bc[a]) - cell_begin(a, bc[a]) + 3;
    return n;
  }

  int block_size() const {
    for (int s = std::min(brick_size, 8); s > 1; --s)
      if (brick_size % s == 0) return s;
    return 1;
  }
  int blocks(int axis) const {
    const int s = block_size();
    return static_cast<int>((cells(axis) + s - 1) / s);
  }
  std::uint32_t block_count() const { return static_cast<std::uint32_t>(blocks(0)) * blocks(1) * blocks(2); }
  std::uint32_t block_id(int x, int y, int z) const {
    return static_cast<std::uint32_t>(x + blocks(0) * (y + blocks(1) * z));
  }
  std::array<int, 3> block_coords(std::uint32_t id) const {
    const int nx = blocks(0), ny = blocks(1);
    return {static_cast<int>(id % nx), static_cast<int>((id / nx) % ny), static_cast<int>(id / (nx * ny))};
  }
  BrickId brick_of_block(std::uint32_t block) const {
    const auto c = block_coords(block);
    const int r = brick_size / block_size();
    return id(c[0] / r, c[1] / r, c[2] / r);
  }
};

// Physical value range over the voxels a block's (or brick's) cells
// interpolate between: every value sampled inside lies within it.
struct BrickRange {
  float min = 0.0f;
  float max = 0.0f;
};
inline constexpr int kBorderVoxels = 2;  // of VolumeMeta::block_border_ranges

struct Brick {
  BrickId id = 0;
  ScalarType type = ScalarType::UInt8;
  std::array<std::int64_t, 3> origin{};  // global voxel index of stored voxel (0,0,0)
  std::array<std::int64_t, 3> size{};    // stored voxels per axis
  std::vector<std::byte> data;           // x fastest, host byte order

  std::size_t byte_size() const { return data.size(); }
};

// What every node knows about a volume, whether or not it holds its bricks.
struct VolumeMeta {
  BrickGrid grid;
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  glm::dvec3 origin{0.0, 0.0, 0.0};
  ScalarType type = ScalarType::UInt8;
  double value_scale = 1.0;
  double value_offset = 0.0;
  std::vector<BrickRange> block_ranges;  // indexed by block id
  // Per block, over its voxels and kBorderVoxels more on every side: every
  // value sampled within that many cells of the block lies in it
  // (pre-integration's skipping: a step shorter than two voxels reaches no further).
  std::vector<BrickRange> block_border_ranges;
  std::vector<BrickRange> ranges;  // indexed by BrickId: the union of its blocks' ranges
  std::uint64_t content_hash = 0;  // of geometry, voxels and brick size: identifies the dataset across jobs

  const std::array<std::int64_t, 3>& dims() const { return grid.dims; }
  // Physical value as the ray caster computes it, in float, so brick ranges
  // and samples round the same way.
  float physical(float stored) const {
    return stored * static_cast<float>(value_scale) + static_cast<float>(value_offset);
  }
  std::size_t voxel_bytes() const {
    return static_cast<std::size_t>(dims()[0] * dims()[1] * dims()[2]) * scalar_size(type);
  }
  // The voxel bytes brick `id` stores, ghosts included (brick 0 is a largest one).
  std::size_t brick_bytes(BrickId id) const {
    const auto n = grid.stored_size(id);
    return static_cast<std::size_t>(n[0] * n[1] * n[2]) * scalar_size(type);
  }
};

// The bricks one node holds, looked up by id in constant time.
class BrickSet {
 public:
  explicit BrickSet(std::uint32_t count = 0) : slots_(count) {}
  const Brick* find(BrickId id) const { return id < slots_.size() ? slots_[id].get() : nullptr; }
  std::shared_ptr<const Brick> get(BrickId id) const { return id < slots_.size() ? slots_[id] : nullptr; }
  void put(std::shared_ptr<const Brick> b) { slots_.at(b->id) = std::move(b); }
  void erase(BrickId id) { slots_.at(id).reset(); }
  std::uint32_t capacity() const { return static_cast<std::uint32_t>(slots_.size()); }
  std::uint32_t held() const;
  std::size_t held_bytes() const;

 private:
  std::vector<std::shared_ptr<const Brick>> slots_;
};

struct BrickedVolume {
  VolumeMeta meta;
  // Every brick, cut (make_bricks); or none, and `voxels` holds the volume
  // they are cut from when asked for (brick_source).
  BrickSet bricks;
  Volume voxels;
  IntensityStats intensity;  // of the voxels it was cut from: for auto_transfer_function()

  // Brick `id` (< meta.grid.brick_count()): the one held, or one cut now.
  std::shared_ptr<const Brick> brick(BrickId id) const;
};

// Cuts a volume into bricks and frees its voxel buffer, so a loaded volume
// costs its bricks alone (about 1.3x the raw bytes at B = 32): for a node
// that renders from them. The buffer's pages go back a layer of bricks at a
// time, so the peak is about the bricks too.
BrickedVolume make_bricks(Volume&& volume, int brick_size);
// The same metadata, but no brick is cut until brick() asks: for the master,
// which sends bricks and renders none, so that it holds the volume once
// (with ghosts, every brick at once would be a second, larger copy).
BrickedVolume brick_source(Volume&& volume, int brick_size);

}  // namespace vrc
