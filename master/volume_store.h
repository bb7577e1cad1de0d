// Datasets as the master loads them for jobs: confined to the data root,
// bricked once and kept, so later jobs on the same file start at once.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>

#include "common/bricks.h"

namespace vrc::master {

class VolumeStore {
 public:
  explicit VolumeStore(std::string data_root) : root_(std::move(data_root)) {}
  // A path relative to the data root (or absolute, inside it). Throws with a
  // message for the client if it leaves the root or does not load.
  std::shared_ptr<const BrickedVolume> load(const std::string& path, int brick_size);

 private:
  std::string root_;
  std::map<std::pair<std::string, int>, std::shared_ptr<const BrickedVolume>> cache_;
};

}  // namespace vrc::master
