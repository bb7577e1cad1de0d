// Which cells of each brick the transfer function makes transparent.
//
// Most samples a ray takes inside a visible block are transparent (84% for
// the sample CT with ct-bone: air and soft tissue around the bone of the
// same 8^3 block). A cell whose 8 corner values all classify to opacity 0
// yields a transparent sample wherever the ray crosses it (trilinear values
// lie between the corners'), so one bit per cell lets the ray loop drop such
// a sample before it interpolates and classifies it. The bits are a pure
// function of the brick's voxels and the table's transparency, so whichever
// node holds a brick computes the same bits: the image is unchanged, and the
// ray's cost too (a dropped sample still counts as taken).
//
// A brick's bits are computed the first time a ray asks for them; the set is
// shared by the frames of a job, whose transparency does not change.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "common/render/classification.h"
#include "common/volume/bricks.h"

namespace vrc {

class CellMasks {
 public:
  CellMasks(const VolumeMeta& meta, const ClassificationTable& table);

  // True if these masks hold for frames of `meta` classified by `table`.
  bool fits(const VolumeMeta& meta, const ClassificationTable& table) const;

  // The brick's bits, indexed by the offset of a cell's corner (0, 0, 0) in
  // the brick's voxels (x fastest); set means transparent. Safe to call from
  // several threads. Inline for the ray loop, which asks at every change of
  // brick: only the first ask computes (and throws std::out_of_range for a
  // brick that is not the volume's).
  const std::uint64_t* of(const Brick& brick) const {
    if (brick.id < ready_.size())
      if (const std::uint64_t* p = ready_[brick.id].load(std::memory_order_acquire)) return p;
    return first_of(brick);
  }

 private:
  const std::uint64_t* first_of(const Brick& brick) const;
  std::vector<std::uint64_t> compute(const Brick& brick) const;
  template <class T>
  void mark_by_stored_values(const Brick& b, std::uint64_t* out) const;
  template <class T>
  void mark_by_physical_values(const Brick& b, std::uint64_t* out) const;

  std::uint64_t content_hash_;
  ClassificationTable table_;
  float scale_, offset_;  // stored -> physical, as the ray caster computes it
  // 8- and 16-bit volumes: per stored value v (from value_base_), the table
  // entries its physical value can read, first_[v] to last_[v].
  std::int32_t value_base_ = 0;
  std::vector<std::uint16_t> first_, last_;
  mutable std::mutex mu_;
  mutable std::vector<std::unique_ptr<const std::vector<std::uint64_t>>> bits_;  // owned, by BrickId
  mutable std::vector<std::atomic<const std::uint64_t*>> ready_;                 // published, by BrickId
};

inline bool cell_transparent(const std::uint64_t* bits, std::int64_t offset) {
  return (bits[offset >> 6] >> (offset & 63)) & 1u;
}

}  // namespace vrc
