// A slave's database: the bricks it holds per dataset, kept across frames and
// jobs, with the paper's per-frame Movable and REQUESTED marks.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "common/volume/bricks.h"

namespace vrc::slave {

struct Dataset {
  VolumeMeta meta;
  BrickSet bricks;
};

class BrickDatabase {
 public:
  // Registers a dataset's metadata; keeps the bricks already held for it.
  Dataset& open(VolumeMeta meta);
  Dataset* find(std::uint64_t hash);

  // Per frame: every brick starts Movable; a brick a ray reads is not.
  void start_frame(const Dataset& d) {
    used_.assign(d.meta.grid.brick_count(), 0);
    requested_.clear();
  }
  std::vector<std::uint8_t>& used() { return used_; }
  bool movable(BrickId id) const { return id >= used_.size() || used_[id] == 0; }

  // REQUESTED: a brick asked for once, however many processes wait for it.
  bool requested(BrickId id) const { return requested_.count(id) != 0; }
  void mark_requested(BrickId id, double now) { requested_[id] = now; }
  void clear_requested(BrickId id) { requested_.erase(id); }
  void forget_requests() { requested_.clear(); }
  const std::map<BrickId, double>& outstanding() const { return requested_; }

 private:
  std::map<std::uint64_t, Dataset> datasets_;
  std::vector<std::uint8_t> used_;
  std::map<BrickId, double> requested_;  // brick -> when it was (last) asked for
};

}  // namespace vrc::slave
