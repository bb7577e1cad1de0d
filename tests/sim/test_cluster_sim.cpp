// The real master and slave state machines, many nodes, no sockets, a
// virtual clock: the cluster's frames must equal single-process renders byte
// for byte, and the paper's mechanisms must show up.
#include <doctest/doctest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/render/auto_transfer_function.h"
#include "common/volume/volume_io.h"
#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"
#include "tests/support/data_files.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

using test::loader_of;

namespace {
// 3 slaves of 4 processes, messages jittered: the job's frames, all delivered.
std::vector<cli::DeliveredFrame> frames_of(const std::shared_ptr<const BrickedVolume>& vol,
                                           const proto::SubmitJob& job) {
  test::SimOptions o;
  o.processes = 4;
  o.jitter_s = 0.004;
  test::ClusterSim sim(3, o, loader_of(vol));
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == job.azimuths_deg.size());
  return sim.frames;
}
}  // namespace

TEST_CASE("cluster frames equal single-process renders, for several slave and process counts, with reordering") {
  const auto vol = test::shared_phantom(40, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 5.0, 10.0});
  std::vector<std::vector<PixelColor>> refs;
  for (std::size_t f = 0; f < job.azimuths_deg.size(); ++f) refs.push_back(test::reference_frame(*vol, job, f));
  for (int slaves : {1, 2, 3, 5}) {
    for (std::uint32_t processes : {1u, 4u, 40u}) {
      test::SimOptions o;
      o.processes = processes;
      o.jitter_s = 0.004;
      o.seed = static_cast<std::uint64_t>(slaves * 100 + processes);
      test::ClusterSim sim(slaves, o, loader_of(vol));
      sim.submit(job);
      REQUIRE(sim.run());
      CAPTURE(slaves);
      CAPTURE(processes);
      REQUIRE(sim.done_);
      REQUIRE(sim.frames.size() == 3);
      for (std::size_t f = 0; f < 3; ++f) CHECK(test::same_colors(sim.frames[f].colors, refs[f]));
    }
  }
}

TEST_CASE("packed results (deflate, LZ4): the same frames, in fewer bytes through the master's link") {
  const auto vol = test::shared_phantom(40, 8);
  auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 5.0});
  job.pixel_format = static_cast<std::uint8_t>(PixelFormat::Rgb8);
  const PixelPacking packings[] = {PixelPacking::Plain, PixelPacking::Deflate, PixelPacking::Lz4};
  std::uint64_t bytes[3] = {0, 0, 0};
  std::vector<cli::DeliveredFrame> frames[3];
  for (int k = 0; k < 3; ++k) {
    test::SimOptions o;
    o.processes = 4;
    o.jitter_s = 0.004;
    o.pack_pixels = packings[k];
    test::ClusterSim sim(3, o, loader_of(vol));
    std::set<std::uint8_t> seen;  // the packings of the results relayed to the client
    sim.on_to_client = [&](const proto::Message& m) {
      if (const auto* r = std::get_if<proto::ComputationResult>(&m)) seen.insert(r->packing);
    };
    sim.on_post = [&](int dest, const std::string&, const std::string& b) {
      if (dest == -1) bytes[k] += b.size();
    };
    REQUIRE(sim.run_job(job));
    frames[k] = sim.frames;
    CAPTURE(k);
    // A result taken only in part goes on plain, cut to what was taken.
    CHECK(seen.count(static_cast<std::uint8_t>(packings[k])) == 1);
  }
  for (int k = 0; k < 3; ++k) REQUIRE(frames[k].size() == 2);
  for (int k = 1; k < 3; ++k)
    for (int f = 0; f < 2; ++f) {
      CHECK(frames[0][f].colors == frames[k][f].colors);
      CHECK(frames[0][f].weights == frames[k][f].weights);
    }
  MESSAGE("bytes to the master: " << bytes[0] << " plain, " << bytes[1] << " deflated, " << bytes[2] << " LZ4");
  CHECK(bytes[1] * 2 < bytes[0]);
  CHECK(bytes[2] * 2 < bytes[0]);
}

