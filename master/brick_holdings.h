// Where the master believes each dataset's bricks live: what it dealt and
// served, what the slaves reported at frame ends, and what it learnt while
// sending requests on. Indexed both ways, so that a brick's holders are found
// without visiting every slave (the master answers thousands of requests a
// frame with a thousand slaves).
//
// It is a belief, not the truth: a slave may have moved a brick away since
// it last reported. A request sent on to a believed holder that no longer
// has it comes back, and the master then serves the brick itself.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "common/volume/bricks.h"
#include "proto/messages.h"

namespace vrc::master {

class BrickHoldings {
 public:
  void add(std::uint64_t dataset, proto::SlaveId slave, BrickId brick);
  void remove(std::uint64_t dataset, proto::SlaveId slave, BrickId brick);
  // What the slave said it holds at a frame's end, in place of what was believed.
  void replace(std::uint64_t dataset, proto::SlaveId slave, const std::vector<BrickId>& bricks);
  // A slave that starts again (or is gone) holds nothing.
  void forget(proto::SlaveId slave);

  // Empty when nobody is believed to hold it.
  const std::set<proto::SlaveId>& holders(std::uint64_t dataset, BrickId brick) const;
  // Bricks of the dataset that somebody is believed to hold.
  std::uint32_t bricks_held(std::uint64_t dataset) const;
  // Bricks of every dataset the slave is believed to hold.
  std::uint32_t held_by(proto::SlaveId slave) const;

 private:
  struct Dataset {
    std::map<proto::SlaveId, std::set<BrickId>> by_slave;
    std::map<BrickId, std::set<proto::SlaveId>> by_brick;
  };
  std::map<std::uint64_t, Dataset> datasets_;
};

}  // namespace vrc::master
