// A deterministic multi-node harness: the real master and slave state
// machines, no sockets, a virtual clock. Slaves compute at a fixed rate of
// cost units per second; every message takes a latency (plus optional
// jitter, which reorders them) and travels encoded and decoded through the
// real codec. The client is `vrc orbit`'s own core (client/orbit_client.h),
// which heartbeats until told to fall silent. A step cap guarantees the run ends.
// For bench/scale it can also model what the daemons spend besides rays:
// with a CPU clock, each node is busy for the CPU time its handling of a
// message or a timer really took (the master too, which then serialises what
// reaches it), a slave runs rounds for a slice before it takes its mail, and
// all of the master's traffic may share one link.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "client/orbit_client.h"
#include "master/master_core.h"
#include "proto/codec.h"
#include "slave/slave_core.h"

namespace vrc::test {

// A master's loader that always has this one volume.
inline master::VolumeLoader loader_of(std::shared_ptr<const BrickedVolume> v) {
  return [v](const master::DatasetRequest&) { return v; };
}

struct SimOptions {
  double latency_s = 0.002;
  double jitter_s = 0.0;  // uniform extra delay: reorders messages
  // Each link carries this many bytes a second: a message arrives after the
  // ones ahead of it on its link have, plus its own size's worth.
  double link_bytes_per_s = std::numeric_limits<double>::infinity();
  double rate = 2e6;  // cost units per second per slave
  std::uint32_t processes = 40;
  std::uint32_t minimum_cooperate_limit = 10;
  std::uint32_t budget = 256;
  std::uint32_t max_forwards = slave::SlaveOptions{}.max_forwards;
  std::vector<double> slowdown;  // per slave: divides its rate (1: normal)
  std::uint64_t seed = 1;
  std::uint64_t step_cap = 20'000'000;
  double time_cap_s = 600.0;  // virtual seconds
  // A slave that stops dead at a moment (as under SIGKILL), or pauses (SIGSTOP) until resume_s.
  int stop_slave = -1;
  double stop_at_s = 0.0;
  double resume_at_s = std::numeric_limits<double>::infinity();
  // A slave that heartbeats and answers but never runs a ray (a wedged or lying one).
  int idle_slave = -1;
  // Each message between nodes is lost, or delivered twice, with these
  // chances (drawn from the seed); the client's link to the master is spared.
  double loss = 0.0, duplicate = 0.0;
  PixelPacking pack_pixels = kDefaultPixelPacking;  // MasterOptions::pack_pixels
  master::Split split = master::Split::Cost;        // MasterOptions::split
  bool help_any_slave = false;                      // MasterOptions::help_any_slave
  bool redirect_requests = true;                    // MasterOptions::redirect_requests
  std::uint64_t deal_window_bytes = master::MasterOptions{}.deal_window_bytes;
  // A slave runs rounds until this much of its time has passed (the daemon's
  // poll slice) before it takes its mail; 0: one round.
  double slice_s = 0.0;
  // Everything into the master shares one link of this many bytes a second,
  // and everything out of it another (its network card), besides each pair's:
  // the client's too, which is then on a host of its own and gets the
  // master's messages over the link.
  double master_link_bytes_per_s = std::numeric_limits<double>::infinity();
  // If set, a thread's CPU clock: the nodes are charged what their message
  // handling and timers take (set-up, assembly, encoding), measured.
  std::function<double()> cpu_clock;
  // False: the master's handling takes no time (with a CPU clock, the slaves'
  // still does): bench/scale's bound for a master that costs nothing.
  bool charge_master = true;
  // False: frames keep a frame's statistics but not its pixels, which
  // on_frame sees. A run that kept every frame's pixels grew the heap by a
  // frame's bytes or more a frame, and the fresh pages the master touched
  // next were charged to it (at 2048 x 2048, 5 ms of its 6.4 ms for a
  // delivery's weights when the master sent the pixels), where a daemon
  // reuses its memory.
  bool keep_pixels = true;
};

class ClusterSim {
 public:
  ClusterSim(int slaves, SimOptions opt, master::VolumeLoader loader) : opt_(std::move(opt)) {
    master::MasterOptions mo;
    mo.processes = opt_.processes;
    mo.minimum_cooperate_limit = opt_.minimum_cooperate_limit;
    mo.pack_pixels = opt_.pack_pixels;
    mo.split = opt_.split;
    mo.help_any_slave = opt_.help_any_slave;
    mo.redirect_requests = opt_.redirect_requests;
    mo.deal_window_bytes = opt_.deal_window_bytes;
    for (int i = 0; i < slaves; ++i) mo.slave_order.push_back("s" + std::to_string(i));
    master_options_ = mo;
    loader_ = loader;
    master_ = std::make_unique<master::MasterCore>(mo, std::move(loader));
    rng_.seed(opt_.seed);
    for (int i = 0; i < slaves; ++i) add_slave("s" + std::to_string(i));
  }