TEST_CASE("8-bit RGB jobs: the slaves send the PNG's bytes of the single-process render, 3 a pixel") {
  const auto vol = test::shared_phantom(40, 8);
  auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 5.0});
  job.pixel_format = static_cast<std::uint8_t>(PixelFormat::Rgb8);
  const auto frames = frames_of(vol, job);
  for (std::size_t f = 0; f < 2; ++f) {
    CHECK(frames[f].pixel_format == job.pixel_format);
    CHECK(frames[f].colors.size() == 48u * 40u * 3u);
    CHECK(test::same_rgb8(frames[f].colors, test::reference_frame(*vol, job, f)));
  }
}

TEST_CASE("pre-integrated jobs: the setting reaches every slave and frames equal single-process renders") {
  const auto vol = test::shared_phantom(40, 8);
  auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 20.0});
  RenderSettings s;
  s.preintegrate = true;
  job.settings = proto::to_msg(s);
  std::vector<std::vector<PixelColor>> refs;
  for (std::size_t f = 0; f < job.azimuths_deg.size(); ++f) refs.push_back(test::reference_frame(*vol, job, f));
  // Not the point-sampled image: the setting made it through.
  auto point_sampled = job;
  point_sampled.settings.preintegrate = false;
  CHECK_FALSE(test::same_bytes(refs[0], test::reference_frame(*vol, point_sampled, 0)));
  const auto frames = frames_of(vol, job);
  for (std::size_t f = 0; f < 2; ++f) CHECK(test::same_colors(frames[f].colors, refs[f]));
}

TEST_CASE("every blend mode of the table: the cluster's frames equal single-process renders") {
  const auto vol = test::shared_phantom(40, 8);
  // Each mode's first frame, none like another's: the setting made it through.
  std::vector<std::vector<PixelColor>> firsts;
  for (const BlendMode& m : kBlendModes) {
    CAPTURE(m.name);
    auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 20.0});
    RenderSettings s;
    s.blend = m.blend;
    job.settings = proto::to_msg(s);
    const auto frames = frames_of(vol, job);
    for (std::size_t f = 0; f < 2; ++f) CHECK(test::same_colors(frames[f].colors, test::reference_frame(*vol, job, f)));
    firsts.push_back(test::reference_frame(*vol, job, 0));
    for (std::size_t i = 0; i + 1 < firsts.size(); ++i) CHECK_FALSE(test::same_bytes(firsts[i], firsts.back()));
  }
}

TEST_CASE("at a job's end each of its slaves logs one summary line: frames, time, pixels, bytes, bricks held") {
  const auto vol = test::shared_phantom(40, 8);
  std::ostringstream log;
  auto previous = spdlog::default_logger();
  auto logger = std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  logger->set_level(spdlog::level::info);  // the tests' own level is warn
  spdlog::set_default_logger(logger);
  test::ClusterSim sim(3, test::SimOptions{}, test::loader_of(vol));
  const bool done = sim.run_job(test::orbit_job("phantom", "ct-bone", 48, 40, {0.0, 5.0, 10.0}));
  // JobEnded left the master with JobDone: a latency later the slaves have it.
  sim.done_ = false;
  sim.run([t = sim.now() + 0.1](test::ClusterSim& s) { return s.now() >= t; });
  spdlog::set_default_logger(previous);
  REQUIRE(done);
  const std::string text = log.str();
  for (int i = 0; i < 3; ++i) {
    const std::string head = fmt::format("slave s{}: job 1 ended: 3 frames in ", i);
    CAPTURE(head);
    const auto at = text.find(head);
    REQUIRE(at != std::string::npos);
    CHECK(text.find(head, at + 1) == std::string::npos);  // once
    CHECK(text.find(" pixels computed (", at) < text.find('\n', at));
    CHECK(text.find(" bricks held (", at) < text.find('\n', at));
    // A simulated slave's process is the test's: no memory figure of its own.
    CHECK(text.substr(at, text.find('\n', at) - at).find("peak memory") == std::string::npos);
  }
  CHECK(sim.slave(0).rejected() == 0);
}

