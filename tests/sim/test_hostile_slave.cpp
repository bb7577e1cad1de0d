// A slave refuses what it must not use (DESIGN.md, invariant 4): messages on
// the wrong link (a neighbour cannot set up jobs, the master does not offer
// help), frames outside the image or with a bad order, bricks nobody asked
// for or of the wrong shape, requests for bricks that do not exist, help
// from strangers, messages whose claimed sender is not their connection, and
// hand-overs that do not come through the master. Each refusal changes
// nothing, is counted by its reason, and good input still works.
#include <doctest/doctest.h>

#include "slave/slave_core.h"
#include "tests/support/cluster_helpers.h"
#include "tests/support/refusals.h"

using namespace vrc;
using namespace vrc::proto;
using slave::Connection;
using slave::Link;

namespace {

constexpr std::uint32_t kW = 16, kH = 16;
// The connections of the frame's other slaves, 1 (up) and 3 (down).
const Connection kFrom1{"s1", ""}, kFrom3{"s3", ""};

struct Slave {
  std::shared_ptr<const BrickedVolume> vol = test::shared_phantom(24, 8);
  slave::SlaveCore core;
  JobSetup setup{
      7, to_msg(vol->meta), to_json(load_transfer_function("ct-bone")).dump(), to_msg(RenderSettings{}), kW, kH, 4, 10};
  std::uint64_t ds = vol->meta.content_hash;

  // `authenticated`: as with CURVE on.
  explicit Slave(bool authenticated = false)
      : core([&] {
          slave::SlaveOptions o;
          o.name = "s2";
          o.authenticated = authenticated;
          return o;
        }()) {
    core.handle(0, Welcome{2, 1000, 3}, Link::Master);
    core.handle(0, setup, Link::Master);
    core.take_outbox();
  }
  // Frame 1 of job 7 with slaves 1, 2, 3 in order; this slave (2) takes `range`.
  NewComputation frame(PixelRange range, std::uint32_t number = 1) const {
    OrbitSpec o;
    return {7,
            number,
            to_msg(orbit_camera(vol->meta, o, 1.0)),
            range,
            {{1, "tcp://127.0.0.1:7001", "s1"}, {2, "tcp://127.0.0.1:7002", "s2"}, {3, "tcp://127.0.0.1:7003", "s3"}},
            1,
            0,
            {}};
  }
  VoxelData brick(BrickId b) const {
    VoxelData d = to_voxel_data(*vol->bricks.find(b), ds);
    d.job = 7;
    d.frame = 1;
    d.sender = 1;
    return d;
  }
  bool holds(BrickId b) { return core.dataset(ds)->bricks.find(b) != nullptr; }
};

template <class M>
std::vector<M> of_type(const std::vector<slave::Send>& out) {
  std::vector<M> v;
  for (const auto& s : out)
    if (auto* m = std::get_if<M>(&s.msg)) v.push_back(*m);
  return v;
}

}  // namespace

TEST_CASE("each link carries its own messages: neighbours cannot set up work, the master offers no help") {
  Slave s;
  s.core.handle(1, s.frame({0, 10}), Link::Neighbour);
  s.core.handle(1, s.setup, Link::Neighbour);
  s.core.handle(1, Welcome{9, 1, 1}, Link::Neighbour);
  s.core.handle(1, FrameEnd{7, 1}, Link::Neighbour);
  CHECK_FALSE(s.core.in_frame());
  CHECK(s.core.id() == 2);
  s.core.handle(1, s.frame({0, 10}), Link::Master);
  REQUIRE(s.core.in_frame());
  s.core.take_outbox();
  s.core.handle(1, HelpOffer{7, 1, 1}, Link::Master);
  s.core.handle(1, VoxelRequest{7, 1, s.ds, 0, 0, 1, 1}, Link::Master);
  s.core.handle(1, Hello{"x", "tcp://x:1", 1}, Link::Master);  // a message no slave takes
  CHECK(s.core.take_outbox().empty());
  CHECK(test::refusals(s.core) == "wrong_link 6, unexpected 1");
  CHECK(s.core.pixels_remaining() == 10);
}

