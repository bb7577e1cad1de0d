// The orbit job's client core (client/orbit_client.h) against a scripted
// master: what it sends, when, and what it hands the command.
#include <doctest/doctest.h>

#include "client/orbit_client.h"
#include "proto/pixel_packing.h"
#include "proto/pixel_weights.h"

using namespace vrc;
using namespace vrc::proto;
using cli::OrbitClient;

namespace {
SubmitJob two_frames() {
  SubmitJob j;
  j.volume = "ct.nhdr";
  j.width = 2;
  j.height = 1;
  j.azimuths_deg = {0, 5};
  j.pixel_format = 1;  // float RGBA: 16 bytes a pixel
  return j;
}
// Pixels [first, first + count) of frame n: colour bytes n, weights 257 (2 bytes of 1).
ComputationResult pixels(std::uint32_t n, std::uint32_t first = 0, std::uint32_t count = 2) {
  return ComputationResult{7,
                           n,
                           1,
                           {{first, count}},
                           std::vector<char>(count * 16, static_cast<char>(n)),
                           2,
                           std::vector<char>(count * 2, 1)};
}
FrameDelivery frame(std::uint32_t n) { return FrameDelivery{7, n, 2, 1, 1, {{0, 2, 0}}, "{}"}; }
// As the master sends a frame: its pixels, then its end.
void deliver(OrbitClient& c, double t, std::uint32_t n) {
  c.handle(t, pixels(n));
  c.handle(t, frame(n));
}
template <class E>
std::vector<E> events_of(OrbitClient& c) {
  std::vector<E> out;
  for (auto& e : c.take_events())
    if (auto* x = std::get_if<E>(&e)) out.push_back(std::move(*x));
  return out;
}
// Started and accepted at t = 0: job 7, heartbeat 1 s, liveness 3.
OrbitClient accepted(cli::OrbitClientOptions o = {}) {
  OrbitClient c(two_frames(), o);
  c.start(0);
  c.handle(0, JobAccepted{7, 2, 3, 1000, 3});
  c.take_outbox();
  c.take_events();
  return c;
}
}  // namespace

TEST_CASE("the client core submits, heartbeats once accepted, and hands out each frame once, in order, inflated") {
  OrbitClient c(two_frames(), {"tcp://m:5555"});
  c.start(0);
  auto out = c.take_outbox();
  REQUIRE(out.size() == 1);
  CHECK(std::holds_alternative<SubmitJob>(out[0]));
  CHECK(events_of<OrbitClient::Status>(c)[0].text == "submitted to tcp://m:5555: the master loads and checks ct.nhdr");
  CHECK(c.next_wakeup() == std::numeric_limits<double>::infinity());  // no heartbeats before the master says how often
  c.handle(0.5, JobAccepted{7, 2, 3, 1000, 3});
  CHECK(events_of<OrbitClient::Status>(c)[0].text == "job 7 accepted by tcp://m:5555: 2 frames of 2x1, 3 slaves");
  CHECK(c.next_wakeup() == doctest::Approx(1.0));
  c.tick(1.0);
  out = c.take_outbox();
  REQUIRE(out.size() == 1);
  CHECK(std::holds_alternative<Heartbeat>(out[0]));
  // Frame 2's pixels come in two results, one packed by LZ4, the first before frame 1 is over.
  ComputationResult deflated = pixels(2, 1, 1);
  pack_pixels(deflated, kLz4);
  c.handle(1.1, pixels(1));
  c.handle(1.1, deflated);
  c.handle(1.1, frame(1));
  c.handle(1.2, frame(1));  // a repeat
  c.handle(1.3, pixels(2, 0, 1));
  c.handle(1.3, frame(2));
  const auto frames = events_of<OrbitClient::Frame>(c);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].frame.frame == 1);
  CHECK(frames[1].frame.frame == 2);
  CHECK(frames[1].frame.colors == std::vector<char>(32, 2));
  CHECK(frames[1].frame.weights == std::vector<std::uint32_t>{257, 257});
  CHECK(frames[1].frame.owners.size() == 1);
  c.handle(1.4, JobDone{7, 2});
  CHECK(c.take_events().size() == 1);
  CHECK(c.finished());
  CHECK_FALSE(c.cancel());  // over: nothing to cancel
}

TEST_CASE("the client core fails a job the master ends early, fails, or goes silent in; and says so once") {
  SUBCASE("ended early") {
    OrbitClient c = accepted();
    deliver(c, 1, 1);
    c.handle(2, JobDone{7, 1});
    const auto failed = events_of<OrbitClient::Failed>(c);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0].why == "the master ended job 7 after 1 of 2 frames");
    CHECK(failed[0].report);
  }
  SUBCASE("failed") {
    OrbitClient c = accepted();
    c.handle(1, JobFailed{7, "every slave was lost", 0});
    const auto failed = events_of<OrbitClient::Failed>(c);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0].why == "job 7 failed: every slave was lost (the master delivered 0 of 2 frames)");
    CHECK_FALSE(c.cancel());
  }
  SUBCASE("silent") {
    OrbitClient c = accepted({"tcp://m:5555"});
    c.tick(2.9);
    CHECK(events_of<OrbitClient::Failed>(c).empty());
    c.tick(3.0);  // liveness 3 x 1 s without a word
    const auto failed = events_of<OrbitClient::Failed>(c);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0].why.starts_with("the master at tcp://m:5555 stopped answering: nothing heard for 3.0 s"));
    CHECK_FALSE(c.cancel());  // gone: nobody to tell
    c.tick(10);
    CHECK(c.take_events().empty());
  }
}