TEST_CASE("the paper's second run: 3 slaves, 200x200, 40 processes, limit 10, views 0, 5 and 5 degrees") {
  const std::string path = test::data_file("cranium/cranium.nhdr");
  const auto vol = std::make_shared<const BrickedVolume>(make_bricks(load_volume(path), 32));
  const auto job = test::orbit_job("cranium", "ct-bone", 200, 200, {0.0, 5.0, 5.0}, 0.0);
  test::SimOptions o;
  o.processes = 40;
  o.minimum_cooperate_limit = 10;
  o.latency_s = 0.001;
  test::ClusterSim sim(3, o, loader_of(vol));
  std::vector<proto::ComputationResult> results;
  sim.on_post = [&](int dest, const std::string&, const std::string& bytes) {
    if (dest != -1) return;
    auto d = proto::decode(bytes);
    if (auto* r = std::get_if<proto::ComputationResult>(&*d.message)) results.push_back(std::move(*r));
  };
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == 3);
  // On the wire the CT's weights (far below 65536 units) take 16 bits, from
  // the slaves and on to the client; a frame's delivery is its statistics
  // (its slaves' as numbers) and its owners as a few runs, not a byte a
  // pixel: its pixels went before it.
  REQUIRE(results.size() >= 3);
  for (const auto& r : results) CHECK(r.weight_bytes == 2);
  std::size_t deliveries = 0;
  for (const auto& m : sim.to_client)
    if (const auto* d = std::get_if<proto::FrameDelivery>(&m)) {
      ++deliveries;
      CHECK(d->owners.size() >= 3);
      CHECK(d->owners.size() < 100);
      // A slave's statistics, 31 numbers and its part in the frame, at most 160 bytes.
      CHECK(proto::encoded_size(*d) < d->stats_json.size() + 13 * d->owners.size() + 160 * d->slaves.size() + 64);
    }
  CHECK(deliveries == 3);
  for (const auto& f : sim.frames) CHECK(f.weights.size() == 200u * 200u);
  std::vector<nlohmann::json> stats;
  for (const auto& f : sim.frames) stats.push_back(nlohmann::json::parse(f.stats_json));
  // Frame 1: no weights yet, so equal ranges.
  CHECK(stats[0]["slaves"][0]["assigned"] == 13333);
  CHECK(stats[0]["slaves"][1]["assigned"] == 13333);
  CHECK(stats[0]["slaves"][2]["assigned"] == 13334);
  // Frame 3 repeats frame 2's view: the weights are exact, so each slave
  // computes (nearly) what it was assigned.
  for (int s = 0; s < 3; ++s) {
    const double assigned = stats[2]["slaves"][s]["assigned"], computed = stats[2]["slaves"][s]["computed"];
    CAPTURE(s);
    CAPTURE(assigned);
    CAPTURE(computed);
    CHECK(std::abs(computed - assigned) <= 0.02 * assigned);
  }
  MESSAGE("Table 1 (assigned / computed): "
          << stats[0]["slaves"][0]["assigned"] << "/" << stats[0]["slaves"][0]["computed"] << " "
          << stats[0]["slaves"][1]["assigned"] << "/" << stats[0]["slaves"][1]["computed"] << " "
          << stats[0]["slaves"][2]["assigned"] << "/" << stats[0]["slaves"][2]["computed"] << " | "
          << stats[1]["slaves"][0]["assigned"] << "/" << stats[1]["slaves"][0]["computed"] << " "
          << stats[1]["slaves"][1]["assigned"] << "/" << stats[1]["slaves"][1]["computed"] << " "
          << stats[1]["slaves"][2]["assigned"] << "/" << stats[1]["slaves"][2]["computed"] << " | "
          << stats[2]["slaves"][0]["assigned"] << "/" << stats[2]["slaves"][0]["computed"] << " "
          << stats[2]["slaves"][1]["assigned"] << "/" << stats[2]["slaves"][1]["computed"] << " "
          << stats[2]["slaves"][2]["assigned"] << "/" << stats[2]["slaves"][2]["computed"]);
  // Every frame is the single-process render, byte for byte.
  for (std::size_t f = 0; f < 3; ++f)
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
  // The owner runs say who computed what, as the statistics count it.
  for (std::size_t f = 0; f < 3; ++f) {
    std::uint32_t per_slave[3] = {0, 0, 0};
    for (const auto& run : sim.frames[f].owners) {
      REQUIRE(run.position < 3);
      per_slave[run.position] += run.count;
    }
    for (int s = 0; s < 3; ++s) CHECK(per_slave[s] == stats[f]["slaves"][s]["computed"].get<std::uint32_t>());
  }
  // Frame 1 had cooperation: some slave gave pixels to a neighbour.
  int given = 0;
  for (int s = 0; s < 3; ++s) given += stats[0]["slaves"][s]["pixels_given"].get<int>();
  CHECK(given > 0);
}

