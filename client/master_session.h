// The client's socket to the master: a DEALER socket (with CURVE if the
// master wants it) and messages one at a time. What to send and when (the
// job, heartbeats, a cancel) is the OrbitClient core's (orbit_client.h).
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
  // Waits at most `wait` for the next message (zmq_poll, no spinning).
  // Returns nullopt when nothing came, or when a signal interrupted the wait. Throws std::runtime_error when the master
  // refuses the connection's handshake (our key is not listed, or CURVE is on
  // at one end only).
  std::optional<proto::Message> next(std::chrono::milliseconds wait);

  // Whether a connection to the master has been made (its handshake done),
  // and how many attempts were refused or failed before or since.
  bool reached() const { return monitor_.reached(); }
  std::uint32_t connect_retries() const { return monitor_.retries(); }

  // Leaving: what is sent from now on (a cancel) gets out before the socket closes.
  void leave();

 private:
  std::optional<proto::Message> take();

  std::string endpoint_;
  std::string public_key_;  // ours, for the message when the master refuses it
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  net::HandshakeMonitor monitor_;
};

}  // namespace vrc::cli
