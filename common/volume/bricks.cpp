#include "common/volume/bricks.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "common/system/process_memory.h"

namespace vrc {

std::uint32_t BrickSet::held() const {
  return static_cast<std::uint32_t>(
      std::count_if(slots_.begin(), slots_.end(), [](const auto& b) { return b != nullptr; }));
}

std::size_t BrickSet::held_bytes() const {
  std::size_t n = 0;
  for (const auto& b : slots_)
    if (b) n += b->byte_size();
  return n;
}

namespace {

// FNV-1a, 64 bit: cheap, stable across machines and releases.
struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  template <class T>
  void add_value(const T& v) {
    add(&v, sizeof v);
  }
};

Brick cut_brick(const Volume& v, const BrickGrid& g, BrickId id) {
  const auto bc = g.coords(id);
  Brick b;
  b.id = id;
  b.type = v.type;
  b.size = g.stored_size(id);
  for (int a = 0; a < 3; ++a) b.origin[a] = g.cell_begin(a, bc[a]) - 1;
  const std::size_t es = scalar_size(v.type);
  b.data.resize(static_cast<std::size_t>(b.size[0] * b.size[1] * b.size[2]) * es);
  std::byte* out = b.data.data();
  auto clamp = [&](std::int64_t i, int a) { return std::clamp<std::int64_t>(i, 0, v.dims[a] - 1); };
  // Each row: the voxels inside the volume in one copy, the clamped ghosts
  // at its ends one by one.
  const std::int64_t x_in = std::max<std::int64_t>(0, -b.origin[0]);
  const std::int64_t x_end = std::min<std::int64_t>(b.size[0], v.dims[0] - b.origin[0]);
  for (std::int64_t z = 0; z < b.size[2]; ++z)
    for (std::int64_t y = 0; y < b.size[1]; ++y) {
      const std::int64_t gz = clamp(b.origin[2] + z, 2), gy = clamp(b.origin[1] + y, 1);
      const std::byte* row = v.voxels.data() + static_cast<std::size_t>(v.dims[0] * (gy + v.dims[1] * gz)) * es;
      auto voxel = [&](std::int64_t x) { return row + static_cast<std::size_t>(clamp(b.origin[0] + x, 0)) * es; };
      for (std::int64_t x = 0; x < x_in; ++x, out += es) std::memcpy(out, voxel(x), es);
      if (x_end > x_in) {
        const auto n = static_cast<std::size_t>(x_end - x_in) * es;
        std::memcpy(out, voxel(x_in), n);
        out += n;
      }
      for (std::int64_t x = std::max(x_in, x_end); x < b.size[0]; ++x, out += es) std::memcpy(out, voxel(x), es);
    }
  return b;
}

// The stored extremes of each block's box of voxels, [b S - border, b S + S +
// border] on every axis, clamped to the volume, by block id. One axis at a
// time (min and max give the same result in any order): per row the x
// spans, per slice the y spans of those, then the z spans. Each voxel is read
// about (S + 1 + 2 border) / S times instead of once for every box that holds
// it, each box from scratch: with the border boxes, that was six readings a
// voxel, 350 M of the 810 M instructions of loading the sample CT.
template <class T>
std::vector<std::pair<T, T>> block_extremes(const T* v, const std::int64_t dims[3], const BrickGrid& g, int border) {
  const int S = g.block_size();
  const int nb[3] = {g.blocks(0), g.blocks(1), g.blocks(2)};
  std::vector<std::int64_t> from[3], to[3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < nb[a]; ++b) {
      const std::int64_t lo = std::int64_t{b} * S;
      from[a].push_back(std::max<std::int64_t>(lo - border, 0));
      to[a].push_back(std::min<std::int64_t>(std::min<std::int64_t>(lo + S, g.cells(a)) + border, dims[a] - 1));
    }
  using Range = std::pair<T, T>;
  const Range none{std::numeric_limits<T>::max(), std::numeric_limits<T>::lowest()};
  auto widen = [](Range& r, const Range& by) {
    r.first = std::min(r.first, by.first);
    r.second = std::max(r.second, by.second);
  };
  // Per z: the extremes of each (block x, block y) column of the slice.
  std::vector<Range> xy(static_cast<std::size_t>(nb[0]) * nb[1] * dims[2], none);
  std::vector<Range> x_of_row(static_cast<std::size_t>(nb[0]) * dims[1]);
  for (std::int64_t z = 0; z < dims[2]; ++z) {
    for (std::int64_t y = 0; y < dims[1]; ++y) {
      const T* row = v + static_cast<std::size_t>(dims[0] * (y + dims[1] * z));
      for (int bx = 0; bx < nb[0]; ++bx) {
        T mn = none.first, mx = none.second;
        for (std::int64_t x = from[0][bx]; x <= to[0][bx]; ++x) {
          mn = std::min(mn, row[x]);
          mx = std::max(mx, row[x]);
        }
        x_of_row[static_cast<std::size_t>(bx + nb[0] * y)] = {mn, mx};
      }
    }
    for (int by = 0; by < nb[1]; ++by)
      for (int bx = 0; bx < nb[0]; ++bx) {
        Range& r = xy[static_cast<std::size_t>(bx + nb[0] * (by + std::int64_t{nb[1]} * z))];
        for (std::int64_t y = from[1][by]; y <= to[1][by]; ++y)
          widen(r, x_of_row[static_cast<std::size_t>(bx + nb[0] * y)]);
      }
  }
  std::vector<Range> out(g.block_count(), none);
  for (int bz = 0; bz < nb[2]; ++bz)
    for (int by = 0; by < nb[1]; ++by)
      for (int bx = 0; bx < nb[0]; ++bx) {
        Range& r = out[g.block_id(bx, by, bz)];
        for (std::int64_t z = from[2][bz]; z <= to[2][bz]; ++z)
          widen(r, xy[static_cast<std::size_t>(bx + nb[0] * (by + std::int64_t{nb[1]} * z))]);
      }
  return out;
}

}  // namespace