TEST_CASE("a Welcome with a heartbeat of 0 or an impossible id is refused") {
  slave::SlaveCore core(slave::SlaveOptions{});
  core.handle(0, Welcome{3, 0, 3}, Link::Master);
  core.handle(0, Welcome{3, 1000, 0}, Link::Master);
  core.handle(0, Welcome{kMaster, 1000, 3}, Link::Master);
  CHECK_FALSE(core.registered());
  CHECK(test::refusals(core) == "invalid 3");
  core.handle(0, Welcome{3, 1000, 3}, Link::Master);
  CHECK(core.registered());
}

TEST_CASE("a job setup with an unknown pixel format is refused and reported to the master") {
  Slave s;
  JobSetup bad = s.setup;
  bad.job = 8;
  bad.pixel_format = 3;
  s.core.handle(1, bad, Link::Master);
  CHECK(test::refusals(s.core) == "bad_job 1");
  const auto errors = of_type<ErrorMsg>(s.core.take_outbox());
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].text.find("job 8: unknown pixel format") != std::string::npos);
  s.core.handle(1, s.frame({0, 10}), Link::Master);  // job 7 stands
  CHECK(s.core.in_frame());
}

TEST_CASE("frames outside the image, of unknown jobs, older ones, with a bad order or bad dealt bricks are refused") {
  Slave s;
  auto twice = s.frame({0, 10});
  twice.order.push_back({2, "tcp://127.0.0.1:7002", "s4"});
  auto same_name = s.frame({0, 10});
  same_name.order[0].name = "s3";
  auto bad_endpoint = s.frame({0, 10});
  bad_endpoint.order[0].endpoint = "not an endpoint";
  auto not_in_it = s.frame({0, 10});
  not_in_it.order.erase(not_in_it.order.begin() + 1);
  auto other_job = s.frame({0, 10});
  other_job.job = 8;
  auto no_such_brick = s.frame({0, 10});
  no_such_brick.dealt = {0, s.vol->meta.grid.brick_count()};
  auto too_many_bricks = s.frame({0, 10});
  too_many_bricks.dealt.assign(s.vol->meta.grid.brick_count() + 1, 0);
  auto no_order = s.frame({0, 10});  // an order "sent before" that never was
  no_order.order.clear();
  const NewComputation refused[] = {s.frame({kW * kH - 5, 6}),
                                    s.frame({0xffffffffu, 2}),
                                    twice,
                                    same_name,
                                    bad_endpoint,
                                    not_in_it,
                                    other_job,
                                    no_such_brick,
                                    too_many_bricks,
                                    no_order};
  for (const auto& f : refused) s.core.handle(1, f, Link::Master);
  CHECK_FALSE(s.core.in_frame());
  CHECK(test::refusals(s.core) == "bad_job 9, unknown_job 1");
  // The job's own refusals are reported to the master (so the job fails with the reason).
  CHECK(of_type<ErrorMsg>(s.core.take_outbox()).size() == 9);
  s.core.handle(1, s.frame({0, 10}, 2), Link::Master);
  REQUIRE(s.core.in_frame());
  s.core.handle(1, s.frame({0, 10}, 1), Link::Master);  // older than the frame in hand
  CHECK(test::refusals(s.core) == "bad_job 9, unknown_job 1, stale_frame 1");
  // Once the order of epoch 1 is in, frames of that epoch may come without it; of another, not.
  auto same_epoch = s.frame({0, 10}, 3);
  same_epoch.order.clear();
  s.core.handle(1, same_epoch, Link::Master);
  CHECK(test::refusals(s.core) == "bad_job 9, unknown_job 1, stale_frame 1");
  auto other_epoch = s.frame({0, 10}, 4);
  other_epoch.order.clear();
  other_epoch.order_epoch = 2;
  s.core.handle(1, other_epoch, Link::Master);
  CHECK(test::refusals(s.core) == "bad_job 10, unknown_job 1, stale_frame 1");
  const auto errors = of_type<ErrorMsg>(s.core.take_outbox());
  REQUIRE_FALSE(errors.empty());
  CHECK(errors.back().text.find("order (epoch 2) was never sent") != std::string::npos);
}

