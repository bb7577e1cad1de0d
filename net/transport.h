// ZeroMQ plumbing shared by the daemons and the client: one frame per message
// (plus the routing id on ROUTER sockets), decoded and checked on arrival.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "proto/codec.h"

namespace vrc::net {

// "tcp://10.1.2.3:5555" binds as is; "tcp://master:5555" (a host name, as in
// containers) binds on every interface: "tcp://*:5555".
std::string bind_address(const std::string& endpoint);

// Messages a socket queues to one peer, either way, before it drops (a
// ROUTER) or refuses (a DEALER, whose send then fails) the next: a peer that
// stops reading cannot make us buffer without end. A message the cluster
// needs that is dropped is asked for again (a brick request times out to the
// master, missing pixels are re-issued), so a bound costs time, never a frame.
// The master's deal sends every brick before frame 1: its socket holds a
// deal of the most bricks a job may have (Limits::max_bricks); a slave's
// sockets carry a frame's results (16 messages at 512x512) and bricks asked
// for one at a time.
// What waits to be read from one connection is a bounded number of messages
// too; past it libzmq stops reading that connection, and its sender's own
// queue holds the rest. At the master, whose messages are small (see
// master_inbound_bytes), 64 of them from a peer are at most a few tens of MiB.
inline constexpr int kMasterQueueLimit = 1 << 18;
inline constexpr int kMasterInboundQueue = 64;
inline constexpr int kSlaveQueueLimit = 4096;

inline void bounded_queues(zmq::socket_t& s, int send_messages, int receive_messages) {
  s.set(zmq::sockopt::sndhwm, send_messages);
  s.set(zmq::sockopt::rcvhwm, receive_messages);
  s.set(zmq::sockopt::linger, 0);
}

// A connection refused (the peer not bound yet: daemons start together)
// is tried again after 10 ms rather than libzmq's 100, doubling up to a
// second, so a peer that is long gone is not hammered.
inline void reconnect_quickly(zmq::socket_t& s) {
  s.set(zmq::sockopt::reconnect_ivl, 10);
  s.set(zmq::sockopt::reconnect_ivl_max, 1000);
}

// ZMQ_MAXMSGSIZE: libzmq drops a connection that sends a longer message
// before buffering it. receive() decodes with the same limit.
inline void limit_message_size(zmq::socket_t& s, std::uint64_t max_bytes) {
  s.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(max_bytes));
}

void send_message(zmq::socket_t& s, const proto::Message& m);
void send_routed(zmq::socket_t& router, const std::string& peer, const proto::Message& m);

struct Received {
  std::string peer;  // routing id, for ROUTER sockets
  std::string key;   // with CURVE: the name the peer's key is listed under (ZAP user id)
  proto::Message message;
};
// Non-blocking. Undecodable messages are logged (at most once a second) and
// skipped; nullopt when nothing is waiting. Messages longer than the socket's
// limit_message_size() are refused (libzmq enforces it first).
std::optional<Received> receive(zmq::socket_t& s, bool routed);
// How many messages receive() has refused so far in this process.
std::uint64_t undecodable_messages();

// Seconds on a monotonic clock: the `now` the state machines are given.
inline double monotonic_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// Seconds of CPU time the calling thread has used.
double thread_cpu_now();

}  // namespace vrc::net