TEST_CASE("slaves keep their bricks across jobs on the same dataset: the second job deals nothing") {
  const auto vol = test::shared_phantom(40, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 10.0});
  test::ClusterSim sim(3, test::SimOptions{}, loader_of(vol));
  REQUIRE(sim.run_job(job));
  const auto first = nlohmann::json::parse(sim.frames[0].stats_json);
  CHECK(first["bricks_dealt"].get<int>() > 0);
  REQUIRE(sim.run_job(job));
  const auto again = nlohmann::json::parse(sim.frames[0].stats_json);
  CHECK(again["bricks_dealt"] == 0);
  int from_master = 0;
  for (const auto& s : again["slaves"]) from_master += s["bricks_from_master"].get<int>();
  CHECK(from_master == 0);
  CHECK(test::same_colors(sim.frames[0].colors, test::reference_frame(*vol, job, 0)));
}

TEST_CASE("more slaves and processes than pixels") {
  const auto vol = test::shared_phantom(24, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 3, 2, {0.0, 30.0});
  test::ClusterSim sim(8, test::SimOptions{}, loader_of(vol));
  sim.submit(job);
  REQUIRE(sim.run());
  REQUIRE(sim.done_);
  REQUIRE(sim.frames.size() == 2);
  for (std::size_t f = 0; f < 2; ++f)
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
}

TEST_CASE("a frame of 300 slaves, past a byte's positions: every slave computes, and the order is sent once") {
  const auto vol = test::shared_phantom(24, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 64, 48, {0.0, 10.0, 20.0, 30.0});
  test::ClusterSim sim(300, test::SimOptions{}, loader_of(vol));
  // Frame by frame, how many NewComputations came with the order in full.
  std::map<std::uint32_t, int> with_order, without_order;
  sim.on_deliver = [&](int dest, const std::string&, const proto::Message& m) {
    if (const auto* c = std::get_if<proto::NewComputation>(&m); c && dest >= 0)
      ++(c->order.empty() ? without_order : with_order)[c->frame];
  };
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == 4);
  for (std::size_t f = 0; f < 4; ++f) {
    CAPTURE(f);
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
    std::vector<std::uint32_t> owned(300);
    for (const auto& run : sim.frames[f].owners) {
      REQUIRE(run.position < 300);
      owned[run.position] += run.count;
    }
    CHECK(std::count(owned.begin(), owned.end(), 0u) == 0);
    // The statistics count for every position what its runs say.
    const auto stats = nlohmann::json::parse(sim.frames[f].stats_json)["slaves"];
    REQUIRE(stats.size() == 300);
    for (std::size_t s = 0; s < 300; ++s) CHECK(stats[s]["computed"].get<std::uint32_t>() == owned[s]);
  }
  // The membership never changed: the order went to each slave until its
  // statistics said it had it (frame 2 starts before frame 1's are in).
  CHECK(with_order[1] == 300);
  CHECK(with_order[3] == 0);
  CHECK(with_order[4] == 0);
  CHECK(without_order[4] == 300);
  MESSAGE("NewComputations with the order: " << with_order[1] << ", " << with_order[2] << ", " << with_order[3] << ", "
                                             << with_order[4]);
}

TEST_CASE("brick requests that reach the master go on to a slave that holds the brick: fewer bricks from the master") {
  const auto vol = test::shared_phantom(40, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 64, 48, {0.0, 20.0, 40.0, 60.0, 80.0});
  struct Counts {
    int redirected = 0, sent_back = 0, served_after_deal = 0;
  };
  const auto run = [&](bool redirect) {
    test::SimOptions o;
    o.processes = 4;
    o.max_forwards = 1;  // most requests reach the master
    o.redirect_requests = redirect;
    test::ClusterSim sim(6, o, loader_of(vol));
    Counts c;
    sim.on_post = [&](int dest, const std::string& from, const std::string& bytes) {
      const auto d = proto::decode(bytes);
      if (const auto* r = std::get_if<proto::VoxelRequest>(&*d.message); r && r->redirected)
        ++(from == "master" ? c.redirected : c.sent_back);
      if (const auto* v = std::get_if<proto::VoxelData>(&*d.message);
          v && from == "master" && v->frame > 0 && dest >= 0)
        ++c.served_after_deal;
    };
    REQUIRE(sim.run_job(job));
    REQUIRE(sim.frames.size() == job.azimuths_deg.size());
    for (std::size_t f = 0; f < sim.frames.size(); ++f)
      CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
    return c;
  };
  const Counts with = run(true), without = run(false);
  MESSAGE("sent on " << with.redirected << ", sent back " << with.sent_back << "; bricks from the master "
                     << with.served_after_deal << " against " << without.served_after_deal);
  CHECK(without.redirected == 0);
  CHECK(with.redirected > 0);
  CHECK(with.sent_back < with.redirected);
  CHECK(with.served_after_deal < without.served_after_deal);
}

