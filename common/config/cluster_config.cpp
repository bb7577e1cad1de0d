#include "common/config/cluster_config.h"

#include <toml++/toml.h>

#include <cstdlib>
#include <optional>

#include "common/config/config_keys.h"
#include "common/config/curve_config.h"
#include "common/config/endpoint.h"

namespace vrc {

const char* packing_name(std::uint8_t packing) {
  switch (static_cast<PixelPacking>(packing)) {
    case PixelPacking::Plain:
      return "plain";
    case PixelPacking::Deflate:
      return "deflate";
    case PixelPacking::Lz4:
      return "lz4";
  }
  return "unknown";
}

std::optional<PixelPacking> packing_named(const std::string& name) {
  for (std::uint8_t k = 0; k <= static_cast<std::uint8_t>(PixelPacking::Lz4); ++k)
    if (name == packing_name(k)) return static_cast<PixelPacking>(k);
  return std::nullopt;
}

const SlaveEntry* ClusterConfig::slave(const std::string& name) const {
  for (const auto& s : slaves)
    if (s.name == name) return &s;
  return nullptr;
}

namespace {

// The ranges of the limits: past them a value is a typo, not a choice.
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 31, kMaxFrames = 10'000'000;
constexpr std::int64_t kMaxVolume = std::int64_t{16} << 30, kMaxMessage = (std::int64_t{4} << 30) - 1;
constexpr std::int64_t kMaxBricks = std::int64_t{1} << 24;

template <class T>
void positive(std::int64_t v, const std::string& where, const char* key, std::int64_t max, T& out) {
  if (v < 1 || v > max)
    throw ConfigError(where + ": " + key + " must lie in 1.." + std::to_string(max) + ", not " + std::to_string(v));
  out = static_cast<T>(v);
}

void read_file(ClusterConfig& c, const std::string& path) {
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(path + ": " + std::string(e.description()) + " (line " + std::to_string(e.source().begin.line) +
                      ")");
  }
  if (t["cluster"]["deflate_pixels"])
    throw ConfigError(path +
                      ": cluster.deflate_pixels is now cluster.pack_pixels = \"deflate\" (or \"lz4\", or \"plain\")");
  check_known_keys(t, path);
  auto str = [&](const toml::node_view<toml::node>& n, const char* key, std::string& out) {
    if (!n) return;
    if (!n.is_string()) throw ConfigError(path + ": " + key + " must be a string");
    out = *n.value<std::string>();
  };
  auto num = [&](const toml::node_view<toml::node>& n, const char* key, auto& out, std::int64_t max) {
    if (!n) return;
    if (!n.is_integer()) throw ConfigError(path + ": " + key + " must be an integer");
    positive(*n.value<std::int64_t>(), path, key, max, out);
  };
  str(t["master"]["endpoint"], "master.endpoint", c.master_endpoint);
  str(t["master"]["data_root"], "master.data_root", c.data_root);
  num(t["master"]["heartbeat_ms"], "master.heartbeat_ms", c.heartbeat_ms, 600000);
  num(t["master"]["liveness"], "master.liveness", c.liveness, 1000);
  if (auto w = t["master"]["wait_for_slaves_s"]) {
    if (!w.is_number()) throw ConfigError(path + ": master.wait_for_slaves_s must be a number");
    c.wait_for_slaves_s = *w.value<double>();
  }
  num(t["cluster"]["processes"], "cluster.processes", c.processes, 100000);
  num(t["cluster"]["minimum_cooperate_limit"], "cluster.minimum_cooperate_limit", c.minimum_cooperate_limit, 1 << 30);
  num(t["cluster"]["brick_size"], "cluster.brick_size", c.brick_size, 1024);
  if (auto p = t["cluster"]["pack_pixels"]) {
    const std::optional<std::string> name = p.value<std::string>();
    const std::optional<PixelPacking> packing = name ? packing_named(*name) : std::nullopt;
    if (!packing) throw ConfigError(path + ": cluster.pack_pixels must be \"plain\", \"lz4\" or \"deflate\"");
    c.pack_pixels = *packing;
  }
  Limits& l = c.limits;
  num(t["limits"]["max_image_pixels"], "limits.max_image_pixels", l.max_image_pixels, kMaxPixels);
  num(t["limits"]["max_frames"], "limits.max_frames", l.max_frames, kMaxFrames);
  num(t["limits"]["max_volume_bytes"], "limits.max_volume_bytes", l.max_volume_bytes, kMaxVolume);
  num(t["limits"]["max_message_bytes"], "limits.max_message_bytes", l.max_message_bytes, kMaxMessage);
  num(t["limits"]["max_jobs_per_client"], "limits.max_jobs_per_client", l.max_jobs_per_client, 10000);
  num(t["limits"]["max_bricks"], "limits.max_bricks", l.max_bricks, kMaxBricks);
  if (auto arr = t["slaves"]) {
    if (!arr.is_array_of_tables()) throw ConfigError(path + ": [[slaves]] must be an array of tables");
    for (const auto& node : *arr.as_array()) {
      const toml::table& s = *node.as_table();
      SlaveEntry e;
      if (!s["name"].is_string() || !s["endpoint"].is_string())
        throw ConfigError(path + ": every [[slaves]] entry needs name and endpoint strings");
      e.name = *s["name"].value<std::string>();
      e.endpoint = *s["endpoint"].value<std::string>();
      if (!valid_slave_name(e.name))
        throw ConfigError(path + ": slave name '" + e.name +
                          "' must be 1..64 letters, digits, '-', '_' or '.' (it is the slave's routing id)");
      if (!valid_endpoint(e.endpoint))
        throw ConfigError(path + ": slave " + e.name + "'s endpoint '" + e.endpoint +
                          "' is not tcp://HOST:PORT (PORT 1..65535) or ipc://PATH");
      if (c.slave(e.name)) throw ConfigError(path + ": slave name '" + e.name + "' appears twice");
      c.slaves.push_back(std::move(e));
    }
  }
  read_curve_config(t, path, c);
  if (!valid_endpoint(c.master_endpoint))
    throw ConfigError(path + ": master.endpoint '" + c.master_endpoint +
                      "' is not tcp://HOST:PORT (PORT 1..65535) or ipc://PATH");
}

void from_env(ClusterConfig& c) {
  auto env = [](const char* k) -> const char* { return std::getenv(k); };
  auto num = [&](const char* key, auto& out, std::int64_t max) {
    if (const char* v = env(key)) {
      char* end = nullptr;
      const long long n = std::strtoll(v, &end, 10);
      if (!*v || *end) throw ConfigError(std::string(key) + ": '" + v + "' is not an integer");
      positive(n, "environment", key, max, out);
    }
  };
  if (const char* v = env("VRC_MASTER_ENDPOINT")) c.master_endpoint = v;
  if (const char* v = env("VRC_DATA_ROOT")) c.data_root = v;
  num("VRC_PROCESSES", c.processes, 100000);
  num("VRC_MINIMUM_COOPERATE_LIMIT", c.minimum_cooperate_limit, 1 << 30);
  num("VRC_BRICK_SIZE", c.brick_size, 1024);
  num("VRC_HEARTBEAT_MS", c.heartbeat_ms, 600000);
  num("VRC_LIVENESS", c.liveness, 1000);
  num("VRC_MAX_IMAGE_PIXELS", c.limits.max_image_pixels, kMaxPixels);
  num("VRC_MAX_FRAMES", c.limits.max_frames, kMaxFrames);
  num("VRC_MAX_VOLUME_BYTES", c.limits.max_volume_bytes, kMaxVolume);
  num("VRC_MAX_MESSAGE_BYTES", c.limits.max_message_bytes, kMaxMessage);
  num("VRC_MAX_JOBS_PER_CLIENT", c.limits.max_jobs_per_client, 10000);
  num("VRC_MAX_BRICKS", c.limits.max_bricks, kMaxBricks);
  if (env("VRC_MASTER_ENDPOINT") && !valid_endpoint(c.master_endpoint))
    throw ConfigError("VRC_MASTER_ENDPOINT: '" + c.master_endpoint +
                      "' is not tcp://HOST:PORT (PORT 1..65535) or ipc://PATH");
}

}  // namespace

ClusterConfig load_cluster_config(const std::string& path) {
  ClusterConfig c;
  if (!path.empty()) read_file(c, path);
  from_env(c);
  return c;
}

}  // namespace vrc
