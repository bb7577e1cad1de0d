// The orbit job's client core (client/orbit_client.h) against a scripted
// master: what it sends, when, and what it hands the command.
#include <doctest/doctest.h>

#include "client/orbit_client.h"
#include "proto/pixel_packing.h"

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
FrameDelivery frame(std::uint32_t n, std::uint32_t width = 2) {
  return FrameDelivery{
      7,   n, width, 1, 1, std::vector<char>(width * 16, static_cast<char>(n)), {}, 2, std::vector<char>(width * 2),
      "{}"};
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
  FrameDelivery deflated = frame(2);
  deflate_pixels(deflated);
  c.handle(1.1, frame(1));
  c.handle(1.2, frame(1));  // a repeat
  c.handle(1.3, deflated);
  const auto frames = events_of<OrbitClient::Frame>(c);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].delivery.frame == 1);
  CHECK(frames[1].delivery.frame == 2);
  CHECK(frames[1].delivery.packing == kPlain);
  CHECK(frames[1].delivery.colors == frame(2).colors);
  c.handle(1.4, JobDone{7, 2});
  CHECK(c.take_events().size() == 1);
  CHECK(c.finished());
  CHECK_FALSE(c.cancel());  // over: nothing to cancel
}

TEST_CASE("the client core fails a job the master ends early, fails, or goes silent in; and says so once") {
  SUBCASE("ended early") {
    OrbitClient c = accepted();
    c.handle(1, frame(1));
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
    c.handle(1, frame(2));
    const auto failed = events_of<OrbitClient::Failed>(c);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0].why == "the master sent frame 2 (2x1) where frame 1 (2x1) was due");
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