TEST_CASE(
    "the bench's ablations: a cooperation limit of the image's pixels makes no offer; an unweighted split stays even") {
  const auto vol = test::shared_phantom(24, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 10.0, 20.0});
  test::SimOptions o;
  o.minimum_cooperate_limit = 48 * 40;
  o.split = master::Split::Equal;
  test::ClusterSim sim(3, o, loader_of(vol));
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == 3);
  CHECK(sim.sent_by_type["HelpOffer"] == 0);
  for (std::size_t f = 0; f < 3; ++f) {
    CAPTURE(f);
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
    const auto stats = nlohmann::json::parse(sim.frames[f].stats_json)["slaves"];
    for (const auto& s : stats) {
      CHECK(s["assigned"] == 640);  // 1920 pixels in three even parts, every frame
      CHECK(s["computed"] == 640);  // and nobody helps
    }
  }
}

TEST_CASE("the Equalizer-style split moves pixels from a slow slave half-way towards its speed, frame by frame") {
  const auto vol = test::shared_phantom(24, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 5.0, 10.0, 15.0, 20.0});
  test::SimOptions o;
  o.split = master::Split::SlaveTime;
  o.minimum_cooperate_limit = 48 * 40;  // no cooperation: the split alone balances
  o.slowdown = {1.0, 4.0, 1.0};         // slave 1 computes at a quarter of the others' rate
  test::ClusterSim sim(3, o, loader_of(vol));
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == 5);
  std::vector<std::uint32_t> slow;
  for (std::size_t f = 0; f < 5; ++f) {
    CAPTURE(f);
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
    const auto stats = nlohmann::json::parse(sim.frames[f].stats_json)["slaves"];
    REQUIRE(stats.size() == 3);
    std::uint32_t assigned = 0;
    for (const auto& s : stats) assigned += s["assigned"].get<std::uint32_t>();
    CHECK(assigned == 48 * 40);
    slow.push_back(stats[1]["assigned"].get<std::uint32_t>());
  }
  // Frame 1 is even; each later frame gives the slow slave less, but never
  // all the way at once (damped by a half).
  CHECK(slow[0] == 640);
  for (std::size_t f = 1; f < 5; ++f) {
    CAPTURE(f);
    CHECK(slow[f] < slow[f - 1]);
  }
  CHECK(slow[1] > 640 / 2);
  CHECK(slow[4] < 640 / 2);
  MESSAGE("the slow slave's pixels by frame: " << slow[0] << ", " << slow[1] << ", " << slow[2] << ", " << slow[3]
                                               << ", " << slow[4]);
}

TEST_CASE("work stealing from any slave: slaves far from a slow one take its pixels, and the frames stay the same") {
  const auto vol = test::shared_phantom(24, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 10.0, 20.0});
  for (const bool any : {false, true}) {
    CAPTURE(any);
    test::SimOptions o;
    o.split = master::Split::Equal;
    o.help_any_slave = any;
    o.slowdown = {8.0, 1.0, 1.0, 1.0, 1.0, 1.0};  // slave 0, at the top, is slow
    test::ClusterSim sim(6, o, loader_of(vol));
    // Hand-overs the master accepted and passed on, by how far apart giver and helper stand.
    std::map<proto::SlaveId, int> position;
    int far = 0, near = 0;
    sim.on_deliver = [&](int dest, const std::string&, const proto::Message& m) {
      const auto* r = std::get_if<proto::HelpReply>(&m);
      if (!r || dest < 0 || !r->accept) return;  // at a slave: the master passed it on
      if (position.empty())
        for (int i = 0; i < sim.slaves(); ++i) position[sim.slave(i).id()] = i;
      ++(std::abs(position.at(r->from) - position.at(r->to)) > 1 ? far : near);
    };
    REQUIRE(sim.run_job(job));
    REQUIRE(sim.frames.size() == 3);
    for (std::size_t f = 0; f < 3; ++f)
      CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
    MESSAGE("hand-overs between neighbours " << near << ", farther apart " << far);
    if (any) CHECK(far > 0);
    else CHECK(far == 0);
    CHECK(near > 0);
  }
}

