#include "brick_holdings.h"

#include <algorithm>

namespace vrc::master {

void BrickHoldings::add(std::uint64_t dataset, proto::SlaveId slave, BrickId brick) {
  Dataset& d = datasets_[dataset];
  d.by_slave[slave].insert(brick);
  d.by_brick[brick].insert(slave);
}

void BrickHoldings::remove(std::uint64_t dataset, proto::SlaveId slave, BrickId brick) {
  const auto it = datasets_.find(dataset);
  if (it == datasets_.end()) return;
  Dataset& d = it->second;
  if (const auto s = d.by_slave.find(slave); s != d.by_slave.end()) s->second.erase(brick);
  if (const auto b = d.by_brick.find(brick); b != d.by_brick.end()) {
    b->second.erase(slave);
    if (b->second.empty()) d.by_brick.erase(b);
  }
}

void BrickHoldings::replace(std::uint64_t dataset, proto::SlaveId slave, const std::vector<BrickId>& bricks) {
  Dataset& d = datasets_[dataset];
  std::set<BrickId>& mine = d.by_slave[slave];
  const auto drop = [&](BrickId b) {
    if (const auto it = d.by_brick.find(b); it != d.by_brick.end()) {
      it->second.erase(slave);
      if (it->second.empty()) d.by_brick.erase(it);
    }
  };
  std::vector<BrickId> now = bricks;
  std::sort(now.begin(), now.end());
  now.erase(std::unique(now.begin(), now.end()), now.end());
  // A slave's report differs from its last by a few bricks: only those
  // change, in one walk of both sorted lists, rather than both indexes
  // being rebuilt for every slave at every frame's end.
  auto it = mine.begin();
  for (BrickId b : now) {
    while (it != mine.end() && *it < b) {
      drop(*it);
      it = mine.erase(it);
    }
    if (it != mine.end() && *it == b) {
      ++it;
      continue;
    }
    mine.insert(it, b);
    d.by_brick[b].insert(slave);
  }
  for (; it != mine.end(); it = mine.erase(it)) drop(*it);
}

void BrickHoldings::forget(proto::SlaveId slave) {
  for (auto& [hash, d] : datasets_) {
    replace(hash, slave, {});
    d.by_slave.erase(slave);
  }
}

const std::set<proto::SlaveId>& BrickHoldings::holders(std::uint64_t dataset, BrickId brick) const {
  static const std::set<proto::SlaveId> nobody;
  const auto d = datasets_.find(dataset);
  if (d == datasets_.end()) return nobody;
  const auto b = d->second.by_brick.find(brick);
  return b == d->second.by_brick.end() ? nobody : b->second;
}

std::uint32_t BrickHoldings::bricks_held(std::uint64_t dataset) const {
  const auto d = datasets_.find(dataset);
  return d == datasets_.end() ? 0 : static_cast<std::uint32_t>(d->second.by_brick.size());
}

std::uint32_t BrickHoldings::held_by(proto::SlaveId slave) const {
  std::uint32_t n = 0;
  for (const auto& [hash, d] : datasets_)
    if (const auto it = d.by_slave.find(slave); it != d.by_slave.end())
      n += static_cast<std::uint32_t>(it->second.size());
  return n;
}

}  // namespace vrc::master
