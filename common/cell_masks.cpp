#include "cell_masks.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

namespace vrc {

CellMasks::CellMasks(const VolumeMeta& meta, const ClassificationTable& table)
    : content_hash_(meta.content_hash),
      table_(table),
      scale_(static_cast<float>(meta.value_scale)),
      offset_(static_cast<float>(meta.value_offset)),
      bits_(meta.grid.brick_count()),
      ready_(meta.grid.brick_count()) {}

bool CellMasks::fits(const VolumeMeta& meta, const ClassificationTable& table) const {
  return meta.content_hash == content_hash_ && ready_.size() == meta.grid.brick_count() &&
         static_cast<float>(meta.value_scale) == scale_ && static_cast<float>(meta.value_offset) == offset_ &&
         table_.same_transparency(table);
}

const std::uint64_t* CellMasks::of(const Brick& brick) const {
  std::atomic<const std::uint64_t*>& slot = ready_.at(brick.id);
  if (const std::uint64_t* p = slot.load(std::memory_order_acquire)) return p;
  auto bits = std::make_unique<const std::vector<std::uint64_t>>(compute(brick));
  std::lock_guard lock(mu_);
  if (const std::uint64_t* p = slot.load(std::memory_order_relaxed)) return p;  // another thread was first
  const std::uint64_t* p = bits->data();
  bits_[brick.id] = std::move(bits);
  slot.store(p, std::memory_order_release);
  return p;
}

std::vector<std::uint64_t> CellMasks::compute(const Brick& b) const {
  const std::int64_t sx = b.size[0], sy = b.size[1], sz = b.size[2];
  const std::int64_t n = sx * sy * sz;
  std::vector<std::uint64_t> out(static_cast<std::size_t>(n + 63) / 64 + 1, 0);
  if (sx < 2 || sy < 2 || sz < 2) return out;  // no cell has all 8 corners stored: nothing is dropped
  std::vector<float> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
  with_scalar_type(b.type, [&](auto zero) {
    using T = decltype(zero);
    for (std::int64_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, b.data.data() + i * static_cast<std::int64_t>(sizeof v), sizeof v);
      // The ray caster's float arithmetic: converted, then scaled.
      const float p = static_cast<float>(v) * scale_ + offset_;
      // A NaN corner makes a NaN sample, which classifies as entry 0: such
      // a cell is dropped only if everything is transparent.
      const bool nan = !(p == p);
      lo[i] = nan ? -std::numeric_limits<float>::infinity() : p;
      hi[i] = nan ? std::numeric_limits<float>::infinity() : p;
    }
  });
  // Corner ranges, one axis at a time: after the pass over axis a, entry i
  // holds the range of voxels i and i + stride(a) of the previous pass.
  auto pass = [&](std::int64_t stride, std::int64_t last_x, std::int64_t last_y, std::int64_t last_z) {
    for (std::int64_t z = 0; z < last_z; ++z)
      for (std::int64_t y = 0; y < last_y; ++y) {
        const std::int64_t row = sx * (y + sy * z);
        for (std::int64_t x = 0; x < last_x; ++x) {
          const std::int64_t i = row + x;
          lo[i] = std::min(lo[i], lo[i + stride]);
          hi[i] = std::max(hi[i], hi[i + stride]);
        }
      }
  };
  pass(1, sx - 1, sy, sz);
  pass(sx, sx - 1, sy - 1, sz);
  pass(sx * sy, sx - 1, sy - 1, sz - 1);
  for (std::int64_t z = 0; z + 1 < sz; ++z)
    for (std::int64_t y = 0; y + 1 < sy; ++y)
      for (std::int64_t x = 0; x + 1 < sx; ++x) {
        const std::int64_t i = x + sx * (y + sy * z);
        if (table_.transparent(lo[i], hi[i])) out[i >> 6] |= std::uint64_t{1} << (i & 63);
      }
  return out;
}

}  // namespace vrc
