#include "master_session.h"

#include <algorithm>

#include "common/config/cluster_config.h"
#include "net/curve_security.h"
#include "net/transport.h"

namespace vrc::cli {

MasterSession::MasterSession(const std::string& endpoint, const std::optional<ClientCurve>& curve)
    : endpoint_(endpoint), ctx_(1), sock_(ctx_, zmq::socket_type::dealer), monitor_(ctx_, sock_) {
  net::bounded_queues(sock_, net::kSlaveQueueLimit, net::kSlaveQueueLimit);
  net::reconnect_quickly(sock_);
  // The client has no config file; VRC_MAX_MESSAGE_BYTES raises its limit with the master's.
  net::limit_message_size(sock_, load_cluster_config("").limits.max_message_bytes);
  if (curve) {
    net::make_curve_client(sock_, curve->own, curve->master_public_key);
    public_key_ = curve->own.public_key;
  }
  try {
    sock_.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot connect to the master at '" + endpoint + "': " + e.what());
  }
}

void MasterSession::send(const proto::Message& m) { net::send_message(sock_, m); }

std::optional<proto::Message> MasterSession::take() {
  auto r = net::receive(sock_, false);
  if (!r) return std::nullopt;
  return std::move(r->message);
}

std::optional<proto::Message> MasterSession::next(std::chrono::milliseconds wait) {
  // A message may already be queued from the last batch.
  if (auto m = take()) return m;
  zmq::pollitem_t items[] = {{sock_.handle(), 0, ZMQ_POLLIN, 0}, {monitor_.socket().handle(), 0, ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, 2, wait);
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return std::nullopt;
    throw;
  }
  if (auto why = monitor_.take_failure())
    throw std::runtime_error("the master at " + endpoint_ + " " + *why +
                             (public_key_.empty() ? "" : " (this client's public key: " + public_key_ + ")"));
  return take();
}

void MasterSession::leave() {
  // A short linger: long enough to pass a few bytes to a connected master,
  // short enough not to hold up an exit when there is none.
  sock_.set(zmq::sockopt::linger, 200);
}

}  // namespace vrc::cli
