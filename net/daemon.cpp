#include "net/daemon.h"

#include <spdlog/spdlog.h>

#include <csignal>

#include "common/system/heap_tuning.h"

namespace vrc::net {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

void DaemonFlags::add_to(CLI::App& app) {
  app.add_option("--config", config_path, "Cluster config (TOML); VRC_* environment variables override it");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--key-file", key_file,
                 "With security.curve on: this daemon's CURVE key pair (NAME.key of `vrc keygen`), instead of the "
                 "config's key_file");
}

std::optional<ClusterConfig> start_daemon(const DaemonFlags& flags) {
  spdlog::set_level(spdlog::level::from_str(flags.log_level));
  keep_freed_memory_in_heap();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    return load_cluster_config(flags.config_path);
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return std::nullopt;
  }
}

std::optional<DaemonSecurity> start_security(zmq::context_t& ctx, const ClusterConfig& cfg, const DaemonFlags& flags,
                                             const std::string& slave_name) {
  try {
    return slave_name.empty() ? DaemonSecurity::for_master(ctx, cfg, flags.key_file)
                              : DaemonSecurity::for_slave(ctx, cfg, slave_name, flags.key_file);
  } catch (const KeyError& e) {
    spdlog::error("{}: {}", slave_name.empty() ? "master" : "slave " + slave_name, e.what());
    return std::nullopt;
  }
}

bool stop_requested() { return g_stop != 0; }

bool poll_input(zmq::pollitem_t* items, int count, long timeout_ms) {
  try {
    zmq::poll(items, static_cast<std::size_t>(count), std::chrono::milliseconds(timeout_ms));
    return true;
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return false;
    throw;
  }
}

}  // namespace vrc::net
