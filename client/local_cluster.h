// `vrc orbit --local N`: a master and N slaves as child processes on free
// loopback ports, with a generated config, stopped again when the job ends.
// Children get their own process group (so the terminal's Ctrl-C reaches only
// vrc, which stops them in order) and die with vrc if it is killed outright.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/config/cluster_defaults.h"

namespace vrc::cli {

struct LocalClusterSpec {
  int slaves = 3;
  std::uint32_t processes = kDefaultProcesses;
  std::uint32_t minimum_cooperate_limit = kDefaultMinimumCooperateLimit;
  int brick_size = 32;
  double wait_for_slaves_s = 10.0;
  std::string log_level = "info";  // the daemons' --log-level
  std::filesystem::path log_dir;   // master.log, slave-K.log
  std::string master_bin, slave_bin;
  std::string preload;  // a volume for the master to load while the slaves start
};

// A daemon's binary: $env_var if set, else next to the running vrc, else in
// the build tree's sibling folder (build/client/vrc -> build/<subdir>/name).
// Throws std::runtime_error naming the places it looked.
std::string find_daemon(const std::string& name, const char* env_var, const std::string& build_subdir);

class LocalCluster {
 public:
  // Starts the daemons and waits until each listens on its port; retries on
  // fresh ports if one fails to bind. `cancelled` is polled while waiting: when
  // it says yes, the constructor returns at once and the caller, seeing the
  // same signal, lets the destructor stop what was started. Throws
  // std::runtime_error (naming the log to read) if a daemon fails.
  LocalCluster(LocalClusterSpec spec, const std::function<bool()>& cancelled);
  ~LocalCluster();
  LocalCluster(const LocalCluster&) = delete;
  LocalCluster& operator=(const LocalCluster&) = delete;

  const std::string& master_endpoint() const { return master_endpoint_; }
  const std::filesystem::path& config_path() const { return config_path_; }
  // Empty while every daemon runs; else one line: which one ended, how, and its log.
  std::string check_alive();
  // SIGTERM to the slaves, then the master; each waited for, SIGKILL after 3 s. Idempotent.
  void stop();

 private:
  struct Child {
    std::string name;
    std::filesystem::path log;
    std::uint16_t port = 0;
    pid_t pid = -1;
    int status = 0;  // waitpid status once it has ended
    bool ended = false;
  };
  enum class Start { Ok, PortTaken };
  Start start_once(const std::function<bool()>& cancelled);
  void write_config(const std::vector<std::uint16_t>& ports);
  std::string describe_end(const Child& c) const;
  // SIGTERM to children_[from, to), then waits for them (SIGKILL after a grace).
  void stop_children(std::size_t from, std::size_t to);

  LocalClusterSpec spec_;
  std::filesystem::path temp_dir_, config_path_;
  std::string master_endpoint_;
  std::vector<Child> children_;  // [0] the master, then slave-1..N
};

}  // namespace vrc::cli