TEST_CASE("bricks from neighbours are taken only when asked for; bricks of the wrong shape never") {
  Slave s;
  s.core.handle(1, s.frame({0, kW * kH}), Link::Master);
  // It holds nothing, so its rays ask for bricks.
  for (int i = 0; i < 10000 && s.core.runnable(); ++i) s.core.run_round(1);
  const auto asked = of_type<VoxelRequest>(s.core.take_outbox());
  REQUIRE_FALSE(asked.empty());
  const BrickId wanted = asked[0].brick;
  BrickId unwanted = 0;
  while (std::any_of(asked.begin(), asked.end(), [&](const VoxelRequest& r) { return r.brick == unwanted; }))
    ++unwanted;
  REQUIRE(unwanted < s.vol->meta.grid.brick_count());

  s.core.handle(2, s.brick(unwanted), Link::Neighbour, kFrom1);
  CHECK_FALSE(s.holds(unwanted));
  auto wrong_size = s.brick(wanted);
  wrong_size.data.pop_back();
  auto wrong_id = s.brick(wanted);
  wrong_id.brick = s.vol->meta.grid.brick_count();
  auto wrong_origin = s.brick(wanted);
  wrong_origin.origin[0] += 1;
  auto other_dataset = s.brick(wanted);
  other_dataset.dataset += 1;
  for (const auto& d : {wrong_size, wrong_id, wrong_origin, other_dataset})
    s.core.handle(2, d, Link::Neighbour, kFrom1);
  CHECK_FALSE(s.holds(wanted));
  CHECK(test::refusals(s.core) == "bad_brick 2, unsolicited 3");
  s.core.handle(2, s.brick(wanted), Link::Neighbour, kFrom3);  // slave 1's brick from slave 3's connection
  CHECK(s.core.rejected(Refusal::ForgedSender) == 1);
  CHECK_FALSE(s.holds(wanted));
  s.core.handle(2, s.brick(wanted), Link::Neighbour, kFrom1);
  CHECK(s.holds(wanted));
  // The master may deal any brick of the job's dataset, as itself.
  s.core.handle(2, s.brick(unwanted), Link::Master);
  CHECK(s.core.rejected(Refusal::ForgedSender) == 2);
  auto dealt = s.brick(unwanted);
  dealt.sender = kMaster;
  s.core.handle(2, dealt, Link::Master);
  CHECK(s.holds(unwanted));
  CHECK(test::refusals(s.core) == "forged_sender 2, bad_brick 2, unsolicited 3");
}

TEST_CASE("requests for bricks that do not exist, in no mode, or for slaves not in the frame get no brick") {
  Slave s;
  auto dealt = s.brick(0);
  dealt.sender = kMaster;
  s.core.handle(1, dealt, Link::Master);
  s.core.handle(1, s.frame({0, 10}), Link::Master);
  s.core.take_outbox();
  const BrickId count = s.vol->meta.grid.brick_count();
  s.core.handle(1, VoxelRequest{7, 1, s.ds, count, 0, 1, 1}, Link::Neighbour, kFrom1);
  s.core.handle(1, VoxelRequest{7, 1, s.ds, 0, 2, 1, 1}, Link::Neighbour, kFrom1);
  CHECK(s.core.take_outbox().empty());
  CHECK(test::refusals(s.core) == "bad_brick 2");
  // For a slave that is not in the frame (never named, or lost), nothing is
  // sent or passed on: bricks would queue to nobody.
  s.core.handle(1, VoxelRequest{7, 1, s.ds, 0, 0, 99, 1}, Link::Neighbour, kFrom1);
  CHECK(s.core.take_outbox().empty());
  CHECK(s.core.rejected(Refusal::UnknownPeer) == 1);
  CHECK(s.holds(0));
  s.core.handle(1, VoxelRequest{7, 1, s.ds, 0, 1, 1, 1}, Link::Neighbour, kFrom1);
  auto out = s.core.take_outbox();
  REQUIRE(out.size() == 1);
  CHECK(out[0].to == 1);
  CHECK(std::get<VoxelData>(out[0].msg).brick == 0);
}

