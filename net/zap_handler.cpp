#include "net/zap_handler.h"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <csignal>

#include "net/transport.h"

namespace vrc::net {

namespace {
// How often the thread looks at stop_: the daemon's exit waits at most this long.
constexpr auto kStopCheck = std::chrono::milliseconds(100);
}  // namespace

ZapHandler::ZapHandler(zmq::context_t& ctx, AllowedKeys allowed, std::string who)
    : allowed_(std::move(allowed)), who_(std::move(who)), socket_(ctx, zmq::socket_type::rep) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");
  thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
  stop_ = true;
  thread_.join();
}

void ZapHandler::serve() {
  // SIGTERM and SIGINT are for the daemon's loop: delivered here, they would
  // not cut its poll short, and stopping would wait for its timeout.
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
  while (!stop_) {
    zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      if (zmq::poll(items, 1, kStopCheck) == 0) continue;
      std::vector<std::string> request;
      zmq::message_t part;
      do {
        if (!socket_.recv(part, zmq::recv_flags::dontwait)) break;
        request.push_back(part.to_string());
      } while (part.more());
      const ZapDecision d = decide_zap(request, allowed_);
      log(d);
      for (std::size_t i = 0; i < d.reply.size(); ++i)
        socket_.send(zmq::buffer(d.reply[i]),
                     i + 1 < d.reply.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      if (e.num() == ETERM) return;
      spdlog::error("{}: the CURVE authenticator failed: {}", who_, e.what());
      return;
    }
  }
}

void ZapHandler::log(const ZapDecision& d) {
  if (d.accepted) {
    spdlog::info("{}: accepted the CURVE key of {} from {}", who_, d.name, d.address);
    return;
  }
  // A refused peer retries every few hundred milliseconds: one line a second at most.
  ++refused_;
  const double now = monotonic_now();
  if (now - last_refusal_log_ < 1.0) return;
  last_refusal_log_ = now;
  spdlog::warn("{}: refused CURVE key {} from {}: {} ({} refused so far)", who_, d.key.empty() ? "(none)" : d.key,
               d.address.empty() ? "?" : d.address, d.reply[3], refused_);
}

}  // namespace vrc::net
