// The client's side of a conversation with the master: a DEALER socket (with
// CURVE if the master wants it), messages one at a time, and heartbeats both
// ways once the master has said how often (JobAccepted), so that each side
// notices when the other is gone.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "net/curve_keys.h"
#include "net/handshake_monitor.h"
#include "proto/messages.h"

namespace vrc::cli {

// CURVE to a master that has security.curve on: our key pair and its public key.
struct ClientCurve {
  net::CurveKeyPair own;
  std::string master_public_key;
};

class MasterSession {
 public:
  using Clock = std::chrono::steady_clock;

  MasterSession(const std::string& endpoint, const std::optional<ClientCurve>& curve);
  const std::string& endpoint() const { return endpoint_; }

  void send(const proto::Message& m);
  // Waits at most `wait` for the next message (zmq_poll, no spinning),
  // heartbeating meanwhile. Returns nullopt when nothing came, or when a
  // signal interrupted the wait. Throws std::runtime_error when the master
  // refuses the connection's handshake (our key is not listed, or CURVE is on
  // at one end only).
  std::optional<proto::Message> next(std::chrono::milliseconds wait);

  // From now on: heartbeat every `heartbeat_ms`, and count the master as
  // gone after `liveness` intervals without a word from it.
  void expect_heartbeats(std::uint32_t heartbeat_ms, std::uint32_t liveness);
  bool master_gone() const;
  double silent_s() const;
  // Whether a connection to the master has been made (its handshake done),
  // and how many attempts were refused or failed before or since.
  bool reached() const { return monitor_.reached(); }
  std::uint32_t connect_retries() const { return monitor_.retries(); }

  // Leaving mid-job: asks the master to cancel it, and lets the message out
  // before the socket closes.
  void cancel(proto::JobId job);

 private:
  std::optional<proto::Message> take();

  std::string endpoint_;
  std::string public_key_;  // ours, for the message when the master refuses it
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  net::HandshakeMonitor monitor_;
  Clock::time_point last_heard_ = Clock::now(), last_sent_ = Clock::now();
  std::optional<std::chrono::milliseconds> heartbeat_;
  std::uint32_t liveness_ = 3;
};

}  // namespace vrc::cli