TEST_CASE(
    "help from strangers or forged senders gets no answer; an acceptance goes to the master; a reply handing over "
    "pixels outside the image is refused") {
  Slave s;
  s.core.handle(1, s.frame({0, 100}), Link::Master);
  s.core.take_outbox();
  s.core.handle(1, HelpOffer{7, 1, 99}, Link::Neighbour, {"s99", ""});  // no slave of the frame
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour, {"intruder", ""});
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour, kFrom1);  // slave 1 speaking for slave 3
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour);          // no routing id at all
  CHECK(s.core.take_outbox().empty());
  CHECK(s.core.rejected(Refusal::UnknownSender) == 3);
  CHECK(s.core.rejected(Refusal::ForgedSender) == 1);
  CHECK(s.core.pixels_remaining() == 100);
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour, kFrom3);  // the down neighbour: half of the 100 pixels
  const auto out = s.core.take_outbox();
  REQUIRE(out.size() == 1);
  CHECK(out[0].to == kMaster);  // which hands them over and passes the reply on
  const auto& reply = std::get<HelpReply>(out[0].msg);
  CHECK(reply.accept);
  CHECK(reply.pixels.count == 50);
  CHECK(reply.to == 3);

  // A slave done with its pixels offers help and takes only a range inside the image.
  Slave idle;
  idle.core.handle(1, idle.frame({0, 0}), Link::Master);
  const auto offers = of_type<HelpOffer>(idle.core.take_outbox());
  REQUIRE(offers.size() == 1);
  REQUIRE(offers[0].from == 2);
  const HelpReply outside{7, 1, 1, true, {kW * kH - 1, 2}, 0, 2};
  idle.core.handle(1, outside, Link::Master);
  CHECK(idle.core.pixels_remaining() == 0);
  CHECK(test::refusals(idle.core) == "bad_pixels 1");
  // Pixels are handed over only through the master: the neighbour's own acceptance is refused.
  HelpReply direct = outside;
  direct.pixels = {0, 10};
  idle.core.handle(1, direct, Link::Neighbour, kFrom1);
  CHECK(idle.core.rejected(Refusal::WrongLink) == 1);
  CHECK(idle.core.pixels_remaining() == 0);
  idle.core.handle(1, direct, Link::Master);
  CHECK(idle.core.pixels_remaining() == 10);
}

TEST_CASE("with CURVE, a neighbour's message must come with the key listed for the slave its connection names") {
  Slave s(true);
  s.core.handle(1, s.frame({0, 100}), Link::Master);
  s.core.take_outbox();
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour, {"s3", "slave s1"});  // s1's key, taking s3's name
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour, {"s3", "client alice"});
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour, {"s3", ""});
  CHECK(s.core.rejected(Refusal::WrongRole) == 3);
  CHECK(s.core.take_outbox().empty());
  s.core.handle(1, HelpOffer{7, 1, 3}, Link::Neighbour, {"s3", "slave s3"});
  CHECK(of_type<HelpReply>(s.core.take_outbox()).size() == 1);
}

TEST_CASE(
    "a slave the master keeps refusing (its name is taken) gives up; one refused once and then welcomed does not") {
  slave::SlaveOptions o;
  o.name = "s2";
  slave::SlaveCore core(o);
  core.start(0);
  core.handle(0.1, ErrorMsg{"the name 's2' is taken by a live slave reached at tcp://h:1"}, Link::Master);
  core.handle(3.5, Welcome{2, 1000, 3}, Link::Master);  // its predecessor's liveness ran out: in
  CHECK(core.refused().empty());
  CHECK(core.registered());
  // Welcomed, it takes no such report; after a re-Hello, four refusals in a row end it.
  core.handle(4, ErrorMsg{"no"}, Link::Master);
  CHECK(test::refusals(core) == "unexpected 1");
  core.tick(10);  // the master silent: Hello again
  CHECK(core.hellos() == 2);
  for (int i = 0; i < 3; ++i) core.handle(11 + i, ErrorMsg{"the name 's2' is taken \x1b[2J"}, Link::Master);
  CHECK(core.refused().empty());
  core.handle(15, ErrorMsg{"the name 's2' is taken \x1b[2J"}, Link::Master);
  CHECK(core.refused() == "the name 's2' is taken \\x1b[2J");
}