TEST_CASE("the client core: a wrong frame or a frame count fails the job and leaves it to cancel; a time-out too") {
  SUBCASE("a frame out of order") {
    OrbitClient c = accepted();
    deliver(c, 1, 2);
    const auto failed = events_of<OrbitClient::Failed>(c);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0].why == "the master sent frame 2 where frame 1 was due");
    CHECK_FALSE(failed[0].report);
    REQUIRE(c.cancel());
    const auto out = c.take_outbox();
    REQUIRE(out.size() == 1);
    CHECK(std::get<CancelJob>(out[0]).job == 7);
    CHECK_FALSE(c.cancel());
  }
  SUBCASE("the master accepts another frame count") {
    OrbitClient c(two_frames(), {});
    c.start(0);
    c.handle(0, JobAccepted{7, 3, 1, 1000, 3});
    CHECK(events_of<OrbitClient::Failed>(c)[0].why == "the master accepted job 7 with 3 frames, not the 2 submitted");
  }
  SUBCASE("no frame within the time-out, unless the job is queued") {
    OrbitClient c = accepted({"m", 5.0});
    c.handle(1, JobQueued{7, 1, 0, 0, false});
    for (double t = 1.5; t < 20; t += 0.5) c.tick(t), c.handle(t, Heartbeat{});
    CHECK(events_of<OrbitClient::Failed>(c).empty());
    c.handle(20, JobQueued{7, 0, 0, 0, true, 3, 10, 1000});
    CHECK(events_of<OrbitClient::Status>(c)[0].text ==
          "job 7 started on 3 slaves; 10 bricks (0.0 MB) dealt to them for frame 1");
    c.handle(24.9, Heartbeat{});
    c.tick(24.9);
    CHECK(events_of<OrbitClient::Failed>(c).empty());
    c.tick(25);
    const auto failed = events_of<OrbitClient::Failed>(c);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0].why ==
          "the master at m delivered no frame for 5 s while frame 1 of 2 was due (raise --timeout for slow frames)");
    CHECK(c.cancel());
  }
  SUBCASE("no answer at all") {
    OrbitClient c(two_frames(), {"m", 5.0, true});
    c.start(0);
    c.tick(5);
    const auto failed = events_of<OrbitClient::Failed>(c);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0].why.find("is --master-key its public key") != std::string::npos);
    CHECK_FALSE(c.cancel());  // no job to cancel
  }
}

TEST_CASE(
    "the client core fails a frame whose pixels the master sends wrong: twice, too few, out of the image or "
    "of time, or not zlib") {
  const auto failure = [](auto&& send) {
    OrbitClient c = accepted();
    send(c);
    const auto failed = events_of<OrbitClient::Failed>(c);
    CHECK(events_of<OrbitClient::Frame>(c).empty());
    return failed.size() == 1 ? failed[0].why : std::string("no failure");
  };
  CHECK(failure([](OrbitClient& c) {
          c.handle(1, pixels(1, 1, 1));
          c.handle(1, pixels(1, 0, 2));
        }) == "frame 1 from the master is malformed: pixels 0+2 came twice");
  CHECK(failure([](OrbitClient& c) {
          c.handle(1, pixels(1, 0, 1));
          c.handle(1, frame(1));
        }) == "frame 1 from the master is malformed: 1 of its 2 pixels came");
  CHECK(failure([](OrbitClient& c) { c.handle(1, pixels(1, 1, 2)); }) ==
        "frame 1 from the master is malformed: a pixel range outside the image");
  CHECK(failure([](OrbitClient& c) { c.handle(1, pixels(3)); }) ==
        "the master sent pixels of frame 3 while frame 1 was due");
  CHECK(failure([](OrbitClient& c) {
          ComputationResult r = pixels(1);
          r.packing = kDeflated;  // not zlib at all
          c.handle(1, r);
        }).starts_with("frame 1 from the master is malformed: "));
  CHECK(failure([](OrbitClient& c) {
          ComputationResult r = pixels(1);
          r.packing = kLz4;  // not LZ4 at all
          c.handle(1, r);
        }).starts_with("frame 1 from the master is malformed: "));
  CHECK(failure([](OrbitClient& c) {
          ComputationResult r = pixels(1);
          r.colors.pop_back();
          c.handle(1, r);
        }) == "frame 1 from the master is malformed: colour or weight bytes do not match the pixel ranges");
}

TEST_CASE("a frame's pixels: a refused result leaves nothing placed, and 16- and 32-bit weights read the same") {
  cli::FramePixels f(2, 1, PixelFormat::RgbaF32);
  ComputationResult both = pixels(1, 1, 1);
  both.ranges.push_back({1, 1});  // ranges of one result that overlap
  both.colors.resize(32);
  both.weights.resize(4);
  CHECK(f.add(both) == "pixels 1+1 came twice");
  ComputationResult wide = pixels(1);
  wide.weight_bytes = 4;
  wide.weights.clear();
  append_weights(wide.weights, std::vector<std::uint32_t>{257, 257}, 4);
  CHECK(f.add(wide).empty());  // pixel 1 was not left placed
  cli::DeliveredFrame out;
  REQUIRE(f.finish(frame(1), out).empty());
  cli::FramePixels narrow(2, 1, PixelFormat::RgbaF32);
  ComputationResult with_empty = pixels(1);
  with_empty.ranges.push_back({2, 0});  // an empty range at the image's end
  REQUIRE(narrow.add(with_empty).empty());
  cli::DeliveredFrame from_narrow;
  REQUIRE(narrow.finish(frame(1), from_narrow).empty());
  CHECK(out.weights == from_narrow.weights);
  CHECK(out.colors == from_narrow.colors);
}
