// The slave daemon's sockets, apart from its poll loop: the DEALER to the
// master, under a routing id of its own, opened afresh when the master does
// not answer a Hello (zguide's Paranoid
// Pirate: a connection to an address that vanished, say a container that
// came back elsewhere, is never trusted to recover by itself), and the
// DEALERs to its neighbours' inboxes, opened on first use, again when a
// neighbour turns up at a new endpoint, and closed when it leaves the
// frame's order, which drops what was queued for it. Every connection
// heartbeats at the ZMTP level too, so a dead peer's connection is closed
// and retried rather than written into.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <zmq.hpp>

#include "common/config/cluster_config.h"
#include "net/curve_security.h"
#include "slave_core.h"

namespace vrc::slave {

class SlaveSockets {
 public:
  SlaveSockets(zmq::context_t& ctx, const ClusterConfig& cfg, const net::DaemonSecurity& security, std::string name);

  zmq::socket_t& master() { return *master_; }
  // Closes the master's socket, losing what it still queued, and connects a new one.
  void reopen_master();
  // Sends what the core put in its outbox; messages to a neighbour that
  // cannot be reached are dropped with a line (the core asks again).
  void send(SlaveCore& core);
  // Closes the sockets of slaves no longer in the frame's order.
  void prune(const SlaveCore& core);

 private:
  std::unique_ptr<zmq::socket_t> open_master();
  void to_peer(const SlaveCore& core, const Send& s);

  zmq::context_t& ctx_;
  const ClusterConfig& cfg_;
  const net::DaemonSecurity& security_;
  std::string name_;
  std::unique_ptr<zmq::socket_t> master_;
  struct Peer {
    std::string endpoint;
    zmq::socket_t socket;
  };
  std::map<proto::SlaveId, Peer> peers_;
  proto::RateLimit dropped_log_{1.0, 3};
};

}  // namespace vrc::slave
