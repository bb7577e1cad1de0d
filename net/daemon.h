// What both daemons' main() share: the common flags, the config, stopping on
// SIGINT/SIGTERM, and a poll that a signal interrupts cleanly.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "common/config/cluster_config.h"
#include "net/curve_security.h"

namespace vrc::net {

struct DaemonFlags {
  std::string config_path;
  std::string log_level = "info";
  std::string key_file;  // CURVE: this daemon's key pair, instead of the config's
  void add_to(CLI::App& app);
};

// Sets the log level and loads the config; logs the error and returns nullopt if it is bad.
std::optional<ClusterConfig> start_daemon(const DaemonFlags& flags);

// CURVE as the config says, for the master (slave_name empty) or a slave;
// logs the error and returns nullopt if a key is missing or bad.
std::optional<DaemonSecurity> start_security(zmq::context_t& ctx, const ClusterConfig& cfg, const DaemonFlags& flags,
                                             const std::string& slave_name);

bool stop_requested();
// Waits at most timeout_ms for input; false if a signal cut it short.
bool poll_input(zmq::pollitem_t* items, int count, long timeout_ms);

}  // namespace vrc::net
