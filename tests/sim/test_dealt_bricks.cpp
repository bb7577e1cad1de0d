// Frame 1 does not wait for the initial distribution: the master sends each
// slave its NewComputation with the list of bricks dealt to it, then the
// bricks; the slave computes meanwhile, and a ray that reaches a dealt brick
// still on its way waits for it instead of asking for it. Links carry a
// limited number of bytes a second here, so the deal takes time.
#include <doctest/doctest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"
#include "tests/support/refusals.h"

using namespace vrc;
using test::loader_of;

namespace {

// What each slave (by index) was dealt, in what order the bricks came, and what it asked for.
struct DealLog {
  std::map<int, std::vector<BrickId>> dealt;          // from its frame-1 NewComputation, in order
  std::map<int, std::vector<BrickId>> arrival;        // dealt bricks from the master, as they were handed over
  std::map<int, std::uint32_t> computed_before_last;  // its pixels computed when its last dealt brick came
  std::map<int, std::vector<BrickId>> asked_early;    // VoxelRequests of its own for a dealt brick not yet come
  std::map<int, std::vector<BrickId>> asked;          // every VoxelRequest it started

  static bool listed(const std::map<int, std::vector<BrickId>>& lists, int i, BrickId b) {
    const auto it = lists.find(i);
    return it != lists.end() && std::find(it->second.begin(), it->second.end(), b) != it->second.end();
  }
  bool was_dealt(int i, BrickId b) const { return listed(dealt, i, b); }
  bool arrived(int i, BrickId b) const { return listed(arrival, i, b); }

  void watch(test::ClusterSim& sim) {
    sim.on_post = [this, &sim](int dest, const std::string& from, const std::string& bytes) {
      auto d = proto::decode(bytes);
      if (!d.message) return;
      if (const auto* nc = std::get_if<proto::NewComputation>(&*d.message);
          nc && from == "master" && nc->frame == 1 && nc->issue == 0)
        dealt[dest] = nc->dealt;
      if (const auto* r = std::get_if<proto::VoxelRequest>(&*d.message); r && r->from == r->origin)
        for (int i = 0; i < sim.slaves(); ++i)
          if (sim.slave(i).name() == from) {
            asked[i].push_back(r->brick);
            if (was_dealt(i, r->brick) && !arrived(i, r->brick)) asked_early[i].push_back(r->brick);
          }
    };
    sim.on_deliver = [this, &sim](int dest, const std::string& from, const proto::Message& m) {
      const auto* v = std::get_if<proto::VoxelData>(&m);
      if (!v || from != "master" || !was_dealt(dest, v->brick) || arrived(dest, v->brick)) return;
      arrival[dest].push_back(v->brick);
      if (arrival[dest].size() == dealt[dest].size()) computed_before_last[dest] = sim.slave(dest).stats().computed;
    };
  }
};

// A two-frame orbit on slow links, watched by a DealLog.
struct DealRun {
  std::shared_ptr<const BrickedVolume> vol = test::shared_phantom(40, 8);
  proto::SubmitJob job = test::orbit_job("phantom", "ct-skin-bone", 96, 80, {0.0, 5.0});
  std::unique_ptr<test::ClusterSim> sim;
  DealLog log;

  explicit DealRun(int slaves, std::uint64_t deal_window_bytes = master::MasterOptions{}.deal_window_bytes) {
    test::SimOptions o;
    o.deal_window_bytes = deal_window_bytes;
    o.rate = 1e6;
    o.link_bytes_per_s = 4e5;  // the phantom's dealt bricks take about 0.15 s to each of two slaves
    // Plain results, which share the slaves' links with the deal's
    // confirmations: packed, they left the window open so much sooner that
    // the one-brick deal below ended within frame 1.
    o.pack_pixels = PixelPacking::Plain;
    sim = std::make_unique<test::ClusterSim>(slaves, o, loader_of(vol));
    log.watch(*sim);
  }
  // Runs the job: both frames must come, byte for byte. Returns frame 1's statistics.
  nlohmann::json finish() {
    REQUIRE(sim->run_job(job));
    REQUIRE(sim->frames.size() == 2);
    for (std::size_t f = 0; f < 2; ++f)
      CHECK(test::same_colors(sim->frames[f].colors, test::reference_frame(*vol, job, f)));
    return nlohmann::json::parse(sim->frames[0].stats_json);
  }
};

}  // namespace

