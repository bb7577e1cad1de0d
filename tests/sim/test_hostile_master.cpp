// The master refuses what it must not use (DESIGN.md, invariant 4): jobs past
// the configured limits, with the reason to the client; malformed Hellos;
// results, statistics, requests and error reports that do not fit a job and
// frame that exist. Each refusal leaves the job as it was, and the frame still
// completes with good input afterwards.
#include <doctest/doctest.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <random>

#include "master/job_checks.h"
#include "master/master_core.h"
#include "proto/codec.h"
#include "proto/pixel_packing.h"
#include "tests/support/cluster_helpers.h"
#include "tests/support/refusals.h"

using namespace vrc;
using namespace vrc::proto;

namespace {

constexpr std::uint32_t kW = 16, kH = 12, kPixels = kW * kH;

struct Master {
  std::shared_ptr<const BrickedVolume> vol = test::shared_phantom(24, 8);
  master::MasterCore core;

  explicit Master(Limits limits = {})
      : core(options(limits), [this](const master::DatasetRequest& d) {
          if (d.path != "phantom") throw std::runtime_error("no such volume");
          return vol;
        }) {}
  static master::MasterOptions options(Limits limits) {
    master::MasterOptions o;
    o.limits = limits;
    return o;
  }
  std::vector<master::Out> out() { return core.take_outbox(); }
  // Registers slave "s1" and starts a one-frame job of the phantom for "client".
  void start_job() {
    core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4});
    core.handle(0, "client", test::orbit_job("phantom", "ct-bone", kW, kH, {0.0}));
    out();
  }
};

template <class M>
std::vector<M> sent(const std::vector<master::Out>& out, const std::string& to) {
  std::vector<M> v;
  for (const auto& o : out)
    if (o.peer == to)
      if (auto* m = std::get_if<M>(&o.msg)) v.push_back(*m);
  return v;
}

std::string rejection(Master& m, const SubmitJob& job) {
  m.core.handle(0, "client", job);
  const auto r = sent<JobRejected>(m.out(), "client");
  return r.empty() ? "accepted" : r.front().reason;
}

ComputationResult result(std::uint32_t first, std::uint32_t count) {
  return {1, 1, 1, {{first, count}}, std::vector<char>(count * sizeof(PixelColor)), 4, std::vector<char>(count * 4)};
}

}  // namespace

TEST_CASE("jobs past the configured limits are refused with the reason") {
  Limits l;
  l.max_image_pixels = 100;
  l.max_frames = 3;
  Master m(l);
  const auto job = [](std::uint32_t w, std::uint32_t h, std::size_t frames) {
    return test::orbit_job("phantom", "ct-bone", w, h, std::vector<double>(frames, 0.0));
  };
  CHECK(rejection(m, job(11, 10, 1)).find("image size 11x10 is outside the master's limit of 100 pixels") !=
        std::string::npos);
  CHECK(rejection(m, job(0, 10, 1)).find("image size 0x10") != std::string::npos);
  CHECK(rejection(m, job(10, 10, 4)).find("a job needs 1..3 frames, not 4") != std::string::npos);
  CHECK(rejection(m, job(10, 10, 0)).find("a job needs 1..3 frames, not 0") != std::string::npos);
  auto bad = job(10, 10, 1);
  bad.azimuths_deg[0] = NAN;
  CHECK(rejection(m, bad).find("azimuths must be finite") != std::string::npos);
  bad.azimuths_deg[0] = 1e7;
  CHECK(rejection(m, bad).find("within a million degrees") != std::string::npos);
  bad = job(10, 10, 1);
  bad.distance = 1e13;
  CHECK(rejection(m, bad).find("camera numbers out of range") != std::string::npos);
  bad = job(10, 10, 1);
  bad.settings.light_color.x = 18446744073709551616.0;  // 2^64, which msgpack-c would mis-pack in the JobSetup
  CHECK(rejection(m, bad).find("colours must be finite") != std::string::npos);
  bad = job(10, 10, 1);
  bad.up_axis = {0, 0, 0};
  CHECK(rejection(m, bad).find("up axis") != std::string::npos);
  bad = job(10, 10, 1);
  bad.pixel_format = 3;
  CHECK(rejection(m, bad).find("pixel format is 0 (8-bit RGB), 1 (float RGBA) or 2 (8-bit RGBA)") != std::string::npos);
  bad = job(10, 10, 1);
  bad.explicit_camera = true;
  bad.eye = bad.center = {1, 2, 3};
  bad.up = {0, 0, 1};
  CHECK(rejection(m, bad).find("eye and centre must differ") != std::string::npos);
  bad.eye = {1, 2, 10};  // looking along the up vector
  CHECK(rejection(m, bad).find("must not be parallel") != std::string::npos);
  bad.eye = {1e300, 0, 0};
  CHECK(rejection(m, bad).find("must be finite") != std::string::npos);
  bad = job(10, 10, 1);
  bad.tf_json = "{";
  CHECK(rejection(m, bad) != "accepted");
  bad = job(10, 10, 1);
  bad.volume = "elsewhere";
  CHECK(rejection(m, bad).find("no such volume") != std::string::npos);
  CHECK(rejection(m, job(10, 10, 3)) == "accepted");
}

