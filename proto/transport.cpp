#include "transport.h"

#include <regex>

#include <spdlog/spdlog.h>

namespace vrc::proto {

std::string bind_address(const std::string& endpoint) {
  static const std::regex tcp(R"(tcp://([^:/]+):(\d+))");
  static const std::regex ip(R"(\d+\.\d+\.\d+\.\d+|\*)");
  std::smatch m;
  if (std::regex_match(endpoint, m, tcp) && !std::regex_match(m[1].str(), ip)) return "tcp://*:" + m[2].str();
  return endpoint;
}

namespace {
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
}  // namespace

void send_message(zmq::socket_t& s, const Message& m) {
  const std::string bytes = encode(m);
  retry_on_eintr([&] { return s.send(zmq::buffer(bytes), zmq::send_flags::dontwait); });
}

void send_routed(zmq::socket_t& router, const std::string& peer, const Message& m) {
  const std::string bytes = encode(m);
  retry_on_eintr([&] { return router.send(zmq::buffer(peer), zmq::send_flags::sndmore | zmq::send_flags::dontwait); });
  retry_on_eintr([&] { return router.send(zmq::buffer(bytes), zmq::send_flags::dontwait); });
}

std::optional<Received> receive(zmq::socket_t& s, bool routed, std::size_t max_bytes) {
  for (;;) {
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
    // Drop any further parts: our messages have one.
    bool extra = false;
    while (part.more()) {
      zmq::message_t rest;
      if (!next(rest)) break;
      extra = true;
    }
    Decoded d = extra ? Decoded{std::nullopt, "unexpected extra frames"}
                      : decode(std::string_view(static_cast<const char*>(part.data()), part.size()), max_bytes);
    if (d.message) {
      r.message = std::move(*d.message);
      return r;
    }
    // One line a second at most, however fast a peer sends garbage.
    static auto last = std::chrono::steady_clock::time_point{};
    static std::uint64_t dropped = 0;
    ++dropped;
    const auto now = std::chrono::steady_clock::now();
    if (now - last >= std::chrono::seconds(1)) {
      spdlog::warn("rejected a message{}: {} ({} rejected so far)", r.peer.empty() ? "" : " from a peer", d.error,
                   dropped);
      last = now;
    }
  }
}

}  // namespace vrc::proto