TEST_CASE("frame 1 starts before its dealt bricks are in; rays wait for dealt bricks on their way, asking nobody") {
  DealRun run(2);
  DealLog& log = run.log;
  const auto stats = run.finish();
  std::size_t dealt = 0;
  for (int i = 0; i < 2; ++i) {
    CAPTURE(i);
    REQUIRE(!log.dealt[i].empty());
    // They came in the order the list gave, all of them.
    CHECK(log.arrival[i] == log.dealt[i]);
    CHECK(log.computed_before_last[i] > 0);
    CHECK(log.asked_early[i].empty());
    // Its rays did reach dealt bricks before they came: the waiting was real.
    CHECK(stats["slaves"][i]["dealt_bricks_awaited"].get<int>() > 0);
    dealt += log.dealt[i].size();
  }
  // The master's figures are still what went out.
  CHECK(stats["bricks_dealt"].get<std::size_t>() == dealt);
  std::uint64_t bytes = 0;
  for (int i = 0; i < 2; ++i)
    for (BrickId b : log.dealt[i]) bytes += proto::to_voxel_data(*run.vol->bricks.find(b), 0).data.size();
  CHECK(stats["bytes_dealt"].get<std::uint64_t>() == bytes);
}

TEST_CASE("the deal is paced: a slave has at most the master's window of it unconfirmed, and confirms what came") {
  // A window of four of the phantom's bricks: the deal goes out a few bricks
  // a slave at a time, as each slave confirms what came.
  const auto brick_bytes = [](const BrickedVolume& v) { return v.bricks.find(0)->byte_size(); };
  const std::uint64_t window = 4 * brick_bytes(*test::shared_phantom(40, 8));
  DealRun run(2, window);
  std::map<int, std::uint64_t> sent, confirmed, most_unconfirmed;
  std::map<int, int> confirmations;
  auto index_of = [&](const std::string& name) {
    for (int i = 0; i < run.sim->slaves(); ++i)
      if (run.sim->slave(i).name() == name) return i;
    return -1;
  };
  run.sim->on_post = [&, watch = run.sim->on_post](int dest, const std::string& from, const std::string& bytes) {
    watch(dest, from, bytes);
    const auto d = proto::decode(bytes);
    if (!d.message) return;
    if (const auto* v = std::get_if<proto::VoxelData>(&*d.message); v && from == "master" && v->frame == 0) {
      sent[dest] += v->data.size();
      most_unconfirmed[dest] = std::max(most_unconfirmed[dest], sent[dest] - confirmed[dest]);
    }
    if (const auto* c = std::get_if<proto::DealReceived>(&*d.message)) {
      const int i = index_of(from);
      CHECK(c->bytes <= sent[i]);
      confirmed[i] = c->bytes;
      confirmations[i]++;
    }
  };
  const auto stats = run.finish();
  for (int i = 0; i < 2; ++i) {
    CAPTURE(i);
    CHECK(run.log.arrival[i] == run.log.dealt[i]);  // all of it, in the list's order
    // Past the window by at most the brick that filled it.
    CHECK(most_unconfirmed[i] >= window);
    CHECK(most_unconfirmed[i] < window + brick_bytes(*run.vol));
    // Its last confirmation is the whole deal.
    CHECK(confirmations[i] > 1);
    CHECK(confirmed[i] == sent[i]);
  }
  CHECK(stats["bytes_dealt"].get<std::uint64_t>() == sent[0] + sent[1]);
}

TEST_CASE("a slave restarted mid-deal is dealt no more; its rays fetch what they need and the frames are exact") {
  const std::uint64_t window = 4 * test::shared_phantom(40, 8)->bricks.find(0)->byte_size();
  DealRun run(2, window);
  run.sim->submit(run.job);
  REQUIRE(run.sim->run([&](test::ClusterSim&) { return run.log.arrival[1].size() >= 3; }));
  REQUIRE(run.log.arrival[1].size() < run.log.dealt[1].size());
  run.sim->restart_slave(1);
  // Deal bricks the master sent slave 1 once it knew of the restart (its Welcome to the new process).
  bool welcomed = false;
  int dealt_after = 0;
  run.sim->on_post = [&, watch = run.sim->on_post](int dest, const std::string& from, const std::string& bytes) {
    watch(dest, from, bytes);
    const auto d = proto::decode(bytes);
    if (!d.message || dest != 1 || from != "master") return;
    welcomed = welcomed || std::holds_alternative<proto::Welcome>(*d.message);
    if (const auto* v = std::get_if<proto::VoxelData>(&*d.message)) dealt_after += welcomed && v->frame == 0;
  };
  REQUIRE(run.sim->run());
  CHECK(dealt_after == 0);
  REQUIRE(run.sim->frames.size() == 2);
  for (std::size_t f = 0; f < 2; ++f)
    CHECK(test::same_colors(run.sim->frames[f].colors, test::reference_frame(*run.vol, run.job, f)));
  // The other slave's deal went on to its end; nothing the restarted one said was refused.
  CHECK(run.log.arrival[0] == run.log.dealt[0]);
  CHECK(test::refusals(run.sim->master()).empty());
  const auto stats = nlohmann::json::parse(run.sim->frames[0].stats_json);
  CHECK(stats["slaves"][1]["computed"].get<int>() > 0);
}