TEST_CASE("the dataset must fit the volume limit, and its frames, bricks and setup the message limit") {
  Limits small_volume;
  small_volume.max_volume_bytes = 1000;  // the phantom has 24^3 voxels of int16
  Master a(small_volume);
  CHECK(rejection(a, test::orbit_job("phantom", "ct-bone", kW, kH, {0.0}))
            .find("holds 27648 bytes of voxels, over the master's limit of 1000") != std::string::npos);

  Limits small_messages;
  // A frame's delivery holds its owners, at worst a run of 16 bytes a pixel;
  // its colours travel in the results, whatever their format.
  small_messages.max_message_bytes = (1 << 20) + 64 * 64 * 16;  // a 64x64 frame fits, with no slave's statistics
  Master b(small_messages);
  CHECK(rejection(b, test::orbit_job("phantom", "ct-bone", 64, 64, {0.0})) == "accepted");
  CHECK(rejection(b, test::orbit_job("phantom", "ct-bone", 64, 65, {0.0}))
            .find("a frame of 64x65 would not fit in one message") != std::string::npos);
  auto rgb8 = test::orbit_job("phantom", "ct-bone", 64, 65, {0.0});
  rgb8.pixel_format = static_cast<std::uint8_t>(PixelFormat::Rgb8);
  CHECK(rejection(b, rgb8).find("a frame of 64x65 would not fit in one message") != std::string::npos);
  // Each slave known adds its statistics (1536 bytes at most) to every frame.
  b.core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4});
  CHECK(rejection(b, test::orbit_job("phantom", "ct-bone", 64, 64, {0.0}))
            .find("a frame of 64x64 would not fit in one message") != std::string::npos);

  // 40^3 int16: a brick of 40 cells (39 here) is 42^3 x 2 = 148176 bytes; bricks of 1
  // cell make 64000 blocks, whose value ranges make a setup of some 640 KB,
  // and deflate little when the voxels are noise.
  Limits l;
  l.max_message_bytes = 100000;
  const auto job = test::orbit_job("phantom", "ct-bone", 1, 1, {0.0});
  Volume v = shepp_logan_volume(40);
  std::mt19937 rng(3);
  with_scalar_type(v.type, [&](auto zero) {
    using T = decltype(zero);
    auto* p = reinterpret_cast<T*>(v.voxels.data());
    for (std::int64_t i = 0; i < v.voxel_count(); ++i) p[i] = static_cast<T>(rng() % 2000);
  });
  auto refusal = [&](int brick) {
    try {
      master::check_dataset(job, make_bricks(Volume(v), brick), l);
    } catch (const ProtocolError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(refusal(8) == "accepted");
  CHECK(refusal(40).find("bricks of 40 cells of this dataset take 148176 bytes, over the message limit of 100000") !=
        std::string::npos);
  CHECK(refusal(1).find("would be refused by the slaves: message of") != std::string::npos);
  CHECK(rejection(b,
                  [] {
                    auto j = test::orbit_job("phantom", "ct-bone", 1, 1, {0.0});
                    j.tf_json += std::string(1 << 20, ' ');  // whitespace: still a valid transfer function
                    return j;
                  }())
            .find("the transfer function is over 1048576 bytes") != std::string::npos);
}

TEST_CASE("a brick size that would make too many bricks, or too many bytes of them, is refused before any is built") {
  const Volume v = shepp_logan_volume(40);  // 39^3 cells of int16
  auto refusal = [&](int brick, Limits l) {
    try {
      master::check_bricking("phantom", v, brick, l);
    } catch (const ProtocolError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  Limits l;
  l.max_bricks = 59319;  // 39^3: bricks of 1 cell make 59319
  CHECK(refusal(1, l) == "accepted");
  l.max_bricks = 59318;
  CHECK(refusal(1, l).find("'phantom' in bricks of 1 cells makes more than 59318 bricks (limits.max_bricks)") !=
        std::string::npos);
  // At brick size 1, each brick is 4^3 voxels: 59319 x 64 x 2 bytes, 59 times the volume's 128000.
  l.max_bricks = Limits{}.max_bricks;
  l.max_volume_bytes = 7592831;
  CHECK(refusal(1, l).find("takes 7592832 bytes with their ghost voxels") != std::string::npos);
  CHECK(refusal(8, l) == "accepted");
  // The default limits refuse a brick size of 1 for the real CT's 256 x 256 x 108 voxels (7 M bricks).
  Volume ct;
  ct.dims = {256, 256, 108};
  ct.type = ScalarType::Int16;
  CHECK(refusal(1, Limits{}) == "accepted");  // the phantom
  try {
    master::check_bricking("ct", ct, 1, Limits{});
    FAIL("accepted");
  } catch (const ProtocolError& e) {
    CHECK(std::string(e.what()).find("more than 262144 bricks") != std::string::npos);
  }
  CHECK_NOTHROW(master::check_bricking("ct", ct, 8, Limits{}));
}

TEST_CASE("the master's inbound limit holds its largest messages, and is far below the general message limit") {
  const Limits l;
  const std::uint64_t limit = master::master_inbound_bytes(l);
  CHECK(limit < l.max_message_bytes / 64);
  auto submission = test::orbit_job("phantom", "ct-bone", 16, 16, std::vector<double>(l.max_frames, -123456.789));
  submission.tf_json.resize((1 << 20) - 1, ' ');
  submission.volume = std::string(4096, 'v');
  CHECK(encode(submission).size() <= limit);
  FrameStats stats{1, 1, 1, {}, std::vector<std::uint32_t>(l.max_bricks, 0xfffffff0u)};
  CHECK(encode(stats).size() <= limit);
  // A result of single pixels at every other position: a range a pixel.
  ComputationResult r{1,
                      1,
                      1,
                      {},
                      std::vector<char>(std::size_t{kMaxResultPixels} * 16),
                      4,
                      std::vector<char>(std::size_t{kMaxResultPixels} * 4),
                      0xffffffffu};
  for (std::uint32_t i = 0; i < kMaxResultPixels; ++i) r.ranges.push_back({0xf0000000u + 2 * i, 1});
  CHECK(encode(r).size() <= limit);
}

TEST_CASE("a client may have only so many jobs queued or running") {
  Limits l;
  l.max_jobs_per_client = 2;
  Master m(l);  // no slave: every job waits in the queue
  const auto job = test::orbit_job("phantom", "ct-bone", kW, kH, {0.0});
  CHECK(rejection(m, job) == "accepted");
  CHECK(rejection(m, job) == "accepted");
  CHECK(rejection(m, job).find("this client has 2 jobs queued or running") != std::string::npos);
  m.core.handle(0, "other-client", job);  // the limit is per client
  CHECK(sent<JobAccepted>(m.out(), "other-client").size() == 1);
}

TEST_CASE("malformed Hellos register nobody; one connection is one slave") {
  Master m;
  const Hello bad[] = {{"", "tcp://127.0.0.1:7001", 4},
                       {"s\n1", "tcp://127.0.0.1:7001", 4},
                       {std::string(65, 'a'), "tcp://127.0.0.1:7001", 4},
                       {"s1", "garbage", 4},
                       {"s1", "tcp://127.0.0.1:0", 4},
                       {"s1", "tcp://127.0.0.1:99999", 4},
                       {"s1", "tcp://127.0.0.1:7001", 0}};
  for (const Hello& h : bad) m.core.handle(0, "s1", h);
  CHECK(m.out().empty());
  CHECK(m.core.order().empty());
  CHECK(test::refusals(m.core) == "invalid 7");
  m.core.handle(0, "s1", Hello{"s1", "tcp://[::1]:7001", 4});
  CHECK(sent<Welcome>(m.out(), "s1").size() == 1);
  m.core.handle(0, "s1", Hello{"s2", "tcp://127.0.0.1:7002", 4});  // the same connection, another name
  m.core.handle(0, "s9", Hello{"s1", "tcp://127.0.0.1:7009", 4});  // a live slave's name, another connection
  const auto out = m.out();
  REQUIRE(out.size() == 1);  // told why, so that it can stop
  CHECK(out[0].peer == "s9");
  CHECK(std::get<ErrorMsg>(out[0].msg).text.find("the name 's1' is taken by a live slave") != std::string::npos);
  CHECK(test::refusals(m.core) == "invalid 7, name_in_use 2");
  REQUIRE(m.core.order().size() == 1);
  CHECK(m.core.order()[0]->name == "s1");
}

TEST_CASE("results out of the image, of the wrong size or from strangers are refused; the frame completes") {
  Master m;
  m.start_job();
  auto bad_size = result(0, kPixels);
  bad_size.colors.pop_back();
  auto two_ranges = result(0, 10);
  two_ranges.ranges.push_back({kPixels - 1, 2});  // runs past the last pixel
  const ComputationResult refused[] = {result(kPixels - 1, 2), result(kPixels, 1), bad_size, two_ranges};
  for (const auto& r : refused) m.core.handle(1, "s1", r);
  m.core.handle(1, "stranger", result(0, kPixels));
  CHECK(test::refusals(m.core) == "unknown_sender 1, bad_pixels 4");
  CHECK(sent<FrameEnd>(m.out(), "s1").empty());
  // Another job's or frame's results are dropped too.
  auto other_job = result(0, kPixels);
  other_job.job = 9;
  auto other_frame = result(0, kPixels);
  other_frame.frame = 2;
  m.core.handle(1, "s1", other_job);
  m.core.handle(1, "s1", other_frame);
  CHECK(sent<FrameEnd>(m.out(), "s1").empty());
  m.core.handle(1, "s1", result(0, kPixels));
  CHECK(sent<FrameEnd>(m.out(), "s1").size() == 1);
  // Statistics must be finite numbers: they go into JSON.
  FrameStats stats{1, 1, 1, {}, {}};
  stats.stats.busy_s = NAN;
  m.core.handle(1, "s1", stats);
  CHECK(sent<FrameDelivery>(m.out(), "client").empty());
  stats.stats.busy_s = 0.5;
  stats.stats.busy_cpu_s = -0.1;
  m.core.handle(1, "s1", stats);
  CHECK(sent<FrameDelivery>(m.out(), "client").empty());
  stats.stats.busy_cpu_s = INFINITY;
  m.core.handle(1, "s1", stats);
  CHECK(sent<FrameDelivery>(m.out(), "client").empty());
  CHECK(test::refusals(m.core) == "invalid 3, unknown_sender 1, bad_pixels 4");
  stats.stats.busy_cpu_s = 0.4;
  m.core.handle(1, "s1", stats);
  const auto out = m.out();
  const auto delivered = sent<FrameDelivery>(out, "client");
  REQUIRE(delivered.size() == 1);
  CHECK(sent<JobDone>(out, "client").size() == 1);
  // The frame's statistics count what the master refused while it ran, by reason; `vrc status` all since it started.
  CHECK(nlohmann::json::parse(delivered[0].stats_json)["master_rejected"] ==
        nlohmann::json{{"bad_pixels", 4}, {"invalid", 3}, {"unknown_sender", 1}});
  m.core.handle(2, "status", StatusRequest{});
  const auto status = sent<StatusReport>(m.out(), "status");
  REQUIRE(status.size() == 1);
  CHECK(status[0].rejected ==
        std::map<std::string, std::uint64_t>{{"bad_pixels", 4}, {"invalid", 3}, {"unknown_sender", 1}});
}

TEST_CASE("packed results that do not unpack to their ranges' bytes are refused; a good one is taken") {
  for (const std::uint8_t how : {kDeflated, kLz4}) {
    CAPTURE(int{how});
    Master m;
    m.start_job();
    auto bomb = result(0, kPixels);
    bomb.colors.assign(bomb.colors.size() * 4, 0);  // unpacks to four times what the ranges hold
    pack_pixels(bomb, how);
    auto short_one = result(0, kPixels);
    short_one.colors.pop_back();  // unpacks to a byte less
    pack_pixels(short_one, how);
    auto garbage = result(0, kPixels);
    garbage.packing = how;  // not packed at all
    auto unknown = result(0, kPixels);
    unknown.packing = 7;
    auto too_many = result(0, kPixels);
    too_many.ranges = {{0, 0xffffffffu}};
    pack_pixels(too_many, how);
    for (const auto& r : {bomb, short_one, garbage, unknown, too_many}) m.core.handle(1, "s1", r);
    CHECK(test::refusals(m.core) == "bad_pixels 5");
    const auto before = m.out();
    CHECK(sent<FrameEnd>(before, "s1").empty());
    CHECK(sent<ComputationResult>(before, "client").empty());
    auto good = result(0, kPixels);
    pack_pixels(good, how);
    m.core.handle(1, "s1", good);
    const auto out = m.out();
    CHECK(sent<FrameEnd>(out, "s1").size() == 1);
    // Taken whole, it goes on to the client as the slave sent it, still packed.
    const auto relayed = sent<ComputationResult>(out, "client");
    REQUIRE(relayed.size() == 1);
    CHECK(relayed[0].packing == how);
    CHECK(relayed[0].colors == good.colors);
    CHECK(relayed[0].weights == good.weights);
  }
}

TEST_CASE("the master serves brick requests only for its job's dataset, known bricks and known slaves") {
  Master m;
  m.start_job();
  const std::uint64_t ds = m.vol->meta.content_hash;
  const BrickId last = m.vol->meta.grid.brick_count() - 1;
  m.core.handle(1, "s1", VoxelRequest{1, 1, ds, last + 1, 0, 1, 1});
  m.core.handle(1, "s1", VoxelRequest{1, 1, ds + 1, 0, 0, 1, 1});
  m.core.handle(1, "s1", VoxelRequest{1, 1, ds, 0, 0, 77, 1});       // for a slave nobody knows
  m.core.handle(1, "stranger", VoxelRequest{1, 1, ds, 0, 0, 1, 1});  // from a stranger
  CHECK(m.out().empty());
  CHECK(test::refusals(m.core) == "unknown_sender 1, unknown_peer 1, bad_brick 2");
  m.core.handle(1, "s1", VoxelRequest{1, 1, ds, last, 0, 1, 1});
  const auto data = sent<VoxelData>(m.out(), "s1");
  REQUIRE(data.size() == 1);
  CHECK(data[0].brick == last);
}

TEST_CASE("a slave confirms only deal bytes it was sent, for itself, never fewer than before") {
  Master m;
  m.start_job();
  m.core.tick(1);  // the deal goes out from the loop's turns
  std::uint64_t bytes = 0;
  for (const VoxelData& d : sent<VoxelData>(m.out(), "s1")) bytes += d.data.size();
  REQUIRE(bytes > 0);
  m.core.handle(1, "s1", DealReceived{1, 1, bytes + 1});    // more than it was sent
  m.core.handle(1, "s1", DealReceived{1, 2, bytes});        // as another slave
  m.core.handle(1, "stranger", DealReceived{1, 1, bytes});  // from no slave
  m.core.handle(1, "s1", DealReceived{1, 1, bytes});        // all of it
  m.core.handle(1, "s1", DealReceived{1, 1, bytes - 1});    // less than it confirmed
  m.core.handle(1, "s1", DealReceived{7, 1, bytes});        // of another job: nothing to pace
  CHECK(test::refusals(m.core) == "invalid 2, unknown_sender 1, forged_sender 1");
  CHECK(m.core.busy());
}

TEST_CASE("error reports from strangers fail no job; messages the master does not take are refused") {
  Master m;
  m.start_job();
  m.core.handle(1, "stranger", ErrorMsg{"give up"});
  m.core.handle(1, "client", ErrorMsg{"give up"});
  m.core.handle(1, "s1", Welcome{});
  m.core.handle(1, "s1", FrameDelivery{});
  CHECK(test::refusals(m.core) == "unknown_sender 2, unexpected 2");
  CHECK(m.core.busy());
  CHECK(sent<JobFailed>(m.out(), "client").empty());
  m.core.handle(1, "s1",
                ErrorMsg{"job 1: cannot\x1b[2J"});  // from the job's only slave: the job fails, with the reason
  const auto failed = sent<JobFailed>(m.out(), "client");
  REQUIRE(failed.size() == 1);
  CHECK(failed[0].reason.find("cannot\\x1b[2J") != std::string::npos);  // the escape sequence escaped
}

TEST_CASE(
    "with CURVE, keys decide roles: a client's key cannot say Hello, a slave's cannot submit, nor speak for another") {
  master::MasterOptions o;
  o.authenticated = true;
  const auto vol = test::shared_phantom(24, 8);
  master::MasterCore core(o, [vol](const master::DatasetRequest&) { return vol; });
  core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4}, "client alice");  // a client key as a slave
  core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4}, "slave s2");      // another slave's key
  core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4}, "");
  CHECK(core.rejected(Refusal::WrongRole) == 3);
  CHECK(core.order().empty());
  core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4}, "slave s1");
  REQUIRE(core.order().size() == 1);
  core.take_outbox();
  // A slave's key submitting a job, from its own connection or another.
  const auto job = test::orbit_job("phantom", "ct-bone", 8, 8, {0.0});
  core.handle(0, "s1", job, "slave s1");
  core.handle(0, "c9", job, "slave s1");
  CHECK(core.rejected(Refusal::WrongRole) == 5);
  CHECK_FALSE(core.busy());
  // Slave s1's connection used with another key (its routing id taken over).
  core.handle(0, "s1", Heartbeat{}, "slave s2");
  CHECK(core.rejected(Refusal::WrongRole) == 6);
  core.handle(0, "alice", job, "client alice");
  CHECK(core.busy());
}

