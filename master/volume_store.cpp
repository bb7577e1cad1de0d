#include "volume_store.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <stdexcept>

#include "common/system/path_confine.h"
#include "common/volume/volume_io.h"
#include "job_checks.h"

namespace vrc::master {

std::shared_ptr<const BrickedVolume> VolumeStore::load(const DatasetRequest& dataset) {
  const std::string& path = dataset.path;
  const auto real = confined_path(root_, path);
  if (!real) throw std::runtime_error("'" + path + "' is outside the master's data root " + root_);
  if (std::error_code ec; !std::filesystem::exists(*real, ec)) {
    // In a container an unprepared ./data mounts as an empty folder: say so.
    const bool empty = std::filesystem::is_empty(root_, ec) || ec;
    throw std::runtime_error("'" + path + "' is not in the master's data root " + root_ + " (looked for " +
                             real->string() + ")" +
                             (empty ? "; the data root is empty: on the master's host, run scripts/prepare-data, or "
                                      "mount the folder that holds the volume"
                                    : ""));
  }
  const auto key = std::tuple{real->string(), dataset.series, dataset.brick_size};
  if (auto it = cache_.find(key); it != cache_.end())
    if (auto vol = it->second.lock()) return vol;
  spdlog::info("master: loading {}", real->string());
  LoadLimits limits;
  limits.max_voxel_bytes = limits_.max_volume_bytes;
  limits.confine_to = root_;
  limits.series = dataset.series;
  Volume raw = load_volume(real->string(), limits);
  check_bricking(path, raw, dataset.brick_size, limits_);
  auto vol = std::make_shared<const BrickedVolume>(brick_source(std::move(raw), dataset.brick_size));
  cache_[key] = vol;
  latest_ = vol;
  return vol;
}

}  // namespace vrc::master
