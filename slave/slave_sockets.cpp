#include "slave_sockets.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <random>

#include "net/transport.h"

namespace vrc::slave {

namespace {
// ZMTP heartbeats at the cluster's heartbeat, a connection silent for
// `liveness` of them closed (and, from our side, connected again).
void heartbeat(zmq::socket_t& s, const ClusterConfig& cfg) {
  s.set(zmq::sockopt::heartbeat_ivl, static_cast<int>(cfg.heartbeat_ms));
  s.set(zmq::sockopt::heartbeat_timeout, static_cast<int>(cfg.heartbeat_ms * cfg.liveness));
}
}  // namespace

SlaveSockets::SlaveSockets(zmq::context_t& ctx, const ClusterConfig& cfg, const net::DaemonSecurity& security,
                           std::string name)
    : ctx_(ctx), cfg_(cfg), security_(security), name_(std::move(name)), master_(open_master()) {}

std::unique_ptr<zmq::socket_t> SlaveSockets::open_master() {
  auto s = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::dealer);
  // A routing id of its own for every socket: the master's ROUTER ignores a
  // connection that comes with an id another connection still holds (a
  // half-open one to a vanished address, or a second process under the same
  // name), so a reused id would leave this slave unheard. The master knows
  // the slave by the name its Hello gives, and refuses a live slave's name
  // from another connection, with the reason.
  s->set(zmq::sockopt::routing_id,
         fmt::format("{}#{:016x}", name_,
                     std::random_device{}() * 0x9e3779b97f4a7c15ull ^ static_cast<std::uint64_t>(::getpid())));
  net::bounded_queues(*s, net::kSlaveQueueLimit, net::kSlaveQueueLimit);
  net::reconnect_quickly(*s);
  net::limit_message_size(*s, cfg_.limits.max_message_bytes);
  heartbeat(*s, cfg_);
  security_.connect_to_master(*s);
  s->connect(cfg_.master_endpoint);
  return s;
}

void SlaveSockets::reopen_master() {
  master_.reset();  // linger 0: what it queued for a master that is gone goes with it
  master_ = open_master();
  spdlog::info("slave {}: connecting afresh to the master at {}", name_, cfg_.master_endpoint);
}

void SlaveSockets::send(SlaveCore& core) {
  for (auto& s : core.take_outbox()) {
    if (s.to == proto::kMaster) net::send_message(*master_, s.msg);
    else to_peer(core, s);
  }
}

void SlaveSockets::to_peer(const SlaveCore& core, const Send& s) {
  const std::string ep = core.peer_endpoint(s.to);
  const auto drop = [&](const std::string& why) {
    if (std::uint64_t held = 0; dropped_log_.allow(core.now(), held))
      spdlog::warn("slave {}: {}; {} to slave {} dropped ({} such lines held back)", name_, why,
                   proto::message_name(s.msg), s.to, held);
  };
  auto it = peers_.find(s.to);
  if (it == peers_.end() || (!ep.empty() && ep != it->second.endpoint)) {
    if (ep.empty()) return drop("no endpoint for it");
    zmq::socket_t sock(ctx_, zmq::socket_type::dealer);
    net::bounded_queues(sock, net::kSlaveQueueLimit, net::kSlaveQueueLimit);
    net::reconnect_quickly(sock);
    net::limit_message_size(sock, cfg_.limits.max_message_bytes);
    heartbeat(sock, cfg_);
    sock.set(zmq::sockopt::routing_id, name_);  // who we are to the neighbour's inbox
    if (!security_.connect_to_slave(sock, ep)) return drop("no CURVE key is listed for " + ep);
    try {
      sock.connect(ep);
    } catch (const zmq::error_t& e) {
      return drop("cannot connect to " + ep + ": " + e.what());
    }
    it = peers_.insert_or_assign(s.to, Peer{ep, std::move(sock)}).first;
  }
  net::send_message(it->second.socket, s.msg);
}

void SlaveSockets::prune(const SlaveCore& core) {
  std::erase_if(peers_, [&](const auto& p) { return !core.knows_peer(p.first); });
}

}  // namespace vrc::slave
