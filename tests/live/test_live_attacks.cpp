// The trust issue's attacks against real daemons on loopback: peers that
// speak the protocol and lie, and floods meant to take memory. Each attack
// must fail: the orbit that runs meanwhile completes with every frame
// byte-identical to `vrc render`, the daemons count and log what they
// refused, and their peak memory (VmHWM) grows by less than a stated bound.
// The simulated cluster (test_lying_peers.cpp) runs the same attacks over
// many seeds; this proves the daemons' wiring: routing ids, sockets, limits.
#include <doctest/doctest.h>

#include <atomic>
#include <csignal>
#include <fstream>
#include <functional>
#include <thread>
#include <zmq.hpp>

#include "master/job_checks.h"
#include "proto/codec.h"
#include "tests/support/integration_orbit.h"

using namespace vrc;
using namespace vrc::test;

namespace {

// Peak resident memory of a process, from /proc: VmHWM, in MiB.
double peak_mib(int pid) {
  std::ifstream in(fmt::format("/proc/{}/status", pid));
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1;
}

int count(const std::string& text, const std::string& part) {
  int n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

struct LiveCluster {
  ScratchDir run{"integration-attacks"};
  std::string master_ep = fmt::format("tcp://127.0.0.1:{}", unused_port());
  std::vector<std::string> slave_eps{fmt::format("tcp://127.0.0.1:{}", unused_port()),
                                     fmt::format("tcp://127.0.0.1:{}", unused_port())};
  std::unique_ptr<Background> master, slave1, slave2;
  std::vector<std::unique_ptr<Background>> more;  // atk-3, ...

  explicit LiveCluster(const std::string& limits = "", int slaves = 2) {
    for (int k = 2; k < slaves; ++k) slave_eps.push_back(fmt::format("tcp://127.0.0.1:{}", unused_port()));
    std::ofstream cfg(run.file("cluster.toml"));
    cfg << fmt::format("[master]\nendpoint = \"{}\"\ndata_root = \"{}\"\nheartbeat_ms = 300\nliveness = 3\n", master_ep,
                       std::filesystem::path(phantom_path()).parent_path().string());
    if (!limits.empty()) cfg << "[limits]\n" << limits << "\n";
    for (std::size_t k = 0; k < slave_eps.size(); ++k)
      cfg << fmt::format("[[slaves]]\nname = \"atk-{}\"\nendpoint = \"{}\"\n", k + 1, slave_eps[k]);
    cfg.close();
    master = std::make_unique<Background>(
        std::vector<std::string>{VRC_MASTER_BIN, "--config", run.file("cluster.toml")}, run.file("master.log"));
    REQUIRE_MESSAGE(master->wait_for_output("listening", 10), master->output());
    slave1 = start_slave("atk-1");
    slave2 = start_slave("atk-2");
    for (std::size_t k = 2; k < slave_eps.size(); ++k) more.push_back(start_slave(fmt::format("atk-{}", k + 1)));
    REQUIRE_MESSAGE(slave1->wait_for_output("registered", 10), slave1->output());
    REQUIRE_MESSAGE(slave2->wait_for_output("registered", 10), slave2->output());
    for (auto& s : more) REQUIRE_MESSAGE(s->wait_for_output("registered", 10), s->output());
  }
  // Waits until the master's log has `n` lines with `text`.
  bool wait_master(const std::string& text, int n, double timeout_s) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (count(master->output(), text) >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  std::unique_ptr<Background> start_slave(const std::string& name) {
    return std::make_unique<Background>(
        std::vector<std::string>{VRC_SLAVE_BIN, "--config", run.file("cluster.toml"), "--name", name},
        run.file(name + ".log"));
  }
  // A 4-frame orbit, checked frame by frame against vrc render.
  void orbit_is_identical(const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"orbit",       "phantom.nrrd",
                                  "--tf",        kTf,
                                  "--size",      kSize,
                                  "--elevation", fmt::format("{}", kElevation),
                                  "--frames",    "4",
                                  "--step-deg",  "5",
                                  "--master",    master_ep,
                                  "--timeout",   "40",
                                  "--out",       run.file(out)};
    args.insert(args.end(), extra.begin(), extra.end());
    const ProcessResult r = run_vrc(args, 120);
    REQUIRE_MESSAGE(r.exit_code == 0, (describe(r) + "\n--- master\n" + master->output()));
    for (int f = 0; f < 4; ++f) {
      const std::string frame = run.file(fmt::format("{}/frame_{:04d}.png", out, f + 1));
      CHECK_MESSAGE(file_bytes(frame) == reference_png(5.0 * f), frame);
    }
  }
  ~LiveCluster() {
    for (auto* d : {&master, &slave1, &slave2})
      if (*d && !(*d)->poll_ended()) (*d)->signal_and_wait(SIGTERM, 10);
    for (auto& d : more)
      if (d && !d->poll_ended()) d->signal_and_wait(SIGTERM, 10);
  }
};

// A peer in a thread of its own: connects a DEALER and runs `body` until told to stop.
class Peer {
 public:
  // `linger_ms`: how long what it sent may still take to leave when it stops.
  Peer(const std::string& endpoint, const std::string& routing_id,
       std::function<void(zmq::socket_t&, const std::atomic<bool>&)> body, int linger_ms = 0)
      : sock_(ctx_, zmq::socket_type::dealer) {
    sock_.set(zmq::sockopt::linger, linger_ms);
    if (!routing_id.empty()) sock_.set(zmq::sockopt::routing_id, routing_id);
    sock_.connect(endpoint);
    thread_ = std::thread([this, body = std::move(body)] { body(sock_, stop_); });
  }
  ~Peer() {
    stop_ = true;
    thread_.join();
  }

 private:
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::optional<proto::Message> receive(zmq::socket_t& s, int timeout_ms) {
  zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
  if (zmq::poll(&item, 1, std::chrono::milliseconds(timeout_ms)) <= 0) return std::nullopt;
  zmq::message_t m;
  if (!s.recv(m, zmq::recv_flags::dontwait)) return std::nullopt;
  auto d = proto::decode(std::string_view(static_cast<const char*>(m.data()), m.size()));
  return d.message;
}

void send(zmq::socket_t& s, const proto::Message& m) {
  const std::string bytes = proto::encode(m);
  s.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
}

// A peer that says Hello as slave `name` and answers each frame it is given
// with red for every pixel but its own, three times (the master's limit of
// lies), or, with `lie` false, heartbeats and never computes a pixel.
std::function<void(zmq::socket_t&, const std::atomic<bool>&)> lying_slave(std::atomic<int>& lies, bool lie = true,
                                                                          std::string name = "liar") {
  return [&lies, lie, name](zmq::socket_t& s, const std::atomic<bool>& stop) {
    send(s, proto::Hello{name, fmt::format("tcp://127.0.0.1:{}", unused_port()), 4});
    proto::SlaveId me = 0;
    std::uint32_t pixels = 0;
    while (!stop) {
      auto m = receive(s, 100);
      send(s, proto::Heartbeat{});
      if (!m) continue;
      if (const auto* w = std::get_if<proto::Welcome>(&*m)) me = w->id;
      if (const auto* j = std::get_if<proto::JobSetup>(&*m)) pixels = j->width * j->height;
      const auto* nc = std::get_if<proto::NewComputation>(&*m);
      if (!nc || pixels == 0 || !lie) continue;
      // Every pixel but its own, red (8-bit RGB), three times: the master's limit of lies.
      std::vector<proto::PixelRange> others;
      if (nc->assigned.first > 0) others.push_back({0, nc->assigned.first});
      const std::uint32_t end = nc->assigned.first + nc->assigned.count;
      if (end < pixels) others.push_back({end, pixels - end});
      std::uint32_t n = 0;
      for (const auto& r : others) n += r.count;
      std::vector<char> red;
      for (std::uint32_t i = 0; i < n; ++i) red.insert(red.end(), {'\xff', 0, 0});
      for (int k = 0; k < 3; ++k) {
        send(s,
             proto::ComputationResult{nc->job, nc->frame, me, others, red, 4, std::vector<char>(n * 4, 1), nc->issue});
        ++lies;
      }
    }
  };
}

}  // namespace

TEST_CASE(
    "a peer that says Hello and sends red for every pixel but its own is refused, dropped, and changes no pixel") {
  LiveCluster c;
  std::atomic<int> lies{0};
  Peer liar(c.master_ep, "liar", lying_slave(lies));
  REQUIRE_MESSAGE(c.master->wait_for_output("slave liar", 10), c.master->output());
  c.orbit_is_identical("out");
  CHECK(lies >= 3);
  const std::string log = c.master->output();
  CHECK_MESSAGE(log.find("slave liar (3) dropped from the job: 3 results with pixels not its own") != std::string::npos,
                log);
  CHECK(log.find("not_responsible") != std::string::npos);
}

TEST_CASE(
    "a peer that heartbeats but never computes holds a frame up by the progress deadline, twice, then is dropped") {
  LiveCluster c;
  std::atomic<int> unused{0};
  Peer idler(c.master_ep, "idler", lying_slave(unused, false, "idler"));
  REQUIRE_MESSAGE(c.master->wait_for_output("slave idler", 10), c.master->output());
  const auto t0 = std::chrono::steady_clock::now();
  c.orbit_is_identical("out");
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string log = c.master->output();
  CHECK_MESSAGE(log.find("slave idler (3) made no progress for") != std::string::npos, log);
  CHECK_MESSAGE(log.find("slave idler (3) dropped from the job: no progress for") != std::string::npos, log);
  MESSAGE(fmt::format("an idle slave: the 4-frame orbit took {:.1f} s (two progress deadlines of 6 s)", took));
  CHECK(took < 2 * 6.0 + 10);
}

TEST_CASE("help offers from a stranger, or naming another slave, are refused by the slave; the orbit is untouched") {
  LiveCluster c;
  std::atomic<int> sent{0};
  // At slave atk-1's inbox, as a stranger and as if from atk-2 (id 2): the
  // spoofed offer that used to take half a slave's pixels into nowhere.
  Peer spoofer(c.slave_eps[0], "", [&](zmq::socket_t& s, const std::atomic<bool>& stop) {
    while (!stop) {
      for (std::uint32_t frame = 1; frame <= 4; ++frame) send(s, proto::HelpOffer{1, frame, 2, 0});
      sent += 4;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  c.orbit_is_identical("out");
  CHECK(sent > 0);
  const std::string log = c.slave1->output();
  CHECK_MESSAGE(log.find("HelpOffer from a connection") != std::string::npos, log);
  CHECK(log.find("unknown_sender") != std::string::npos);
}

TEST_CASE("floods meant to take memory: oversized and near-limit messages to the master, requests for lost slaves") {
  LiveCluster c;
  const double master_before = peak_mib(c.master->pid()), slave_before = peak_mib(c.slave1->pid());
  const std::uint64_t inbound = master::master_inbound_bytes(Limits{});
  {
    // Eight connections that never said Hello: each sends messages of 200
    // MiB (refused by libzmq at their header) and of just under the
    // master's inbound limit (read, and refused as undecodable).
    std::vector<std::unique_ptr<Peer>> flood;
    for (int i = 0; i < 8; ++i)
      flood.push_back(std::make_unique<Peer>(
          c.master_ep, "",
          [&](zmq::socket_t& s, const std::atomic<bool>&) {
            const std::string near(inbound - 1024, '\x93');
            for (int k = 0; k < 16; ++k) s.send(zmq::buffer(near), zmq::send_flags::none);
            s.send(zmq::buffer(std::string(std::size_t{200} << 20, '\x93')), zmq::send_flags::none);
          },
          10000));
    // 20000 brick requests, for a slave that does not exist, at a slave's inbox.
    flood.push_back(std::make_unique<Peer>(
        c.slave_eps[0], "atk-2",
        [&](zmq::socket_t& s, const std::atomic<bool>&) {
          for (int k = 0; k < 20000; ++k) send(s, proto::VoxelRequest{1, 1, 0, 0, 0, 99, 2});
        },
        10000));
  }  // the peers' threads have sent everything
  std::this_thread::sleep_for(std::chrono::seconds(2));
  c.orbit_is_identical("out");
  const double master_growth = peak_mib(c.master->pid()) - master_before;
  const double slave_growth = peak_mib(c.slave1->pid()) - slave_before;
  MESSAGE(
      fmt::format("peak memory grew by {:.1f} MiB at the master and {:.1f} MiB at the slave (inbound limit {:.1f} MiB)",
                  master_growth, slave_growth, inbound / 1048576.0));
  // The bound: eight connections' near-limit messages in the master's queues
  // at once, 64 a connection, is far more than it can hold at once as it reads them.
  CHECK(master_growth < 128);
  CHECK(slave_growth < 64);
}

TEST_CASE("a job whose brick size would make too many bricks is refused before any is built") {
  LiveCluster c("max_bricks = 20000");
  const double before = peak_mib(c.master->pid());
  const ProcessResult r = run_vrc({"orbit", "phantom.nrrd", "--tf", kTf, "--size", kSize, "--frames", "2",
                                   "--brick-size", "1", "--master", c.master_ep, "--out", c.run.file("tiny")},
                                  60);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK_MESSAGE(
      r.err.find("in bricks of 1 cells makes more than 20000 bricks (limits.max_bricks)") != std::string::npos, r.err);
  CHECK(peak_mib(c.master->pid()) - before < 16);
  c.orbit_is_identical("out");
}

TEST_CASE("live chaos: a slave paused, one killed and restarted, a liar and spoofed offers, during one orbit") {
  LiveCluster c("", 3);
  // Frames slow enough (a fine step, no early termination) that each event lands mid-orbit.
  const std::vector<std::string> flags{"--tf",   kTf,    "--size", kSize, "--elevation", fmt::format("{}", kElevation),
                                       "--step", "0.01", "--ert",  "1"};
  constexpr int kFrames = 24;
  std::vector<std::string> args{VRC_BIN,      "orbit", "phantom.nrrd",     "--frames",  std::to_string(kFrames),
                                "--step-deg", "5",     "--master",         c.master_ep, "--timeout",
                                "60",         "--out", c.run.file("chaos")};
  args.insert(args.end(), flags.begin(), flags.end());
  Peer spoofer(c.slave_eps[1], "", [&](zmq::socket_t& s, const std::atomic<bool>& stop) {
    for (std::uint32_t frame = 1; !stop; frame = frame % kFrames + 1) {
      send(s, proto::HelpOffer{1, frame, 1, 0});
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::atomic<int> lies{0};
  Peer liar(c.master_ep, "liar", lying_slave(lies));
  REQUIRE_MESSAGE(c.wait_master("slave liar", 1, 10), c.master->output());
  Background orbit(args, c.run.file("chaos.log"));
  REQUIRE_MESSAGE(c.wait_master("delivered", 3, 60), c.master->output());
  ::kill(c.slave2->pid(), SIGSTOP);
  REQUIRE_MESSAGE(c.wait_master("delivered", 6, 60), c.master->output());
  ::kill(c.slave2->pid(), SIGCONT);
  REQUIRE_MESSAGE(c.wait_master("delivered", 9, 60), c.master->output());
  c.more[0]->signal_and_wait(SIGKILL, 10);
  c.more[0] = c.start_slave("atk-3");
  REQUIRE_MESSAGE(c.wait_master("delivered", 12, 60), c.master->output());
  ::kill(c.slave1->pid(), SIGSTOP);  // a short pause: back before it is lost
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ::kill(c.slave1->pid(), SIGCONT);
  const ProcessResult r = orbit.signal_and_wait(0, 120);
  REQUIRE_MESSAGE(r.exit_code == 0, (describe(r) + "\n--- master\n" + c.master->output()));
  int identical = 0;
  double worst = 0;
  const auto stats = [&] {
    const std::vector<char> bytes = file_bytes(c.run.file("chaos/stats.json"));
    return nlohmann::json::parse(bytes.begin(), bytes.end());
  }();
  for (const auto& f : stats["frames"]) worst = std::max(worst, f["wall_s"].get<double>());
  for (int f = 0; f < kFrames; ++f) {
    std::vector<std::string> ref = flags;
    ref.insert(ref.end(), {"--azimuth", fmt::format("{}", 5.0 * f)});
    identical +=
        file_bytes(c.run.file(fmt::format("chaos/frame_{:04d}.png", f + 1))) == reference_png(phantom_path(), ref);
  }
  MESSAGE(
      fmt::format("live chaos: {} of {} frames delivered, {} byte-identical, worst frame {:.2f} s; peak memory "
                  "master {:.0f} MiB, slaves {:.0f}, {:.0f}, {:.0f} MiB",
                  stats["frames"].size(), kFrames, identical, worst, peak_mib(c.master->pid()),
                  peak_mib(c.slave1->pid()), peak_mib(c.slave2->pid()), peak_mib(c.more[0]->pid())));
  CHECK(identical == kFrames);
  CHECK(lies >= 3);
  CHECK(count(c.master->output(), "lost") >= 1);
}
