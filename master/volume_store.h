// Datasets as the master loads them for jobs: confined to the data root (a
// detached header's data file too), at most the configured voxel bytes, held
// once as a brick source (brick_source(): each brick cut as it is sent) and
// kept while a job holds them, the latest one always, so the next job on the
// same file starts at once.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>

#include "common/config/limits.h"
#include "common/volume/bricks.h"
#include "master_core.h"

namespace vrc::master {

class VolumeStore {
 public:
  VolumeStore(std::string data_root, const Limits& limits) : root_(std::move(data_root)), limits_(limits) {}
  // A path relative to the data root (or absolute, inside it). Throws with a
  // message for the client if it leaves the root, does not load, or would
  // make more bricks than the limits allow (checked before any is built).
  std::shared_ptr<const BrickedVolume> load(const DatasetRequest& dataset);

 private:
  std::string root_;
  Limits limits_;
  // Every brick size a client asks for is another copy of the volume: keep
  // only those jobs still hold.
  std::map<std::tuple<std::string, std::string, int>, std::weak_ptr<const BrickedVolume>> cache_;
  std::shared_ptr<const BrickedVolume> latest_;
};

}  // namespace vrc::master