  // Starts a slave (one the config need not list) that says hello now.
  void add_slave(const std::string& name) {
    nodes_.push_back({std::make_unique<slave::SlaveCore>(slave_options(name)), now_});
    nodes_.back().core->start(now_);
    route_slave(static_cast<int>(nodes_.size()) - 1, now_);
  }

  // Waits for every slave to register, then submits the job as `vrc orbit` would (a client core a job).
  void submit(const proto::SubmitJob& job) {
    run([](ClusterSim& s) { return s.master().order().size() == s.nodes_.size(); });
    client_ = std::make_unique<cli::OrbitClient>(job, cli::OrbitClientOptions{});
    client_->start(now_);
    route_client(now_);
  }
  // A fresh job from the start: submits it and runs it to its end. True if it completed.
  bool run_job(const proto::SubmitJob& job) {
    done_ = failed_ = false;
    frames.clear();
    submit(job);
    return run() && done_;
  }
  // The client asks the master to cancel the job (as `vrc orbit` does on Ctrl-C).
  void cancel() {
    client_->cancel();
    route_client(now_);
  }
  // The client stops heartbeating (killed, or its host gone).
  bool client_silent = false;

  // Slave i's process is killed and started again at once: same name, same
  // endpoint, no state. Mail already on its way reaches the new process.
  void restart_slave(int i) {
    auto& n = nodes_[static_cast<std::size_t>(i)];
    n.core = std::make_unique<slave::SlaveCore>(slave_options(n.core->name()));
    n.free_at = now_;
    n.core->start(now_);
    route_slave(i, now_);
  }
  // Slave i stops cleanly: it says goodbye and is gone for good.
  void leave_slave(int i) {
    nodes_[static_cast<std::size_t>(i)].core->leave(now_);
    route_slave(i, now_);
    opt_.stop_slave = i;
    opt_.stop_at_s = now_;
    opt_.resume_at_s = std::numeric_limits<double>::infinity();
  }
  // `vrc status` now, answered by the master at once.
  proto::StatusReport status() {
    master_->handle(now_, "status", proto::StatusRequest{});
    route_master(now_);
    return status_report_;
  }

  // Runs until nothing is left to do or `until(this)` holds; false if the step cap was hit.
  bool run(const std::function<bool(ClusterSim&)>& until = nullptr) {
    for (std::uint64_t steps = 0; steps < opt_.step_cap; ++steps) {
      if (until && until(*this)) return true;
      // The next event: a delivery, a slave free to run a round, or a timer.
      double t = std::max(master_->next_wakeup(), master_free_at_);
      if (!queue_.empty()) t = std::min(t, queue_.top().at);
      for (std::size_t i = 0; i < nodes_.size(); ++i) {
        auto& n = nodes_[i];
        if (stopped(i)) continue;
        t = std::min(t, std::max(n.wake, n.free_at));  // a busy slave ticks when its round ends
        if (n.can_run && static_cast<int>(i) != opt_.idle_slave) t = std::min(t, std::max(n.free_at, now_));
      }
      if (client_ && !client_silent) t = std::min(t, client_->next_wakeup());
      if (job_finished()) return true;
      if (t > opt_.time_cap_s) return false;
      now_ = std::max(now_, t);
      step();
    }
    return false;
  }

