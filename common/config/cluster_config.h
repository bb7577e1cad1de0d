// The cluster's config file (TOML): where the master is, the slaves in
// neighbour order, and the tunables. Command-line flags and environment
// variables (VRC_*) override it, so containers need no file at all.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config/cluster_defaults.h"
#include "common/config/limits.h"

namespace vrc {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SlaveEntry {
  std::string name;
  std::string endpoint;    // where its neighbours reach it, e.g. tcp://10.0.0.5:5561
  std::string public_key;  // CURVE: the key the master and its neighbours accept from it (Z85)
  std::string key_file;    // CURVE: its key pair, read by this slave alone
};

struct NamedKey {
  std::string name, public_key;
};

// CurveZMQ: with `on`, every connection is encrypted, and the master and the
// slaves accept only the public keys listed here. Key files are relative to
// the config file's folder.
struct CurveConfig {
  bool on = false;                // security.curve
  std::string master_public_key;  // master.public_key
  std::string master_key_file;    // master.key_file, read by the master alone
  std::vector<NamedKey> clients;  // [[clients]]: who may submit jobs
};

// PixelPacking's names, as cluster.pack_pixels takes them: "plain",
// "deflate", "lz4"; "unknown" for another value.
const char* packing_name(std::uint8_t packing);
// The packing of that name; none for another.
std::optional<PixelPacking> packing_named(const std::string& name);

struct ClusterConfig {
  std::string master_endpoint = "tcp://127.0.0.1:5555";
  std::string data_root = ".";  // the master loads datasets only from below here
  std::uint32_t heartbeat_ms = kDefaultHeartbeatMs;
  std::uint32_t liveness = kDefaultLiveness;
  std::uint32_t processes = kDefaultProcesses;
  std::uint32_t minimum_cooperate_limit = kDefaultMinimumCooperateLimit;
  std::uint32_t brick_size = 32;
  PixelPacking pack_pixels = kDefaultPixelPacking;
  double wait_for_slaves_s = 5.0;  // a job waits this long for the configured slaves
  Limits limits;
  std::vector<SlaveEntry> slaves;
  CurveConfig curve;

  const SlaveEntry* slave(const std::string& name) const;
};

// Reads the file (empty path: defaults only), then applies VRC_MASTER_ENDPOINT,
// VRC_DATA_ROOT, VRC_PROCESSES, VRC_MINIMUM_COOPERATE_LIMIT, VRC_BRICK_SIZE,
// VRC_HEARTBEAT_MS, VRC_LIVENESS and the limits' VRC_MAX_IMAGE_PIXELS,
// VRC_MAX_FRAMES, VRC_MAX_VOLUME_BYTES, VRC_MAX_MESSAGE_BYTES,
// VRC_MAX_JOBS_PER_CLIENT. Throws ConfigError naming the file and key.
ClusterConfig load_cluster_config(const std::string& path);

}  // namespace vrc