TEST_CASE("a deal held back by its window goes on past frame 1 to the slaves it was dealt to, whatever their order") {
  // A window of one brick on slow links: the deal outlives frame 1. Slave 0
  // leaves early in it, so frame 2's order has the others one place down.
  const std::uint64_t window = test::shared_phantom(40, 8)->bricks.find(0)->byte_size();
  DealRun run(3, window);
  std::map<int, std::vector<BrickId>> got;  // deal bricks each slave was sent
  run.sim->on_post = [&, watch = run.sim->on_post](int dest, const std::string& from, const std::string& bytes) {
    watch(dest, from, bytes);
    const auto d = proto::decode(bytes);
    if (const auto* v = d.message ? std::get_if<proto::VoxelData>(&*d.message) : nullptr)
      if (from == "master" && v->frame == 0) got[dest].push_back(v->brick);
  };
  run.sim->submit(run.job);
  REQUIRE(run.sim->run([&](test::ClusterSim&) { return got[1].size() >= 2; }));
  run.sim->leave_slave(0);
  REQUIRE(run.sim->run([&](test::ClusterSim& s) { return !s.frames.empty(); }));
  const std::size_t at_frame_2 = got[1].size() + got[2].size();
  REQUIRE(got[1].size() < run.log.dealt[1].size());  // still dealing when frame 2 starts, in the new order
  REQUIRE(run.sim->run());
  CHECK(got[1].size() + got[2].size() > at_frame_2);
  REQUIRE(run.sim->frames.size() == 2);
  for (std::size_t f = 0; f < 2; ++f)
    CHECK(test::same_colors(run.sim->frames[f].colors, test::reference_frame(*run.vol, run.job, f)));
  for (int i = 1; i < 3; ++i) {
    CAPTURE(i);
    // Its own deal, in order, as far as it went (the job may end first: the rest was not needed).
    REQUIRE(got[i].size() <= run.log.dealt[i].size());
    CHECK(std::equal(got[i].begin(), got[i].end(), run.log.dealt[i].begin()));
  }
  CHECK(test::refusals(run.sim->master()).empty());
}

TEST_CASE("one slave dealt every brick asks for none of them, though its first rays run before they come") {
  DealRun run(1);
  const auto stats = run.finish();
  // The deal is the master's figure; the slave fetched nothing besides.
  CHECK(stats["bricks_dealt"].get<std::size_t>() == run.log.dealt[0].size());
  CHECK(stats["slaves"][0]["bricks_from_master"] == 0);
  CHECK(stats["slaves"][0]["bytes_received"] == 0);
  CHECK(run.log.computed_before_last[0] > 0);
  CHECK(run.log.asked[0].empty());
  CHECK(run.sim->sent_by_type["VoxelRequest"] == 0);
}

TEST_CASE("dealt bricks lost on the way are fetched from the master after the request time-out; the frame completes") {
  DealRun run(2);
  DealLog& log = run.log;
  // The deal's copy of every brick dealt to slave 0 is lost, and of the first half of slave 1's.
  std::map<int, std::set<BrickId>> lost;
  run.sim->lose = [&](int dest, const std::string& from, const proto::Message& m) {
    const auto* v = std::get_if<proto::VoxelData>(&m);
    if (!v || from != "master" || !log.was_dealt(dest, v->brick) || log.arrived(dest, v->brick)) return false;
    if (dest == 1 && 2 * lost[1].size() >= log.dealt[1].size()) return false;
    return lost[dest].insert(v->brick).second;
  };
  const auto stats = run.finish();
  // Slave 0 got none of its deal, so its rays, having waited, fell back on
  // requests to the master for what they needed of it, and only for that.
  CHECK(lost[0].size() == log.dealt[0].size());
  CHECK(stats["slaves"][0]["dealt_bricks_awaited"].get<int>() > 0);
  CHECK(stats["slaves"][0]["bricks_from_master"].get<int>() > 0);
  CHECK(!log.asked_early[0].empty());
  for (int i = 0; i < 2; ++i)
    for (BrickId b : log.asked_early[i]) CHECK(lost[i].count(b) == 1);
  // Frame 1 waited the time-out (3 s) for them; it is exact all the same.
  CHECK(stats["wall_s"].get<double>() > 3.0);
}
