#include "common/render/cell_masks.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>

namespace vrc {

CellMasks::CellMasks(const VolumeMeta& meta, const ClassificationTable& table)
    : content_hash_(meta.content_hash),
      table_(table),
      scale_(static_cast<float>(meta.value_scale)),
      offset_(static_cast<float>(meta.value_offset)),
      bits_(meta.grid.brick_count()),
      ready_(meta.grid.brick_count()) {
  with_scalar_type(meta.type, [&](auto zero) {
    using T = decltype(zero);
    if constexpr (std::is_integral_v<T> && sizeof(T) <= 2) {
      value_base_ = std::numeric_limits<T>::lowest();
      const std::size_t n = std::size_t{1} << (8 * sizeof(T));
      first_.resize(n);
      last_.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const float p = static_cast<float>(value_base_ + static_cast<std::int32_t>(i)) * scale_ + offset_;
        first_[i] = static_cast<std::uint16_t>(table_.first_entry(p));
        last_[i] = static_cast<std::uint16_t>(table_.last_entry(p));
      }
    }
  });
}

bool CellMasks::fits(const VolumeMeta& meta, const ClassificationTable& table) const {
  return meta.content_hash == content_hash_ && ready_.size() == meta.grid.brick_count() &&
         static_cast<float>(meta.value_scale) == scale_ && static_cast<float>(meta.value_offset) == offset_ &&
         table_.same_transparency(table);
}

const std::uint64_t* CellMasks::first_of(const Brick& brick) const {
  std::atomic<const std::uint64_t*>& slot = ready_.at(brick.id);
  auto bits = std::make_unique<const std::vector<std::uint64_t>>(compute(brick));
  std::lock_guard lock(mu_);
  if (const std::uint64_t* p = slot.load(std::memory_order_relaxed)) return p;  // another thread was first
  const std::uint64_t* p = bits->data();
  bits_[brick.id] = std::move(bits);
  slot.store(p, std::memory_order_release);
  return p;
}

namespace {
// Corner extremes, one axis at a time: after the pass over axis a, entry i
// holds the extremes of entries i and i + stride(a) of the previous pass, so
// after all three those of the cell with corner (0, 0, 0) at i.
template <class V>
void corner_extremes(std::vector<V>& lo, std::vector<V>& hi, std::int64_t sx, std::int64_t sy, std::int64_t sz) {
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
}

// Calls mark(i) for the index i of every cell's corner (0, 0, 0).
template <class F>
void for_each_cell(std::int64_t sx, std::int64_t sy, std::int64_t sz, F mark) {
  for (std::int64_t z = 0; z + 1 < sz; ++z)
    for (std::int64_t y = 0; y + 1 < sy; ++y)
      for (std::int64_t x = 0; x + 1 < sx; ++x) mark(x + sx * (y + sy * z));
}

template <class T>
std::vector<T> stored_values(const Brick& b) {
  std::vector<T> v(b.data.size() / sizeof(T));
  std::memcpy(v.data(), b.data.data(), v.size() * sizeof(T));
  return v;
}
}  // namespace

// Small integers: the extremes of the stored values, then the table entries
// of their physical values. Stored -> physical (converted, then scaled, in
// float) is monotonic, rising or, for a negative scale, falling, so the
// least physical value of a cell's corners is that of its least stored one
// (its greatest, falling), bit for bit: the same test as on physical values.
// A first 512x512 frame of the sample CT: 358 M -> 256 M instructions for its
// masks (callgrind), 137 M with -O3; a slave pays it again for every brick
// it is handed.
template <class T>
void CellMasks::mark_by_stored_values(const Brick& b, std::uint64_t* out) const {
  std::vector<T> lo = stored_values<T>(b), hi = lo;
  corner_extremes(lo, hi, b.size[0], b.size[1], b.size[2]);
  const bool falling = scale_ < 0.0f;
  for_each_cell(b.size[0], b.size[1], b.size[2], [&](std::int64_t i) {
    const auto least = static_cast<std::size_t>(std::int32_t{lo[i]} - value_base_);
    const auto most = static_cast<std::size_t>(std::int32_t{hi[i]} - value_base_);
    const int first = first_[falling ? most : least], last = last_[falling ? least : most];
    if (!table_.opaque_between(first, last)) out[i >> 6] |= std::uint64_t{1} << (i & 63);
  });
}

template <class T>
void CellMasks::mark_by_physical_values(const Brick& b, std::uint64_t* out) const {
  const std::vector<T> v = stored_values<T>(b);
  std::vector<float> lo(v.size()), hi(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    // The ray caster's float arithmetic: converted, then scaled.
    const float p = static_cast<float>(v[i]) * scale_ + offset_;
    // A NaN corner makes a NaN sample, which classifies as entry 0: such
    // a cell is dropped only if everything is transparent.
    const bool nan = !(p == p);
    lo[i] = nan ? -std::numeric_limits<float>::infinity() : p;
    hi[i] = nan ? std::numeric_limits<float>::infinity() : p;
  }
  corner_extremes(lo, hi, b.size[0], b.size[1], b.size[2]);
  for_each_cell(b.size[0], b.size[1], b.size[2], [&](std::int64_t i) {
    if (table_.transparent(lo[i], hi[i])) out[i >> 6] |= std::uint64_t{1} << (i & 63);
  });
}

std::vector<std::uint64_t> CellMasks::compute(const Brick& b) const {
  const std::int64_t n = b.size[0] * b.size[1] * b.size[2];
  std::vector<std::uint64_t> out(static_cast<std::size_t>(n + 63) / 64 + 1, 0);
  if (b.size[0] < 2 || b.size[1] < 2 || b.size[2] < 2)
    return out;  // no cell has all 8 corners stored: nothing is dropped
  with_scalar_type(b.type, [&](auto zero) {
    using T = decltype(zero);
    if constexpr (std::is_integral_v<T> && sizeof(T) <= 2) {
      if (!first_.empty()) return mark_by_stored_values<T>(b, out.data());
    }
    mark_by_physical_values<T>(b, out.data());
  });
  return out;
}

}  // namespace vrc