  bool job_finished() const { return done_ || failed_; }
  // Sees every message as it goes on the wire: its destination (-1 the
  // master, else a slave's index), its sender's name and its bytes.
  std::function<void(int dest, const std::string& from, const std::string& bytes)> on_post;
  // Messages for which this holds are lost on the wire (after on_post saw them).
  std::function<bool(int dest, const std::string& from, const proto::Message& m)> lose;
  // Sees every message the master sends the client, before the client core does.
  std::function<void(const proto::Message& m)> on_to_client;
  // Sees every frame the client put together, pixels and all.
  std::function<void(const cli::DeliveredFrame&)> on_frame;
  // Sees every message as it is handed to its destination, before it is handled.
  std::function<void(int dest, const std::string& from, const proto::Message& m)> on_deliver;
  SimOptions& options() { return opt_; }
  // A message from `from` (a slave's name, "client", or any connection) to
  // `dest` (-1 the master, else a slave's index) sent now, or `later_s`
  // from now (as a slave posts what a round made at the round's end), as a
  // peer that lies would send it.
  void inject(int dest, const std::string& from, const proto::Message& m, double later_s = 0) {
    post(now_ + later_s, dest, from, m);
  }
  // A new master process in the old one's place: it knows no slave and no job.
  void restart_master() { master_ = std::make_unique<master::MasterCore>(master_options_, loader_); }
  double now() const { return now_; }
  // The master's time busy handling messages and timers (with a CPU clock),
  // in all and by what it handled (a message's name, or "timers").
  double master_busy_s() const { return master_busy_s_; }
  const std::map<std::string, double>& master_busy_by() const { return master_busy_by_; }
  master::MasterCore& master() { return *master_; }
  slave::SlaveCore& slave(int i) { return *nodes_[static_cast<std::size_t>(i)].core; }
  int slaves() const { return static_cast<int>(nodes_.size()); }

  std::vector<cli::DeliveredFrame> frames;
  // What the master sent the client, but the results it relayed (their pixels are in frames).
  std::vector<proto::Message> to_client;
  std::map<std::string, int> sent_by_type;  // message name -> count
  bool done_ = false, failed_ = false;

 private:
  static constexpr int kMasterNode = -1, kClientNode = -2;
  slave::SlaveOptions slave_options(const std::string& name) const {
    slave::SlaveOptions so;
    so.name = name;
    so.endpoint = "tcp://" + name + ":1";  // never connected to, but of a form the master accepts
    so.budget = opt_.budget;
    so.max_forwards = opt_.max_forwards;
    return so;
  }
  struct Pending {
    double at;
    std::uint64_t seq;
    int dest;
    std::string from;
    std::string bytes;
    // Not yet on the wire: it leaves its sender at `at` after `delay`, and
    // takes its place on the links then (see post()).
    bool departing = false;
    double delay = 0;
    bool operator>(const Pending& o) const { return at != o.at ? at > o.at : seq > o.seq; }
  };
  struct Node {
    std::unique_ptr<slave::SlaveCore> core;
    double free_at;
    // The core's next_wakeup() and runnable(), as of its last change: only
    // the sim changes a core, and route_slave() follows every change, so the
    // scans of all nodes at every step read these instead of asking each core.
    double wake = 0;
    bool can_run = false;
  };

