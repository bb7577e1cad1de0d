#include "net/handshake_monitor.h"

#include <fmt/format.h>

#include <cstring>

namespace vrc::net {

std::optional<std::string> describe_handshake_failure(std::uint16_t event, std::uint32_t value) {
  switch (event) {
    case ZMQ_EVENT_HANDSHAKE_FAILED_AUTH:
      if (value == 400)
        return "refused this client's CURVE key: it is not among the [[clients]] of the master's config";
      return fmt::format("could not check this client's CURVE key (ZAP status {})", value);
    case ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL:
      if (value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH)
        return "has CURVE on and this client off, or the other way round (with CURVE, give --key and --master-key)";
      return fmt::format("broke off the handshake (ZMTP protocol error {:#x})", value);
    default:
      return std::nullopt;
  }
}

HandshakeMonitor::HandshakeMonitor(zmq::context_t& ctx, zmq::socket_t& watched)
    : watched_(watched), events_(ctx, zmq::socket_type::pair) {
  // Not ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL: it comes when the peer hangs up
  // before its reason arrives, and the reconnection that follows gives the reason.
  // One monitor per context here, but the address must still be unique in it.
  const std::string address = fmt::format("inproc://vrc-handshake-monitor-{}", static_cast<const void*>(this));
  if (zmq_socket_monitor(watched.handle(), address.c_str(),
                         ZMQ_EVENT_HANDSHAKE_FAILED_AUTH | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                             ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_CONNECT_RETRIED) != 0)
    throw zmq::error_t();
  events_.set(zmq::sockopt::linger, 0);
  events_.connect(address);
}

HandshakeMonitor::~HandshakeMonitor() { zmq_socket_monitor(watched_.handle(), nullptr, 0); }

std::optional<std::string> HandshakeMonitor::take_failure() {
  for (;;) {
    // An event is two frames: 6 bytes (event number, value) and the endpoint.
    zmq::message_t head, endpoint;
    if (!events_.recv(head, zmq::recv_flags::dontwait)) return std::nullopt;
    if (head.more()) (void)events_.recv(endpoint, zmq::recv_flags::dontwait);
    if (head.size() < 6) continue;
    std::uint16_t event;
    std::uint32_t value;
    std::memcpy(&event, head.data(), sizeof event);
    std::memcpy(&value, static_cast<const char*>(head.data()) + sizeof event, sizeof value);
    reached_ = reached_ || event == ZMQ_EVENT_HANDSHAKE_SUCCEEDED;
    retries_ += event == ZMQ_EVENT_CONNECT_RETRIED;
    if (auto why = describe_handshake_failure(event, value)) return why;
  }
}

}  // namespace vrc::net
