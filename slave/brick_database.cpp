#include "brick_database.h"

namespace vrc::slave {

Dataset& BrickDatabase::open(VolumeMeta meta) {
  auto it = datasets_.find(meta.content_hash);
  if (it == datasets_.end()) {
    const std::uint32_t n = meta.grid.brick_count();
    it = datasets_.emplace(meta.content_hash, Dataset{std::move(meta), BrickSet(n)}).first;
  }
  return it->second;
}

Dataset* BrickDatabase::find(std::uint64_t hash) {
  auto it = datasets_.find(hash);
  return it == datasets_.end() ? nullptr : &it->second;
}

}  // namespace vrc::slave