TEST_CASE("late pixels of a frame long over are counted in no later frame's statistics") {
  Master m;
  m.core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4});
  m.core.handle(0, "client", test::orbit_job("phantom", "ct-bone", kW, kH, {0.0, 5.0, 10.0}));
  auto frame = [&](std::uint32_t n) {
    auto r = result(0, kPixels);
    r.frame = n;
    return r;
  };
  std::vector<FrameDelivery> delivered;
  for (std::uint32_t n = 1; n <= 3; ++n) {
    if (n == 3) m.core.handle(1, "s1", frame(1));  // frame 1's pixels again, two frames late
    m.core.handle(1, "s1", frame(n));
    m.core.handle(1, "s1", FrameStats{1, n, 1, {}, {}});
    for (const auto& d : sent<FrameDelivery>(m.out(), "client")) delivered.push_back(d);
  }
  REQUIRE(delivered.size() == 3);
  for (const auto& d : delivered) CHECK(nlohmann::json::parse(d.stats_json)["stale_pixels_dropped"] == 0);
}

TEST_CASE("a slow load is off the loop: the master heartbeats and keeps its slaves meanwhile, then starts the job") {
  master::MasterOptions o;
  o.heartbeat_ms = 500;
  const auto vol = test::shared_phantom(24, 8);
  master::MasterCore core(o, nullptr);  // as the daemon: it asks for its loads
  core.handle(0, "s1", Hello{"s1", "tcp://127.0.0.1:7001", 4});
  core.handle(0, "client", test::orbit_job("phantom", "ct-bone", 8, 8, {0.0}));
  const auto loads = core.take_loads();
  REQUIRE(loads.size() == 1);
  CHECK(loads[0].dataset.path == "phantom");
  core.take_outbox();
  // Ten seconds of loading, twenty heartbeat intervals: the slave heartbeats and is kept; so is the client.
  int heartbeats = 0;
  for (double t = 0.25; t <= 10.0; t += 0.25) {
    core.handle(t, "s1", Heartbeat{});
    core.tick(t);
    for (const auto& out : core.take_outbox())
      heartbeats += out.peer == "s1" && std::holds_alternative<Heartbeat>(out.msg);
  }
  CHECK(heartbeats >= 19);
  REQUIRE(core.order().size() == 1);
  CHECK_FALSE(core.busy());
  core.loaded(10.0, loads[0].token, vol, "");
  const auto out = core.take_outbox();
  CHECK(sent<JobAccepted>(out, "client").size() == 1);
  CHECK(sent<NewComputation>(out, "s1").size() == 1);
  CHECK(core.busy());
  // A load that fails rejects the job with the loader's reason.
  core.handle(11, "client2", test::orbit_job("missing", "ct-bone", 8, 8, {0.0}));
  const auto failed = core.take_loads();
  REQUIRE(failed.size() == 1);
  core.loaded(11, failed[0].token, nullptr, "'missing' is not in the data root");
  const auto rejected = sent<JobRejected>(core.take_outbox(), "client2");
  REQUIRE(rejected.size() == 1);
  CHECK(rejected[0].reason == "'missing' is not in the data root");
}
