#include "net/transport.h"

#include <ctime>
#include <regex>

#include "proto/reject_log.h"

namespace vrc::net {

std::string bind_address(const std::string& endpoint) {
  static const std::regex tcp(R"(tcp://([^:/]+):(\d+))");
  static const std::regex ip(R"(\d+\.\d+\.\d+\.\d+|\*)");
  std::smatch m;
  if (std::regex_match(endpoint, m, tcp) && !std::regex_match(m[1].str(), ip)) return "tcp://*:" + m[2].str();
  return endpoint;
}

namespace {
constexpr int kMaxRefusedPerCall = 64;
proto::RejectLog g_rejects("transport");  // one per process: its daemon's sockets share it

// A signal (SIGTERM on the way out) may interrupt a call: retry it rather than
// let the exception end the daemon.
template <class F>
auto retry_on_eintr(F&& f) {
  for (;;) {
    try {
      return f();
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;
    }
  }
}

// Packed once, straight into the message ZeroMQ sends.
zmq::message_t encoded(const proto::Message& m) {
  zmq::message_t msg(proto::encoded_size(m));
  proto::encode_into(m, static_cast<char*>(msg.data()));
  return msg;
}
}  // namespace

void send_message(zmq::socket_t& s, const proto::Message& m) {
  zmq::message_t bytes = encoded(m);
  retry_on_eintr([&] { return s.send(bytes, zmq::send_flags::dontwait); });
}

void send_routed(zmq::socket_t& router, const std::string& peer, const proto::Message& m) {
  zmq::message_t bytes = encoded(m);
  retry_on_eintr([&] { return router.send(zmq::buffer(peer), zmq::send_flags::sndmore | zmq::send_flags::dontwait); });
  retry_on_eintr([&] { return router.send(bytes, zmq::send_flags::dontwait); });
}

std::uint64_t undecodable_messages() { return g_rejects.total(); }

std::optional<Received> receive(zmq::socket_t& s, bool routed) {
  const std::int64_t limit = s.get(zmq::sockopt::maxmsgsize);
  const std::size_t max_bytes = limit < 0 ? proto::kDefaultMaxMessageBytes : static_cast<std::size_t>(limit);
  // A flood of garbage must not hold the caller here: after a batch of
  // refusals, return as if nothing waited; its next poll comes back at once.
  for (int refused = 0; refused < kMaxRefusedPerCall; ++refused) {
    Received r;
    zmq::message_t part;
    auto next = [&](zmq::message_t& into) {
      return retry_on_eintr([&] { return s.recv(into, zmq::recv_flags::dontwait); }).has_value();
    };
    if (!next(part)) return std::nullopt;
    if (routed) {
      r.peer = part.to_string();
      if (!part.more() || !next(part)) continue;
    }
    // Drop any further parts of this message (ours have one), and only those.
    bool extra = false;
    for (bool more = part.more(); more;) {
      zmq::message_t rest;
      if (!next(rest)) break;
      more = rest.more();
      extra = true;
    }
    proto::Decoded d =
        extra ? proto::Decoded{std::nullopt, "unexpected extra frames"}
              : proto::decode(std::string_view(static_cast<const char*>(part.data()), part.size()), max_bytes);
    if (d.message) {
      r.message = std::move(*d.message);
      // Set by our ZAP handler from the key the peer authenticated with.
      if (const char* user = zmq_msg_gets(part.handle(), "User-Id")) r.key = user;
      return r;
    }
    g_rejects.reject(monotonic_now(),
                     std::string("a message") + (r.peer.empty() ? "" : " from a peer") + ": " + d.error,
                     proto::Refusal::Undecodable);
  }
  return std::nullopt;
}

double thread_cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace vrc::net
