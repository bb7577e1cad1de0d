// Peers that speak the protocol correctly and lie (DESIGN.md, invariant 5),
// in the simulated cluster: the real master and slaves, a virtual clock, many
// seeds. Each attack of the trust issue must fail: every frame completes,
// byte-identical to the single-process render, within a bound of the
// fault-free run's time, and the refusals are counted by their reason.
//
// What no check can catch is a slave lying about the pixels it is
// responsible for: the cluster trusts its members (with CURVE, the holders of
// its listed keys) to compute their own share honestly. The liars here lie
// about everything else.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"

using namespace vrc;
using namespace vrc::proto;
using test::ClusterSim;

namespace {

constexpr std::uint32_t kW = 48, kH = 40;

struct Scene {
  std::shared_ptr<const BrickedVolume> vol = test::shared_phantom(40, 8);
  SubmitJob job;
  std::vector<std::vector<PixelColor>> refs;
  explicit Scene(int frames) {
    std::vector<double> az;
    for (int f = 0; f < frames; ++f) az.push_back(7.0 * f);
    job = test::orbit_job("phantom", "ct-skin-bone", kW, kH, az);
    for (int f = 0; f < frames; ++f) refs.push_back(test::reference_frame(*vol, job, static_cast<std::size_t>(f)));
  }
  // How many delivered frames equal their single-process render.
  int identical(const ClusterSim& sim) const {
    int n = 0;
    for (const auto& f : sim.frames)
      n += f.frame >= 1 && f.frame <= refs.size() && test::same_colors(f.colors, refs[f.frame - 1]);
    return n;
  }
};

test::SimOptions options(std::uint64_t seed) {
  test::SimOptions o;
  o.processes = 4;
  o.jitter_s = 0.004;
  o.seed = seed;
  return o;
}

// The virtual time the job took, from its submission.
struct Timed {
  bool done = false;
  double seconds = 0;
};
Timed run_timed(ClusterSim& sim, const SubmitJob& job) {
  sim.submit(job);
  const double t0 = sim.now();
  const bool ok = sim.run();
  return {ok && sim.done_, sim.now() - t0};
}

double fault_free_seconds(const Scene& s, int slaves, std::uint64_t seed) {
  ClusterSim sim(slaves, options(seed), test::loader_of(s.vol));
  const Timed t = run_timed(sim, s.job);
  REQUIRE(t.done);
  return t.seconds;
}

// A result for `pixels` of the job's frame in float RGBA, every pixel red.
ComputationResult red(const NewComputation& nc, SlaveId from, std::vector<PixelRange> pixels) {
  std::uint64_t n = 0;
  for (const auto& r : pixels) n += r.count;
  std::vector<char> colors(n * sizeof(PixelColor));
  const PixelColor c{1, 0, 0, 1};
  for (std::uint64_t i = 0; i < n; ++i) std::memcpy(&colors[i * sizeof c], &c, sizeof c);
  return {nc.job, nc.frame, from, std::move(pixels), std::move(colors), 4, std::vector<char>(n * 4, 1), nc.issue};
}

// Every pixel of the frame but the slave's own assignment.
std::vector<PixelRange> all_but_own(const NewComputation& nc) {
  const std::uint32_t end = nc.assigned.first + nc.assigned.count;
  std::vector<PixelRange> others;
  if (nc.assigned.first > 0) others.push_back({0, nc.assigned.first});
  if (end < kW * kH) others.push_back({end, kW * kH - end});
  return others;
}

const NewComputation* new_computation(int dest, int to, const std::string& from, const Message& m) {
  return dest == to && from == "master" ? std::get_if<NewComputation>(&m) : nullptr;
}

nlohmann::json slave_stats(const cli::DeliveredFrame& f, const std::string& name) {
  const auto stats = nlohmann::json::parse(f.stats_json);
  for (const auto& s : stats["slaves"])
    if (s["name"] == name) return s;
  return nullptr;
}

}  // namespace

