// Why a connection's handshake failed, from libzmq's socket monitor: a client
// whose key the master refuses would otherwise just hear nothing. It also
// tells whether the peer was reached at all, so that a master that is not
// there is reported in seconds, not after a job's time-out.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <zmq.hpp>

namespace vrc::net {

// What a user can act on, as the end of "the master at X ..."; nullopt for
// events that are not a failed handshake.
std::optional<std::string> describe_handshake_failure(std::uint16_t event, std::uint32_t value);

class HandshakeMonitor {
 public:
  // Watches `watched` (which must outlive this) from a PAIR socket in `ctx`.
  HandshakeMonitor(zmq::context_t& ctx, zmq::socket_t& watched);
  ~HandshakeMonitor();
  HandshakeMonitor(const HandshakeMonitor&) = delete;
  HandshakeMonitor& operator=(const HandshakeMonitor&) = delete;

  zmq::socket_t& socket() { return events_; }
  // Non-blocking: the first failure among the waiting events, if any.
  std::optional<std::string> take_failure();
  // Whether a handshake has succeeded (as of the events taken so far).
  bool reached() const { return reached_; }
  // Connection attempts refused or failed so far (ZMQ_EVENT_CONNECT_RETRIED).
  std::uint32_t retries() const { return retries_; }

 private:
  zmq::socket_t& watched_;
  zmq::socket_t events_;
  bool reached_ = false;
  std::uint32_t retries_ = 0;
};

}  // namespace vrc::net
