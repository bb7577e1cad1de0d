// Failures in the multi-node simulation (the real master and slave state
// machines on a virtual clock): slaves that die, pause, restart or leave
// mid-frame, a master that restarts, clients that cancel or fall silent.
// Every frame that comes must be byte-identical to a single-process render,
// and a job either completes or fails saying how many frames it delivered.
#include <doctest/doctest.h>

#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"

using namespace vrc;
using test::loader_of;

namespace {

template <class M>
std::vector<M> of_type(const std::vector<proto::Message>& ms) {
  std::vector<M> out;
  for (const auto& m : ms)
    if (auto* p = std::get_if<M>(&m)) out.push_back(*p);
  return out;
}

// An 8-frame orbit on 3 slaves at about a second a frame, with something
// done to the cluster 0.2 s into frame 2.
struct FailureRun {
  std::shared_ptr<const BrickedVolume> vol = test::shared_phantom(40, 8);
  proto::SubmitJob job = test::orbit_job("phantom", "ct-skin-bone", 96, 80, {0, 5, 10, 15, 20, 25, 30, 35});
  std::unique_ptr<test::ClusterSim> sim;
  double acted_at = 0;

  explicit FailureRun(int slaves = 3) {
    test::SimOptions o;
    o.rate = 1e5;
    sim = std::make_unique<test::ClusterSim>(slaves, o, loader_of(vol));
    sim->submit(job);
    REQUIRE(sim->run([](test::ClusterSim& s) { return !s.frames.empty(); }));
  }
  void in_frame_2(const std::function<void(test::ClusterSim&)>& act) {
    const double t = sim->now() + 0.2;
    REQUIRE(sim->run([t](test::ClusterSim& s) { return s.now() >= t; }));
    acted_at = sim->now();
    act(*sim);
  }
  void stop_slave(int i, double pause_s) {
    in_frame_2([&](test::ClusterSim& s) {
      s.options().stop_slave = i;
      s.options().stop_at_s = s.now();
      s.options().resume_at_s = s.now() + pause_s;
    });
  }
  // Runs to the end: every frame must come, byte for byte. Returns their statistics.
  std::vector<nlohmann::json> finish() {
    REQUIRE(sim->run());
    REQUIRE(sim->done_);
    REQUIRE(sim->frames.size() == job.azimuths_deg.size());
    std::vector<nlohmann::json> stats;
    for (std::size_t f = 0; f < sim->frames.size(); ++f) {
      CAPTURE(f);
      CHECK(test::same_colors(sim->frames[f].colors, test::reference_frame(*vol, job, f)));
      stats.push_back(nlohmann::json::parse(sim->frames[f].stats_json));
    }
    return stats;
  }
};

std::uint64_t total(const std::vector<nlohmann::json>& stats, const char* key) {
  std::uint64_t n = 0;
  for (const auto& s : stats) n += s.at(key).get<std::uint64_t>();
  return n;
}

}  // namespace

TEST_CASE("a slave that dies mid-frame: its pixels are re-issued, the job completes, every frame is exact") {
  FailureRun run;
  run.stop_slave(1, std::numeric_limits<double>::infinity());
  const auto stats = run.finish();
  CHECK(stats[1]["pixels_reissued"].get<int>() > 0);
  CHECK(stats[1]["reissues"].get<int>() >= 1);
  CHECK(stats[1]["slaves"][1]["lost"] == true);
  CHECK(stats.back()["slaves"].size() == 2);  // dropped from the order from the next frame on
  // `vrc status` lists it last, as lost, with the frame it was lost in.
  const proto::StatusReport st = run.sim->status();
  REQUIRE(st.slaves.size() == 3);
  CHECK(st.slaves.back().name == "s1");
  CHECK_FALSE(st.slaves.back().alive);
  CHECK(st.slaves.back().last_frame == 2);
  CHECK(st.slaves.back().lost_in_last_frame);
}

TEST_CASE("a slave paused for seconds: its work is taken over; its late pixels are dropped as stale; it rejoins") {
  FailureRun run;
  run.stop_slave(1, 4.0);
  const auto stats = run.finish();
  CHECK(stats[1]["pixels_reissued"].get<int>() > 0);
  // They come long after their frame: counted apart, in the frame they arrive in, not as that frame's stale pixels.
  CHECK(total(stats, "earlier_frames_pixels_dropped") > 0);
  CHECK(total(stats, "stale_pixels_dropped") == 0);
  CHECK(stats.back()["slaves"].size() == 3);  // back in the order
  CHECK(run.sim->master().order().size() == 3);
}

TEST_CASE("a slave restarted mid-frame, before it counts as lost, is set up again and shares the missing pixels") {
  FailureRun run;
  run.in_frame_2([](test::ClusterSim& s) { s.restart_slave(1); });
  const auto stats = run.finish();
  CHECK(stats[1]["reissues"].get<int>() >= 1);
  CHECK(stats[1]["slaves"][1]["lost"] == false);
  CHECK(stats[1]["slaves"][1]["computed"].get<int>() > 0);
  CHECK(stats.back()["slaves"].size() == 3);
}