TEST_CASE("a job that names no transfer function gets the volume's own, on every slave alike") {
  const auto vol = test::shared_phantom(24, 8);
  auto job = test::orbit_job("phantom", "ct-skin-bone", 32, 24, {0.0, 20.0});
  job.tf_json.clear();
  test::ClusterSim sim(3, test::SimOptions{}, loader_of(vol));
  std::vector<std::string> set_up_with;
  sim.on_deliver = [&](int dest, const std::string&, const proto::Message& m) {
    if (const auto* s = std::get_if<proto::JobSetup>(&m); s && dest >= 0) set_up_with.push_back(s->tf_json);
  };
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == 2);
  const std::string chosen = to_json(auto_transfer_function(vol->intensity).tf).dump();
  REQUIRE(set_up_with.size() == 3);
  for (const auto& tf : set_up_with) CHECK(tf == chosen);
  job.tf_json = chosen;
  for (std::size_t f = 0; f < 2; ++f)
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
}

TEST_CASE("an orbit fitted to what the transfer function shows renders as vrc render's with --fit visible") {
  const auto vol = test::shared_phantom(24, 8);
  auto job = test::orbit_job("phantom", "ct-bone", 32, 24, {0.0, 30.0});
  job.fit_visible = true;
  test::ClusterSim sim(3, test::SimOptions{}, loader_of(vol));
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == 2);
  for (std::size_t f = 0; f < 2; ++f)
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
  // It frames something else than the whole box.
  job.fit_visible = false;
  CHECK_FALSE(test::same_colors(sim.frames[0].colors, test::reference_frame(*vol, job, 0)));
}

TEST_CASE("the master's shared link carries messages in the order they leave their senders, not the order posted") {
  // A slave's round is simulated at once, and what it made leaves at the
  // round's end: a message posted first may leave after one posted next.
  test::SimOptions o;
  o.latency_s = 0.001;
  o.master_link_bytes_per_s = 1e6;
  test::ClusterSim sim(2, o, loader_of(test::shared_phantom(16, 8)));
  REQUIRE(sim.run([](test::ClusterSim& s) { return s.master().order().size() == 2; }));
  std::map<std::string, double> arrived;
  sim.on_deliver = [&](int dest, const std::string& from, const proto::Message&) {
    if (dest == -1 && !arrived.count(from)) arrived[from] = sim.now();
  };
  const double t0 = sim.now();
  // 200 kB leaving in 50 ms: 0.2 s of the link, from then on.
  sim.inject(-1, "s0", proto::ErrorMsg{std::string(200'000, 'x')}, 0.05);
  sim.inject(-1, "s1", proto::Heartbeat{});
  REQUIRE(sim.run([&](test::ClusterSim&) { return arrived.size() == 2; }));
  CHECK(arrived["s1"] - t0 < 0.01);
  CHECK(arrived["s0"] - t0 == doctest::Approx(0.05 + 0.001 + 0.2).epsilon(0.01));
}

TEST_CASE("with the master's link bounded, the client's messages cross it too: the frames come whole, and later") {
  const auto vol = test::shared_phantom(40, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 5.0});
  test::SimOptions o;
  o.processes = 4;
  o.master_link_bytes_per_s = 2e5;
  test::ClusterSim sim(2, o, loader_of(vol));
  // When the last result reached the master, and when the last one it relayed reached the client.
  double at_master = 0, at_client = 0;
  sim.on_deliver = [&](int dest, const std::string&, const proto::Message& m) {
    if (dest == -1 && std::holds_alternative<proto::ComputationResult>(m)) at_master = sim.now();
  };
  sim.on_to_client = [&](const proto::Message& m) {
    if (std::holds_alternative<proto::ComputationResult>(m)) at_client = sim.now();
  };
  REQUIRE(sim.run_job(job));
  REQUIRE(sim.frames.size() == 2);
  for (std::size_t f = 0; f < 2; ++f)
    CHECK(test::same_colors(sim.frames[f].colors, test::reference_frame(*vol, job, f)));
  // Its bytes at 200 kB/s, and the latency, after it came in.
  MESSAGE("the last result reached the master at " << at_master << " s, the client at " << at_client << " s");
  CHECK(at_client > at_master + o.latency_s);
}
