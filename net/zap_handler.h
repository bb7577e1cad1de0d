// The ZAP handler of one ZeroMQ context: a thread answering libzmq's
// authentication requests on inproc://zeromq.zap.01 with decide_zap. Without
// it libzmq would let any CURVE client in, so it is bound before any server
// socket of the context binds, and lives until the last one is closed.
#pragma once

#include <atomic>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "net/zap_policy.h"

namespace vrc::net {

class ZapHandler {
 public:
  // `who` prefixes the log lines: "master", "slave slave-2".
  ZapHandler(zmq::context_t& ctx, AllowedKeys allowed, std::string who);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

 private:
  void serve();
  void log(const ZapDecision& d);

  AllowedKeys allowed_;
  std::string who_;
  zmq::socket_t socket_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  double last_refusal_log_ = -1e9;
  std::uint64_t refused_ = 0;
};

}  // namespace vrc::net
