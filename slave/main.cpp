// vrc-slave: a thin zmq_poll driver around SlaveCore (DESIGN.md, invariant 2:
// it polls with timeout 0 while a ray process can run, else until the core's
// next timer, and never sleeps or blocks on a receive).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "common/config/endpoint.h"
#include "common/render/cpu_variant.h"
#include "common/system/process_memory.h"
#include "net/command_line.h"
#include "net/daemon.h"
#include "net/transport.h"
#include "proto/reject_log.h"
#include "proto/version.h"
#include "slave_core.h"
#include "slave_sockets.h"

namespace {
constexpr double kRoundSliceSeconds = 0.002;

std::string host_name() {
  char buf[256] = {};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string();
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vrc-slave: renders its share of each frame and cooperates with its neighbours"};
  app.set_version_flag("--version", vrc::proto::version_text("vrc-slave"));
  vrc::net::DaemonFlags flags;
  flags.add_to(app);
  std::string name, endpoint, bind, master;
  app.add_option("--name", name,
                 "This slave's name (default $VRC_SLAVE_NAME): one the config lists, or any other, which the master "
                 "places after the listed ones");
  app.add_option("--endpoint", endpoint,
                 "Where neighbours reach this slave (default $VRC_SLAVE_ENDPOINT, else the config's entry for --name)");
  app.add_option("--bind", bind, "Address to bind (default: derived from --endpoint)");
  app.add_option("--master", master, "The master's endpoint (overrides the config; without one, tcp://127.0.0.1:5555)");
  bool from_host = std::getenv("VRC_SLAVE_NAME_FROM_HOST") != nullptr;
  app.add_flag("--name-from-host", from_host,
               "Without --name: take this machine's host name as the name and, without --endpoint or a config entry, "
               "tcp://HOSTNAME:5561 as the endpoint (default $VRC_SLAVE_NAME_FROM_HOST): for `docker compose up "
               "--scale slave=N`, whose containers differ only in their host names");
  app.footer(
      "It needs no config: --name, --endpoint and --master suffice to join a running master, from the next frame on.\n"
      "The master sets the heartbeat; if the master is silent for `liveness` heartbeats (it died or restarted), the\n"
      "slave drops its job and says hello again, backing off up to 30 s. SIGTERM or SIGINT: it sends the pixels it\n"
      "has finished and a goodbye, so the master re-issues the rest at once, and exits with 0.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return vrc::net::exit_after_parse_error(app, e, "vrc-slave");
  }
  auto loaded = vrc::net::start_daemon(flags);
  if (!loaded) return 2;
  vrc::ClusterConfig& cfg = *loaded;
  if (name.empty() && std::getenv("VRC_SLAVE_NAME")) name = std::getenv("VRC_SLAVE_NAME");
  if (endpoint.empty() && std::getenv("VRC_SLAVE_ENDPOINT")) endpoint = std::getenv("VRC_SLAVE_ENDPOINT");
  if (name.empty() && from_host) name = host_name();
  if (name.empty()) {
    spdlog::error("vrc-slave needs --name (or VRC_SLAVE_NAME, or --name-from-host)");
    return 2;
  }
  if (!vrc::valid_slave_name(name)) {
    spdlog::error("slave name '{}' must be 1..64 letters, digits, '-', '_' or '.'", vrc::proto::printable(name));
    return 2;
  }
  if (endpoint.empty()) {
    if (const vrc::SlaveEntry* e = cfg.slave(name)) {
      endpoint = e->endpoint;
    } else if (from_host) {
      endpoint = "tcp://" + name + ":5561";
    } else {
      spdlog::error("slave '{}' is not in the config: give --endpoint", name);
      return 2;
    }
  }
  if (!vrc::valid_endpoint(endpoint)) {
    spdlog::error("slave {}: endpoint '{}' is not tcp://HOST:PORT or ipc://PATH", name,
                  vrc::proto::printable(endpoint));
    return 2;
  }
  if (!master.empty()) cfg.master_endpoint = master;
  if (bind.empty()) bind = vrc::net::bind_address(endpoint);

  vrc::slave::SlaveOptions opts;
  opts.name = name;
  opts.endpoint = endpoint;
  opts.processes = cfg.processes;
  opts.heartbeat_s = cfg.heartbeat_ms / 1000.0;
  opts.max_image_pixels = cfg.limits.max_image_pixels;

  zmq::context_t ctx;
  auto security = vrc::net::start_security(ctx, cfg, flags, name);
  if (!security) return 2;
  opts.authenticated = security->on();
  opts.peak_memory = vrc::peak_rss_bytes;
  vrc::slave::SlaveCore core(opts);

  zmq::socket_t inbox(ctx, zmq::socket_type::router);
  vrc::net::bounded_queues(inbox, vrc::net::kSlaveQueueLimit, vrc::net::kSlaveQueueLimit);
  // A neighbour's connection is named by the neighbour (its name as the
  // routing id); a restarted one, or one whose address moved, takes its name
  // over from the half-open connection it left. With CURVE every message's
  // key is checked against the name, so no one else can.
  inbox.set(zmq::sockopt::router_handover, true);
  vrc::net::limit_message_size(inbox, cfg.limits.max_message_bytes);
  security->serve(inbox);
  std::unique_ptr<vrc::slave::SlaveSockets> sockets;
  try {
    inbox.bind(bind);
    sockets = std::make_unique<vrc::slave::SlaveSockets>(ctx, cfg, *security, name);
  } catch (const zmq::error_t& e) {
    spdlog::error("slave {}: cannot bind {} or reach {}: {}", name, bind, cfg.master_endpoint, e.what());
    return 1;
  }
  spdlog::info("slave {}: listening on {}, master {}", name, bind, cfg.master_endpoint);
  spdlog::info("slave {}: {}", name, security->describe());
  // Both builds give the same bytes; the log says which one this machine runs.
  spdlog::info("slave {}: ray loop built for {}", name, vrc::cpu_variant_name(vrc::ray_cpu_variant()));

  core.start(vrc::net::monotonic_now());
  std::uint64_t hellos = core.hellos();
  while (!vrc::net::stop_requested()) {
    sockets->send(core);
    const double now = vrc::net::monotonic_now();
    const long timeout_ms =
        core.runnable() ? 0 : static_cast<long>(std::clamp((core.next_wakeup() - now) * 1000.0, 0.0, 1000.0));
    zmq::pollitem_t items[] = {{sockets->master().handle(), 0, ZMQ_POLLIN, 0}, {inbox.handle(), 0, ZMQ_POLLIN, 0}};
    if (!vrc::net::poll_input(items, 2, timeout_ms)) continue;
    // Take what has arrived (a bounded batch, so the ray processes keep running).
    for (int i = 0; i < 256; ++i) {
      auto a = vrc::net::receive(sockets->master(), false);
      auto b = vrc::net::receive(inbox, true);
      if (!a && !b) break;
      if (a) core.handle(vrc::net::monotonic_now(), std::move(a->message), vrc::slave::Link::Master);
      if (b)
        core.handle(vrc::net::monotonic_now(), std::move(b->message), vrc::slave::Link::Neighbour, {b->peer, b->key});
    }
    if (!core.refused().empty()) {
      spdlog::error("slave {}: stopping: the master keeps refusing it: {}", name, core.refused());
      return 3;
    }
    sockets->prune(core);
    // Rounds for a slice of a couple of milliseconds between polls: a poll
    // costs system calls, a round of few processes only microseconds. What
    // the rounds send (brick requests above all) leaves at once.
    if (core.runnable()) {
      const double t0 = vrc::net::monotonic_now(), cpu0 = vrc::net::thread_cpu_now();
      double t = t0;
      do {
        core.run_round(t);
        sockets->send(core);
        t = vrc::net::monotonic_now();
      } while (core.runnable() && t - t0 < kRoundSliceSeconds);
      core.add_busy_time(t - t0, vrc::net::thread_cpu_now() - cpu0);
    }
    core.tick(vrc::net::monotonic_now());
    // The master fell silent and the core says Hello again; if it did not
    // answer the last Hello either, this one goes on a new connection.
    if (core.hellos() != hellos) {
      hellos = core.hellos();
      if (core.unanswered_hellos() >= 2) sockets->reopen_master();
    }
  }
  // Tell the master, and give the message a moment to leave (bounded_queues set linger 0).
  core.leave(vrc::net::monotonic_now());
  sockets->master().set(zmq::sockopt::linger, 1000);
  sockets->send(core);
  spdlog::info("slave {}: stopping; refused {} undecodable messages and {} that failed its checks", name,
               vrc::net::undecodable_messages(), core.rejected());
  return 0;
}
