#include "volume_store.h"

#include <filesystem>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/volume_io.h"

namespace vrc::master {

std::shared_ptr<const BrickedVolume> VolumeStore::load(const std::string& path, int brick_size) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(fs::absolute(root_), ec);
  const fs::path p = fs::path(path).is_absolute() ? fs::path(path) : root / path;
  // Canonical (symlinks resolved) and still below the root: no "..", no escape by link.
  const fs::path real = fs::weakly_canonical(p, ec);
  const auto rel = real.lexically_relative(root);
  if (ec || rel.empty() || *rel.begin() == "..")
    throw std::runtime_error("'" + path + "' is outside the master's data root " + root.string());
  const auto key = std::pair{real.string(), brick_size};
  if (auto it = cache_.find(key); it != cache_.end()) return it->second;
  spdlog::info("master: loading {}", real.string());
  auto vol = std::make_shared<const BrickedVolume>(make_bricks(load_volume(real.string()), brick_size));
  cache_[key] = vol;
  return vol;
}

}  // namespace vrc::master
