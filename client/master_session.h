// The client's side of one job: a DEALER socket to the master, the SubmitJob,
// then whatever the master says back, one message at a time.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include <zmq.hpp>

#include "proto/curve_keys.h"
#include "proto/handshake_monitor.h"
#include "proto/messages.h"

namespace vrc::cli {

// CURVE to a master that has security.curve on: our key pair and its public key.
struct ClientCurve {
  proto::CurveKeyPair own;
  std::string master_public_key;
};

class MasterSession {
 public:
  MasterSession(const std::string& endpoint, const std::optional<ClientCurve>& curve);
  const std::string& endpoint() const { return endpoint_; }

  void submit(const proto::SubmitJob& job);
  // Waits at most `wait` for the next message (zmq_poll, no spinning). Returns
  // nullopt when nothing came, or when a signal interrupted the wait. Throws
  // std::runtime_error when the master refuses the connection's handshake
  // (our key is not listed, or CURVE is on at one end only).
  std::optional<proto::Message> next(std::chrono::milliseconds wait);

 private:
  std::string endpoint_;
  std::string public_key_;  // ours, for the message when the master refuses it
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  proto::HandshakeMonitor monitor_;
};

}  // namespace vrc::cli