std::shared_ptr<const Brick> BrickedVolume::brick(BrickId id) const {
  if (auto held = bricks.get(id)) return held;
  return std::make_shared<const Brick>(cut_brick(voxels, meta.grid, id));
}

namespace {

BrickedVolume describe_bricks(Volume&& volume, int brick_size, bool cut) {
  if (brick_size < 1) throw VolumeError("brick size must be at least 1");
  BrickedVolume out;
  VolumeMeta& m = out.meta;
  m.grid.dims = volume.dims;
  m.grid.brick_size = brick_size;
  m.spacing = volume.spacing;
  m.origin = volume.origin;
  m.type = volume.type;
  m.value_scale = volume.value_scale;
  m.value_offset = volume.value_offset;

  Fnv1a hash;
  for (auto d : volume.dims) hash.add_value(d);
  hash.add_value(volume.spacing);
  hash.add_value(volume.origin);
  hash.add_value(volume.type);
  hash.add_value(volume.value_scale);
  hash.add_value(volume.value_offset);
  hash.add_value(brick_size);  // the bricking is part of what nodes share
  // The voxels in eight interleaved FNV-1a lanes (byte i to lane i mod 8),
  // then the lanes into the header's hash: one multiply chain per byte was
  // a sixth of loading the sample CT (33 ms of its 14 MB).
  Fnv1a lanes[8];
  const auto* bytes = reinterpret_cast<const unsigned char*>(volume.voxels.data());
  const std::size_t n = volume.voxels.size(), whole = n / 8 * 8;
  for (std::size_t i = 0; i < whole; i += 8)
    for (int k = 0; k < 8; ++k) lanes[k].add(bytes + i + k, 1);
  for (std::size_t i = whole; i < n; ++i) lanes[i - whole].add(bytes + i, 1);
  for (const Fnv1a& lane : lanes) hash.add_value(lane.h);
  m.content_hash = hash.h;
  out.intensity = intensity_stats(volume);

  const std::uint32_t count = m.grid.brick_count();
  // Block ranges over voxels [first cell, last cell + 1] of each block, and
  // over kBorderVoxels more on every side (clamped to the volume). The
  // stored extremes, then their physical values: stored -> float ->
  // physical rounds monotonically (decreasing for a negative scale), so this
  // is the range of the voxels' physical values (loaders refuse NaN).
  const BrickGrid& g = m.grid;
  with_scalar_type(volume.type, [&](auto zero) {
    using T = decltype(zero);
    const auto* v = reinterpret_cast<const T*>(volume.voxels.data());
    auto physical = [&](const std::vector<std::pair<T, T>>& stored) {
      std::vector<BrickRange> r(stored.size());
      for (std::size_t i = 0; i < stored.size(); ++i) {
        const float a = m.physical(static_cast<float>(stored[i].first));
        const float b = m.physical(static_cast<float>(stored[i].second));
        r[i] = {std::min(a, b), std::max(a, b)};
      }
      return r;
    };
    m.block_ranges = physical(block_extremes(v, volume.dims.data(), g, 0));
    m.block_border_ranges = physical(block_extremes(v, volume.dims.data(), g, kBorderVoxels));
  });
  m.ranges.assign(count, {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()});
  for (std::uint32_t blk = 0; blk < g.block_count(); ++blk) {
    const BrickRange& r = m.block_ranges[blk];
    BrickRange& br = m.ranges[g.brick_of_block(blk)];
    br.min = std::min(br.min, r.min);
    br.max = std::max(br.max, r.max);
  }
  out.bricks = BrickSet(count);
  if (!cut) {
    out.voxels = std::move(volume);
    return out;
  }
  // Last, the bricks, a layer of them (in z) at a time: once a layer is cut,
  // the slices below the next layer's first (its ghosts') are read no more,
  // and their pages go back to the system, so a dataset of gigabytes costs
  // its bricks and one layer's slices at the peak, not its bricks beside it.
  const std::size_t slice_bytes = static_cast<std::size_t>(g.dims[0] * g.dims[1]) * scalar_size(volume.type);
  const int per_layer = g.bricks(0) * g.bricks(1);
  for (int bz = 0; bz < g.bricks(2); ++bz) {
    for (int i = 0; i < per_layer; ++i) {
      const BrickId id = static_cast<BrickId>(bz * per_layer + i);
      out.bricks.put(std::make_shared<Brick>(cut_brick(volume, g, id)));
    }
    const std::int64_t next_first_slice = g.cell_begin(2, bz + 1) - 1;  // the next layer's lowest ghost
    if (bz + 1 < g.bricks(2) && next_first_slice > 0)
      discard_pages(volume.voxels.data(), slice_bytes * static_cast<std::size_t>(next_first_slice));
  }
  volume.voxels = {};  // the bricks now hold every voxel
  return out;
}

}  // namespace

BrickedVolume make_bricks(Volume&& volume, int brick_size) {
  return describe_bricks(std::move(volume), brick_size, true);
}

BrickedVolume brick_source(Volume&& volume, int brick_size) {
  return describe_bricks(std::move(volume), brick_size, false);
}

}  // namespace vrc
