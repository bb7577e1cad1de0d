// vrc-master: a thin zmq_poll driver around MasterCore.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "common/system/process_memory.h"
#include "job_checks.h"
#include "load_worker.h"
#include "master_core.h"
#include "net/command_line.h"
#include "net/daemon.h"
#include "net/transport.h"
#include "proto/version.h"
#include "volume_store.h"

int main(int argc, char** argv) {
  CLI::App app{"vrc-master: splits frames among the slaves and assembles them for clients"};
  app.set_version_flag("--version", vrc::proto::version_text("vrc-master"));
  vrc::net::DaemonFlags flags;
  flags.add_to(app);
  std::string endpoint, bind, data_root, preload;
  app.add_option("--endpoint", endpoint, "Where slaves and clients reach the master (overrides the config)");
  app.add_option("--bind", bind, "Address to bind (default: derived from the endpoint)");
  app.add_option("--data-root", data_root, "Datasets are loaded only from below this folder (overrides the config)");
  app.add_option("--preload", preload,
                 "Load this dataset, at the config's brick size, while the slaves start (vrc orbit --local passes its "
                 "volume), so the job for it starts without that wait");
  app.footer(
      "Slaves: the ones the config lists, in its order, then any other that says hello, each from the next frame on.\n"
      "Every master.heartbeat_ms the master heartbeats its slaves and clients; a slave silent for master.liveness\n"
      "heartbeats (or that says goodbye) is lost and its missing pixels go to the others; a client silent as long\n"
      "(or that cancels) has its job cancelled. `vrc status --master ENDPOINT` shows the slaves.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return vrc::net::exit_after_parse_error(app, e, "vrc-master");
  }
  auto loaded = vrc::net::start_daemon(flags);
  if (!loaded) return 2;
  vrc::ClusterConfig& cfg = *loaded;
  if (!endpoint.empty()) cfg.master_endpoint = endpoint;
  if (!data_root.empty()) cfg.data_root = data_root;
  if (bind.empty()) bind = vrc::net::bind_address(cfg.master_endpoint);

  vrc::master::MasterOptions opts;
  opts.heartbeat_ms = cfg.heartbeat_ms;
  opts.liveness = cfg.liveness;
  opts.processes = cfg.processes;
  opts.minimum_cooperate_limit = cfg.minimum_cooperate_limit;
  opts.wait_for_slaves_s = cfg.wait_for_slaves_s;
  opts.pack_pixels = cfg.pack_pixels;
  opts.limits = cfg.limits;
  for (const auto& s : cfg.slaves) opts.slave_order.push_back(s.name);

  zmq::context_t ctx;
  auto security = vrc::net::start_security(ctx, cfg, flags, "");
  if (!security) return 2;
  opts.authenticated = security->on();
  opts.peak_memory = vrc::peak_rss_bytes;
  vrc::master::VolumeStore store(cfg.data_root, cfg.limits);
  vrc::master::MasterCore core(opts, nullptr);  // it asks for its loads: the worker runs them
  zmq::socket_t router(ctx, zmq::socket_type::router);
  vrc::net::bounded_queues(router, vrc::net::kMasterQueueLimit, vrc::net::kMasterInboundQueue);
  vrc::net::limit_message_size(router, vrc::master::master_inbound_bytes(cfg.limits));
  // A slave whose host died leaves a half-open connection holding its name
  // (routing id), and no one may take a live connection's name: ZMTP
  // heartbeats close such a connection, so the restarted slave gets in.
  router.set(zmq::sockopt::heartbeat_ivl, static_cast<int>(cfg.heartbeat_ms));
  router.set(zmq::sockopt::heartbeat_timeout, static_cast<int>(cfg.heartbeat_ms * cfg.liveness));
  security->serve(router);

  try {
    router.bind(bind);
  } catch (const zmq::error_t& e) {
    spdlog::error("master: cannot bind {}: {}", bind, e.what());
    return 1;
  }
  spdlog::info("master: listening on {} (data root {}), expecting {} slaves", bind, cfg.data_root, cfg.slaves.size());
  spdlog::info("master: {}", security->describe());
  vrc::master::LoadWorker loads(ctx, [&](const vrc::master::DatasetRequest& d) { return store.load(d); });
  // --preload on the worker like any load, so that the loop heartbeats the
  // slaves meanwhile (a dataset of gigabytes takes seconds, past their
  // liveness); the store keeps it, and a job's load of it, queued behind on
  // the same thread, finds it there. The core's tokens start at 1.
  constexpr std::uint64_t kPreloadToken = 0;
  if (!preload.empty()) loads.start({kPreloadToken, {preload, "", static_cast<int>(cfg.brick_size)}});
  while (!vrc::net::stop_requested()) {
    for (auto& o : core.take_outbox()) vrc::net::send_routed(router, o.peer, o.msg);
    for (auto& l : core.take_loads()) loads.start(std::move(l));
    const double now = vrc::net::monotonic_now();
    const long timeout_ms = static_cast<long>(std::clamp((core.next_wakeup() - now) * 1000.0, 0.0, 1000.0));
    zmq::pollitem_t items[] = {{router.handle(), 0, ZMQ_POLLIN, 0}, {loads.done_signal().handle(), 0, ZMQ_POLLIN, 0}};
    if (!vrc::net::poll_input(items, 2, timeout_ms)) continue;
    for (auto& d : loads.take_done()) {
      if (d.token != kPreloadToken) core.loaded(vrc::net::monotonic_now(), d.token, std::move(d.volume), d.error);
      else if (!d.error.empty())
        spdlog::warn("master: --preload {}: {} (a job for it will be rejected with this)", preload, d.error);
      else spdlog::info("master: preloaded {}", preload);
    }
    for (int i = 0; i < 1024; ++i) {
      auto r = vrc::net::receive(router, true);
      if (!r) break;
      core.handle(vrc::net::monotonic_now(), r->peer, std::move(r->message), r->key);
      for (auto& o : core.take_outbox()) vrc::net::send_routed(router, o.peer, o.msg);
    }
    core.tick(vrc::net::monotonic_now());
  }
  spdlog::info("master: stopping; refused {} undecodable messages and {} that failed its checks",
               vrc::net::undecodable_messages(), core.rejected());
  return 0;
}