TEST_CASE(
    "a spoofed help offer hangs no frame: a stranger's or a forged one is refused; one on a neighbour's own name comes "
    "back as a backup") {
  const Scene scene(4);
  const master::MasterOptions defaults;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    CAPTURE(seed);
    const double clean = fault_free_seconds(scene, 3, seed);
    ClusterSim sim(3, options(seed), test::loader_of(scene.vol));
    bool sent = false;
    sim.on_deliver = [&](int dest, const std::string& from, const Message& m) {
      const auto* nc = new_computation(dest, 1, from, m);
      if (!nc || nc->frame != 2 || sent) return;
      sent = true;
      const SlaveId up = sim.slave(0).id();
      // The same 30-odd bytes three ways: from a connection that is no
      // slave, from slave 2's connection naming slave 0, and on slave 0's
      // own routing id (which only CURVE can tell from the real one).
      sim.inject(1, "intruder", HelpOffer{nc->job, nc->frame, up, nc->issue});
      sim.inject(1, "s2", HelpOffer{nc->job, nc->frame, up, nc->issue});
      sim.inject(1, "s0", HelpOffer{nc->job, nc->frame, up, nc->issue});
    };
    const Timed t = run_timed(sim, scene.job);
    REQUIRE(t.done);
    REQUIRE(sent);
    CHECK(scene.identical(sim) == 4);
    CHECK(sim.slave(1).rejected(Refusal::UnknownSender) == 1);
    CHECK(sim.slave(1).rejected(Refusal::ForgedSender) == 1);
    // Slave 0 never asked for the pixels it was handed: they come back once
    // the progress deadline passes, and the frame is late by about that.
    CHECK(t.seconds <= clean + defaults.stall_floor_s + 1.0);
  }
}

TEST_CASE("a slave that writes every pixel of the frame gets only its own taken, and is dropped from the job") {
  const Scene scene(6);
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    CAPTURE(seed);
    ClusterSim sim(3, options(seed), test::loader_of(scene.vol));
    int lies = 0;
    sim.on_deliver = [&](int dest, const std::string& from, const Message& m) {
      const auto* nc = new_computation(dest, 2, from, m);
      if (!nc) return;
      // Every pixel but its own, red, under the issue it was just given.
      auto others = all_but_own(*nc);
      if (others.empty()) return;
      sim.inject(-1, "s2", red(*nc, sim.slave(2).id(), std::move(others)));
      ++lies;
    };
    const Timed t = run_timed(sim, scene.job);
    REQUIRE(t.done);
    CHECK(lies >= 3);
    CHECK(scene.identical(sim) == 6);
    CHECK(sim.master().rejected(Refusal::NotResponsible) >= 3);
    // Three lies and it is out: the last frame is rendered without it.
    const auto last = slave_stats(sim.frames.back(), "s2");
    CHECK(last.is_null());
  }
}

TEST_CASE("a slave that heartbeats but never computes stalls one frame by the progress deadline, then is dropped") {
  const Scene scene(5);
  const master::MasterOptions defaults;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    CAPTURE(seed);
    const double clean = fault_free_seconds(scene, 3, seed);
    auto o = options(seed);
    o.idle_slave = 1;
    ClusterSim sim(3, o, test::loader_of(scene.vol));
    const Timed t = run_timed(sim, scene.job);
    REQUIRE(t.done);
    REQUIRE(sim.frames.size() == 5);
    CHECK(scene.identical(sim) == 5);
    CHECK(slave_stats(sim.frames[0], "s1")["stalled"] == true);
    CHECK(slave_stats(sim.frames[1], "s1")["dropped"] == true);
    CHECK(slave_stats(sim.frames[4], "s1").is_null());
    // Two progress deadlines: one for each frame it held up.
    CHECK(t.seconds <= clean + 2 * (defaults.stall_floor_s + 1.0));
  }
}

TEST_CASE("an error report from one slave drops it from the job; the others finish every frame") {
  const Scene scene(4);
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    CAPTURE(seed);
    ClusterSim sim(3, options(seed), test::loader_of(scene.vol));
    bool sent = false;
    sim.on_deliver = [&](int dest, const std::string& from, const Message& m) {
      const auto* nc = new_computation(dest, 0, from, m);
      if (!nc || nc->frame != 2 || sent) return;
      sent = true;
      sim.inject(-1, "s0", ErrorMsg{"out of memory \x1b[31mFAKE LOG LINE\n"});
    };
    const Timed t = run_timed(sim, scene.job);
    REQUIRE(t.done);
    CHECK(scene.identical(sim) == 4);
    CHECK(slave_stats(sim.frames[1], "s0")["dropped"] == true);
    CHECK(slave_stats(sim.frames[3], "s0").is_null());
  }
}