  void post(double at, int dest, std::string from, const proto::Message& m) {
    if (dest != kClientNode) sent_by_type[proto::message_name(m)]++;
    double delay = opt_.latency_s;
    if (opt_.jitter_s > 0) delay += std::uniform_real_distribution<double>(0.0, opt_.jitter_s)(rng_);
    // One link is one TCP connection, first in first out; only messages on
    // different links overtake each other.
    std::string bytes = proto::encode(m);
    // The master's messages to the client (to_client_now() counts and shows
    // them as they arrive) are spared, as the client's to the master are.
    const bool client_link = from == "client" || dest == kClientNode;
    if (on_post && dest != kClientNode) on_post(dest, from, bytes);
    if (lose && !client_link && lose(dest, from, m)) return;
    std::uniform_real_distribution<double> chance(0.0, 1.0);
    if (!client_link && opt_.loss > 0 && chance(rng_) < opt_.loss) return;
    const int copies = !client_link && opt_.duplicate > 0 && chance(rng_) < opt_.duplicate ? 2 : 1;
    for (int c = 0; c < copies; ++c) {
      // The master's inbound link is shared by every sender, one message after
      // another in the order they are sent. A slave's round is simulated at
      // once and posts what it made at the round's end, which may lie
      // milliseconds ahead of what other slaves post after it: such a message
      // takes its place on the link when the clock reaches its sending time,
      // not before messages sent earlier. (Taking it at once left the link
      // idle for up to 10 ms of a 35 ms frame at 64 slaves, 2048x2048.)
      if (dest == kMasterNode && !std::isinf(opt_.master_link_bytes_per_s) && at > now_)
        queue_.push({at, seq_++, dest, from, bytes, true, delay});
      else enter_links(at, delay, dest, from, bytes);
    }
  }
  // A message leaves its sender at `at` onto its links and the queue of arrivals.
  void enter_links(double at, double delay, int dest, const std::string& from, const std::string& bytes) {
    double& last = link_last_[{from, dest}];
    // The master's own link, in or out, carries all of its traffic, one message after another.
    double* shared = std::isinf(opt_.master_link_bytes_per_s) ? nullptr
                     : dest == kMasterNode                    ? &master_in_last_
                     : from == "master"                       ? &master_out_last_
                                                              : nullptr;
    const double size = static_cast<double>(bytes.size());
    last = std::max(last, at + delay) + size / opt_.link_bytes_per_s;
    if (shared) last = std::max(last, *shared = std::max(*shared, at + delay) + size / opt_.master_link_bytes_per_s);
    queue_.push({last, seq_++, dest, from, bytes});
  }

  int node_of_slave_id(proto::SlaveId id) {
    // Ids change only when a slave registers again: the cache is checked, and rebuilt on a miss.
    const auto is = [&](int i) {
      const auto& c = *nodes_[static_cast<std::size_t>(i)].core;
      return c.registered() && c.id() == id;
    };
    if (const auto it = node_of_id_.find(id); it != node_of_id_.end() && is(it->second)) return it->second;
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (is(static_cast<int>(i))) return node_of_id_[id] = static_cast<int>(i);
    return kClientNode - 1;  // nowhere: the message is lost
  }
  int node_named(const std::string& name) {
    if (const auto it = node_of_name_.find(name);
        it != node_of_name_.end() && nodes_[static_cast<std::size_t>(it->second)].core->name() == name)
      return it->second;
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (nodes_[i].core->name() == name) return node_of_name_[name] = static_cast<int>(i);
    return -1;
  }
  // Ticks a node, charged only if one of its timers is due: an idle tick
  // does nothing, and reading a thread's CPU clock is a system call, which
  // at every step for every node would cost the bench more than the rays.
  template <class Core>
  double tick_charged(Core& core, double wakeup) {
    if (wakeup > now_) {
      core.tick(now_);
      return 0.0;
    }
    return charged([&] { core.tick(now_); });
  }
  // Runs f, and returns the CPU time it took if a clock is set (else 0).
  template <class F>
  double charged(F&& f) {
    if (!opt_.cpu_clock) {
      f();
      return 0.0;
    }
    const double t0 = opt_.cpu_clock();
    f();
    return opt_.cpu_clock() - t0;
  }