TEST_CASE("a slave that says goodbye mid-frame is dropped at once and its pixels re-issued") {
  FailureRun run;
  run.in_frame_2([](test::ClusterSim& s) { s.leave_slave(1); });
  REQUIRE(run.sim->run([](test::ClusterSim& s) { return s.master().order().size() == 2; }));
  CHECK(run.sim->now() - run.acted_at < 0.1);  // a message's latency, not 3 heartbeats
  const auto stats = run.finish();
  CHECK(stats[1]["slaves"][1]["lost"] == true);
  CHECK(stats[1]["pixels_reissued"].get<int>() > 0);
  CHECK(stats.back()["slaves"].size() == 2);
}

TEST_CASE("a client that cancels, or falls silent, frees the cluster, and the next job runs") {
  FailureRun run;
  SUBCASE("cancel") {
    run.in_frame_2([](test::ClusterSim& s) { s.cancel(); });
  }
  SUBCASE("silence") {
    run.in_frame_2([](test::ClusterSim& s) { s.client_silent = true; });
  }
  REQUIRE(run.sim->run([](test::ClusterSim& s) { return !s.master().busy(); }));
  const auto failed = of_type<proto::JobFailed>(run.sim->to_client);
  REQUIRE(failed.size() == 1);
  CHECK(failed[0].frames_delivered == run.sim->frames.size());
  CHECK(failed[0].reason.find("its client") != std::string::npos);
  if (run.sim->client_silent) {
    const double waited = run.sim->now() - run.acted_at;
    CHECK(waited >= 2.0);  // liveness 3 x 1 s, less the time since the last heartbeat
    CHECK(waited <= 3.5);
  }
  // The slaves were told to forget the frame.
  run.sim->failed_ = false;
  REQUIRE(run.sim->run([t = run.sim->now() + 0.1](test::ClusterSim& s) { return s.now() >= t; }));
  for (int i = 0; i < 3; ++i) CHECK_FALSE(run.sim->slave(i).in_frame());
  run.sim->client_silent = false;
  run.sim->frames.clear();
  run.job.azimuths_deg = {40, 45};
  run.sim->submit(run.job);
  const auto stats = run.finish();
  CHECK(stats.size() == 2);
}

TEST_CASE("a job that loses its last slave fails, saying how many frames were delivered") {
  FailureRun run(1);
  run.stop_slave(0, std::numeric_limits<double>::infinity());
  REQUIRE(run.sim->run());
  REQUIRE(run.sim->failed_);
  const auto failed = of_type<proto::JobFailed>(run.sim->to_client);
  REQUIRE(failed.size() == 1);
  CHECK(failed[0].frames_delivered == run.sim->frames.size());
  CHECK(failed[0].frames_delivered >= 1);
  CHECK(failed[0].reason.find("every slave") != std::string::npos);
}

TEST_CASE("vrc status: every slave alive in neighbour order, with its bricks and what it did in the last frame") {
  FailureRun run;
  const auto stats = run.finish();
  const proto::StatusReport st = run.sim->status();
  CHECK(st.job == 0);
  CHECK(st.heartbeat_ms == 1000);
  CHECK(st.liveness == 3);
  REQUIRE(st.slaves.size() == 3);
  std::uint32_t computed = 0;
  for (int i = 0; i < 3; ++i) {
    const proto::SlaveStatus& s = st.slaves[static_cast<std::size_t>(i)];
    CAPTURE(i);
    CHECK(s.name == "s" + std::to_string(i));
    CHECK(s.alive);
    CHECK(s.silent_s < 1.5);
    CHECK(s.bricks_held > 0);
    CHECK(s.last_frame == 8);
    CHECK(s.stats_reported);
    CHECK(s.assigned == stats.back()["slaves"][i]["assigned"].get<std::uint32_t>());
    CHECK(s.last.cost > 0);
    computed += s.computed;
  }
  CHECK(computed == run.job.width * run.job.height);
}

TEST_CASE("a restarted master is found again: the slaves say hello once it has been silent, and the next job runs") {
  const auto vol = test::shared_phantom(40, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 5.0});
  test::ClusterSim sim(3, test::SimOptions{}, loader_of(vol));
  REQUIRE(sim.run_job(job));
  sim.restart_master();
  const double restarted = sim.now();
  REQUIRE(sim.run([](test::ClusterSim& s) { return s.master().order().size() == 3; }));
  CHECK(sim.now() - restarted < 10.0);  // liveness (3 s) plus a heartbeat or two
  REQUIRE(sim.run_job(job));
  CHECK(test::same_colors(sim.frames[1].colors, test::reference_frame(*vol, job, 1)));
}

TEST_CASE("a slave the config does not list joins a running job and is placed in the order from the next frame") {
  const auto vol = test::shared_phantom(40, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0, 5, 10, 15});
  test::ClusterSim sim(2, test::SimOptions{}, loader_of(vol));
  sim.submit(job);
  REQUIRE(sim.run([](test::ClusterSim& s) { return !s.frames.empty(); }));
  sim.add_slave("workstation");
  REQUIRE(sim.run());
  REQUIRE(sim.done_);
  REQUIRE(sim.frames.size() == 4);
  const auto first = nlohmann::json::parse(sim.frames[0].stats_json),
             last = nlohmann::json::parse(sim.frames[3].stats_json);
  CHECK(first["slaves"].size() == 2);
  REQUIRE(last["slaves"].size() == 3);
  CHECK(last["slaves"][2]["name"] == "workstation");  // after the configured ones
  CHECK(last["slaves"][2]["computed"].get<int>() > 0);
  for (std::size_t f = 0; f < 4; ++f)
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
}