TEST_CASE("results, statistics and requests that name another slave as their sender are refused") {
  const Scene scene(3);
  ClusterSim sim(3, options(5), test::loader_of(scene.vol));
  sim.on_deliver = [&](int dest, const std::string& from, const Message& m) {
    const auto* nc = new_computation(dest, 1, from, m);
    if (!nc) return;
    const SlaveId victim = sim.slave(1).id();
    // Slave 2 passing off red pixels of slave 1's range as slave 1's.
    sim.inject(-1, "s2", red(*nc, victim, {nc->assigned}));
    sim.inject(-1, "s2", VoxelRequest{nc->job, nc->frame, scene.vol->meta.content_hash, 0, 0, victim, victim});
    sim.inject(-1, "stranger", red(*nc, victim, {nc->assigned}));
  };
  const Timed t = run_timed(sim, scene.job);
  REQUIRE(t.done);
  CHECK(scene.identical(sim) == 3);
  CHECK(sim.master().rejected(Refusal::ForgedSender) >= 6);
  CHECK(sim.master().rejected(Refusal::UnknownSender) >= 3);
}

TEST_CASE("chaos soak: lost and doubled messages, jitter, restarts, a stopped slave and a liar during a long orbit") {
  // Bounded: 24 frames, 4 slaves, four seeds; a few seconds of real time.
  const Scene scene(24);
  for (std::uint64_t seed = 11; seed <= 14; ++seed) {
    CAPTURE(seed);
    const double clean = fault_free_seconds(scene, 4, seed);
    auto o = options(seed);
    o.loss = 0.01;
    o.duplicate = 0.01;
    o.jitter_s = 0.01;
    o.stop_slave = 3;  // SIGSTOP for 4 s in the middle of the orbit
    o.stop_at_s = 0.4 + 0.1 * static_cast<double>(seed % 3);
    o.resume_at_s = o.stop_at_s + 4.0;
    ClusterSim sim(4, o, test::loader_of(scene.vol));
    std::mt19937_64 rng(seed);
    sim.on_deliver = [&](int dest, const std::string& from, const Message& m) {
      const auto* nc = new_computation(dest, 2, from, m);
      if (!nc || rng() % 4 != 0) return;
      sim.inject(-1, "s2", red(*nc, sim.slave(2).id(), all_but_own(*nc)));  // a liar now and then
    };
    sim.submit(scene.job);
    const double t0 = sim.now();
    // Slave 1 is killed and started again twice along the way.
    for (double at : {0.3, 0.9}) {
      sim.run([&](ClusterSim& s) { return s.now() >= t0 + at + 0.01 * static_cast<double>(seed); });
      if (!sim.job_finished()) sim.restart_slave(1);
    }
    REQUIRE(sim.run());
    REQUIRE(sim.done_);
    double worst = 0;
    for (const auto& f : sim.frames)
      worst = std::max(worst, nlohmann::json::parse(f.stats_json)["wall_s"].get<double>());
    const double took = sim.now() - t0;
    MESSAGE("seed " << seed << ": " << sim.frames.size() << " frames delivered, " << scene.identical(sim)
                    << " byte-identical, worst frame " << worst << " s, job " << took << " s (fault-free " << clean
                    << " s), refused " << sim.master().rejected() << " at the master");
    CHECK(sim.frames.size() == 24);
    CHECK(scene.identical(sim) == 24);
  }
}

TEST_CASE("a slave that keeps saying Hello mid-frame (each one re-issues the frame) is dropped from the job") {
  const Scene scene(4);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    CAPTURE(seed);
    ClusterSim sim(3, options(seed), test::loader_of(scene.vol));
    int hellos = 0;
    sim.on_deliver = [&](int dest, const std::string& from, const Message& m) {
      const auto* nc = new_computation(dest, 1, from, m);
      if (!nc || nc->frame != 2 || hellos >= 10) return;
      for (int k = 0; k < 5; ++k, ++hellos) sim.inject(-1, "s1", Hello{"s1", "tcp://s1:1", 4});
    };
    const Timed t = run_timed(sim, scene.job);
    REQUIRE(t.done);
    CHECK(scene.identical(sim) == 4);
    CHECK(slave_stats(sim.frames[1], "s1")["dropped"] == true);
    CHECK(slave_stats(sim.frames[3], "s1").is_null());
  }
}