  void route_slave(int i, double at) {
    auto& n = nodes_[static_cast<std::size_t>(i)];
    for (auto& s : n.core->take_outbox()) {
      const int dest = s.to == proto::kMaster ? kMasterNode : node_of_slave_id(s.to);
      if (dest >= kMasterNode) post(at, dest, n.core->name(), s.msg);
    }
    refresh(n);
  }
  static void refresh(Node& n) {
    n.wake = n.core->next_wakeup();
    n.can_run = n.core->runnable();
  }

  void route_master(double at) {
    for (auto& o : master_->take_outbox()) {
      if (o.peer == "status") {
        status_report_ = std::get<proto::StatusReport>(o.msg);
        continue;
      }
      if (o.peer == "client") {
        // With the master's link bounded, what it sends the client crosses
        // it too, as to a client on another host; else it arrives at once.
        if (std::isinf(opt_.master_link_bytes_per_s)) to_client_now(at, std::move(o.msg));
        else post(at, kClientNode, "master", o.msg);
        continue;
      }
      if (const int i = node_named(o.peer); i >= 0) post(at, i, "master", o.msg);
    }
  }
  void to_client_now(double at, proto::Message m) {
    sent_by_type[proto::message_name(m)]++;
    if (std::holds_alternative<proto::JobDone>(m)) done_ = true;
    if (std::holds_alternative<proto::JobFailed>(m) || std::holds_alternative<proto::JobRejected>(m)) failed_ = true;
    if (on_to_client) on_to_client(m);
    if (!std::holds_alternative<proto::ComputationResult>(m)) to_client.push_back(m);
    if (client_) {
      client_->handle(at, std::move(m));
      route_client(at);
    }
  }

  // What the client core sends goes to the master; the frames it hands out
  // (inflated, as `vrc orbit` writes them) are the run's.
  void route_client(double at) {
    for (auto& m : client_->take_outbox()) post(at, kMasterNode, "client", m);
    for (auto& ev : client_->take_events()) {
      if (auto* f = std::get_if<cli::OrbitClient::Frame>(&ev)) {
        if (on_frame) on_frame(f->frame);
        if (!opt_.keep_pixels) f->frame.colors = {}, f->frame.weights = {};
        frames.push_back(std::move(f->frame));
      }
      if (std::holds_alternative<cli::OrbitClient::Failed>(ev)) failed_ = true;
    }
  }

  bool stopped(std::size_t i) const {
    return static_cast<int>(i) == opt_.stop_slave && now_ >= opt_.stop_at_s && now_ < opt_.resume_at_s;
  }

  void step() {
    if (client_ && !client_silent && now_ >= client_->next_wakeup()) {
      client_->tick(now_);
      route_client(now_);
    }
    // A stopped slave's mail waits (SIGSTOP) or is lost for good (SIGKILL: it never resumes).
    if (opt_.stop_slave >= 0 && now_ >= opt_.stop_at_s && now_ < opt_.resume_at_s)
      nodes_[static_cast<std::size_t>(opt_.stop_slave)].free_at =
          std::max(nodes_[static_cast<std::size_t>(opt_.stop_slave)].free_at, opt_.resume_at_s);
    // Deliver what is due; a busy slave takes its mail when its round ends.
    while (!queue_.empty() && queue_.top().at <= now_) {
      Pending p = queue_.top();
      queue_.pop();
      if (p.departing) {
        enter_links(p.at, p.delay, p.dest, p.from, p.bytes);
        continue;
      }
      if (p.dest == kClientNode) {  // the client has a host of its own: nothing to charge
        auto decoded = proto::decode(p.bytes);
        if (!decoded.message) throw std::runtime_error("sim: undecodable message: " + decoded.error);
        to_client_now(now_, std::move(*decoded.message));
        continue;
      }
      double& free_at = p.dest == kMasterNode ? master_free_at_ : nodes_[static_cast<std::size_t>(p.dest)].free_at;
      if (free_at > now_) {  // busy: it takes its mail when done
        p.at = free_at;
        p.seq = seq_++;
        queue_.push(std::move(p));
        continue;
      }
      std::optional<proto::Message> m;
      double took = charged([&] {
        auto decoded = proto::decode(p.bytes);
        if (!decoded.message) throw std::runtime_error("sim: undecodable message: " + decoded.error);
        m = std::move(decoded.message);
      });
      if (on_deliver) on_deliver(p.dest, p.from, *m);
      if (p.dest == kMasterNode) {
        if (!opt_.charge_master) took = 0;
        master_busy_by_["decoding"] += took;
        const char* name = proto::message_name(*m);
        double handled = charged([&] { master_->handle(now_, p.from, std::move(*m)); });
        if (!opt_.charge_master) handled = 0;
        took += handled;
        master_free_at_ = now_ + took;
        master_busy_s_ += took;
        master_busy_by_[name] += handled;
        route_master(master_free_at_);
      } else {
        auto& n = nodes_[static_cast<std::size_t>(p.dest)];
        // A neighbour's connection carries its name as the routing id, as the daemons' do.
        took += charged([&] {
          if (p.from == "master") n.core->handle(now_, std::move(*m), slave::Link::Master);
          else n.core->handle(now_, std::move(*m), slave::Link::Neighbour, {p.from, ""});
        });
        n.free_at = now_ + took;
        route_slave(p.dest, n.free_at);
      }
    }
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      auto& n = nodes_[i];
      if (n.free_at > now_ || stopped(i)) continue;
      // Nothing due and nothing to run: the daemon would sit in its poll (a
      // tick now would do nothing).
      if (n.wake > now_ && !n.can_run) continue;
      n.free_at = now_ + tick_charged(*n.core, n.wake);
      refresh(n);
      if (n.can_run && static_cast<int>(i) != opt_.idle_slave) {
        // Rounds for a slice, as the daemon runs them between polls; what they send leaves as it is made.
        const double slow = i < opt_.slowdown.size() ? opt_.slowdown[i] : 1.0;
        const double start = n.free_at;
        do {
          const std::uint64_t spent = n.core->run_round(n.free_at);
          const double took = (static_cast<double>(spent) + 1.0) * slow / opt_.rate;
          n.core->add_busy_time(took, took);  // a simulated slave has its core to itself
          n.free_at += took;
          route_slave(static_cast<int>(i), n.free_at);
        } while (n.can_run && n.free_at - start < opt_.slice_s);
      } else {
        route_slave(static_cast<int>(i), n.free_at);
      }
    }
    if (master_free_at_ <= now_) {
      double took = tick_charged(*master_, master_->next_wakeup());
      if (!opt_.charge_master) took = 0;
      master_free_at_ = now_ + took;
      master_busy_s_ += took;
      master_busy_by_["timers"] += took;
      route_master(master_free_at_);
    }
  }

  SimOptions opt_;
  master::MasterOptions master_options_;
  master::VolumeLoader loader_;
  std::unique_ptr<master::MasterCore> master_;
  std::vector<Node> nodes_;
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> queue_;
  std::map<std::pair<std::string, int>, double> link_last_;
  double master_in_last_ = 0, master_out_last_ = 0;
  double master_free_at_ = 0, master_busy_s_ = 0;
  std::map<std::string, double> master_busy_by_;
  std::map<proto::SlaveId, int> node_of_id_;
  std::map<std::string, int> node_of_name_;
  std::uint64_t seq_ = 0;
  double now_ = 0;
  std::unique_ptr<cli::OrbitClient> client_;  // the job's, from its submit
  proto::StatusReport status_report_;
  std::mt19937_64 rng_;
};

}  // namespace vrc::test
