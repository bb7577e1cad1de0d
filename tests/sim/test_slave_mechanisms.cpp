// The paper's slave mechanisms, one at a time: slave state machines wired
// together by hand, with the test choosing who runs and when. The wiring
// plays the master's one part in cooperation: it passes an accepting help
// reply on to the helper, as the master does once it has moved the pixels.
#include <doctest/doctest.h>

#include <map>

#include "proto/codec.h"
#include "slave/slave_core.h"
#include "tests/support/cluster_helpers.h"

using namespace vrc;
using namespace vrc::proto;

namespace {

constexpr std::uint32_t kW = 32, kH = 32;

// Slaves with ids 1..n in neighbour order; messages go through the real codec.
struct MiniNet {
  std::shared_ptr<const BrickedVolume> vol = test::shared_phantom(40, 8);
  std::vector<std::unique_ptr<slave::SlaveCore>> cores;
  std::vector<Message> to_master;
  std::map<std::string, int> count;    // message name -> sent
  std::vector<HelpReply> handed_over;  // accepting replies, as the master passed them on

  explicit MiniNet(int n, std::uint32_t processes = 40, std::uint32_t limit = 10, bool help_any = false) {
    JobSetup setup{7,
                   to_msg(vol->meta),
                   to_json(load_transfer_function("ct-skin-bone")).dump(),
                   to_msg(RenderSettings{}),
                   kW,
                   kH,
                   processes,
                   limit};
    setup.help_any_slave = help_any;
    for (int i = 0; i < n; ++i) {
      slave::SlaveOptions o;
      o.name = "s" + std::to_string(i + 1);
      cores.push_back(std::make_unique<slave::SlaveCore>(o));
      cores.back()->handle(0, Welcome{static_cast<SlaveId>(i + 1), 1000, 3}, slave::Link::Master);
      cores.back()->handle(0, setup, slave::Link::Master);
    }
    drain();
  }
  slave::SlaveCore& at(SlaveId id) { return *cores[id - 1]; }
  // The connection a message from slave `id` arrives on.
  static slave::Connection from(SlaveId id) { return {"s" + std::to_string(id), ""}; }
  std::vector<Peer> order() const {
    std::vector<Peer> p;
    for (std::size_t i = 0; i < cores.size(); ++i)
      p.push_back({static_cast<SlaveId>(i + 1), "tcp://s" + std::to_string(i + 1) + ":1", "s" + std::to_string(i + 1)});
    return p;
  }
  void give(SlaveId id, BrickId b) {
    VoxelData d = to_voxel_data(*vol->bricks.find(b), vol->meta.content_hash);
    d.sender = kMaster;
    at(id).handle(0, d, slave::Link::Master);
  }
  void give_all(SlaveId id) {
    for (BrickId b = 0; b < vol->meta.grid.brick_count(); ++b) give(id, b);
  }
  void start(SlaveId id, PixelRange r, std::uint32_t issue = 0) {
    OrbitSpec o;
    o.azimuth_deg = 20;
    at(id).handle(0, NewComputation{7, 1, to_msg(orbit_camera(vol->meta, o, 1.0)), r, order(), 1, issue, {}},
                  slave::Link::Master);
  }
  // What the slave has sent since last asked, without delivering it.
  std::vector<slave::Send> sent_by(SlaveId id) { return at(id).take_outbox(); }
  // Delivers messages until none are left (slaves do not compute meanwhile).
  void drain() {
    for (bool any = true; any;) {
      any = false;
      for (auto& c : cores)
        for (auto& s : c->take_outbox()) {
          any = true;
          count[message_name(s.msg)]++;
          auto d = decode(encode(s.msg));
          REQUIRE(d.message);
          if (const auto* r = std::get_if<HelpReply>(&*d.message); r && s.to == kMaster) {
            handed_over.push_back(*r);
            at(r->to).handle(0, *r, slave::Link::Master);
          } else if (s.to == kMaster) to_master.push_back(std::move(*d.message));
          else at(s.to).handle(0, std::move(*d.message), slave::Link::Neighbour, {c->name(), ""});
        }
    }
  }
  void run_until_idle(SlaveId id) {
    for (int i = 0; i < 100000 && at(id).runnable(); ++i) {
      at(id).run_round(0);
      drain();
    }
  }
  bool holds(SlaveId id, BrickId b) { return at(id).dataset(vol->meta.content_hash)->bricks.find(b) != nullptr; }
};

template <class M>
std::vector<M> of_type(const std::vector<Message>& ms) {
  std::vector<M> out;
  for (const auto& m : ms)
    if (auto* p = std::get_if<M>(&m)) out.push_back(*p);
  return out;
}

}  // namespace

TEST_CASE("MOVE hands a brick over and leaves the holder without it; a brick read this frame is only copied") {
  MiniNet net(2);
  net.give_all(2);
  net.start(2, {0, kW * kH});
  net.run_until_idle(2);  // slave 2 renders everything: its rays read the bricks they cross
  const BrickId read = [&] {
    for (BrickId b = 0; b < net.vol->meta.grid.brick_count(); ++b)
      if (!net.at(2).brick_movable(b)) return b;
    return kNoBrick;
  }();
  const BrickId unread = [&] {
    for (BrickId b = 0; b < net.vol->meta.grid.brick_count(); ++b)
      if (net.at(2).brick_movable(b)) return b;
    return kNoBrick;
  }();
  REQUIRE(read != kNoBrick);
  REQUIRE(unread != kNoBrick);
  const std::uint64_t ds = net.vol->meta.content_hash;
  net.at(2).handle(0, VoxelRequest{7, 1, ds, unread, 0, 1, 1}, slave::Link::Neighbour, MiniNet::from(1));
  net.at(2).handle(0, VoxelRequest{7, 1, ds, read, 0, 1, 1}, slave::Link::Neighbour, MiniNet::from(1));
  auto out = net.at(2).take_outbox();
  REQUIRE(out.size() == 2);
  const auto& moved = std::get<VoxelData>(out[0].msg);
  const auto& copied = std::get<VoxelData>(out[1].msg);
  CHECK(out[0].to == 1);
  CHECK(moved.moved);
  CHECK_FALSE(net.holds(2, unread));
  CHECK_FALSE(copied.moved);
  CHECK(net.holds(2, read));
  CHECK(net.at(2).stats().bricks_moved_out == 1);
  CHECK(net.at(2).stats().bricks_copied_out == 1);
  // COPY mode keeps the brick even when it is Movable.
  const BrickId other =
      unread + 1 < net.vol->meta.grid.brick_count() && net.at(2).brick_movable(unread + 1) ? unread + 1 : read;
  net.at(2).handle(0, VoxelRequest{7, 1, ds, other, 1, 1, 1}, slave::Link::Neighbour, MiniNet::from(1));
  CHECK_FALSE(std::get<VoxelData>(net.at(2).take_outbox().at(0).msg).moved);
  CHECK(net.holds(2, other));
}

TEST_CASE("a request goes to the master after max_forwards forwards, not to the far end of a long chain") {
  const std::uint32_t most = slave::SlaveOptions{}.max_forwards;
  MiniNet net(20);
  REQUIRE(most + 4 < 20);
  const BrickId b = 5;
  net.give(20, b);  // only the last slave holds it
  for (SlaveId id = 1; id <= 20; ++id) net.start(id, {0, 0});
  net.drain();
  net.to_master.clear();
  const std::uint64_t ds = net.vol->meta.content_hash;
  net.at(2).handle(0, VoxelRequest{7, 1, ds, b, 1, 1, 1}, slave::Link::Neighbour, MiniNet::from(1));
  net.drain();
  for (SlaveId id = 2; id <= most + 1; ++id) CHECK(net.at(id).stats().voxel_requests_forwarded == 1);
  CHECK(net.at(most + 2).stats().voxel_requests_forwarded == 0);
  CHECK(net.at(20).stats().voxel_requests_served == 0);
  const auto to_master = of_type<VoxelRequest>(net.to_master);
  REQUIRE(to_master.size() == 1);
  CHECK(to_master[0].origin == 1);
  CHECK(to_master[0].from == most + 1);
  CHECK(to_master[0].forwards == most);
}

TEST_CASE("a request the master sends on: a holder serves the origin, a slave without the brick sends it back") {
  MiniNet net(4);
  const BrickId b = 5;
  net.give(3, b);
  for (SlaveId id = 1; id <= 4; ++id) net.start(id, {0, 0});
  net.drain();
  net.to_master.clear();
  const std::uint64_t ds = net.vol->meta.content_hash;
  VoxelRequest on{7, 1, ds, b, 1, 1, kMaster};
  on.redirected = true;
  // Slave 3 holds it: the brick goes straight to the origin, slave 1.
  net.at(3).handle(0, on, slave::Link::Master);
  const auto served = net.at(3).take_outbox();
  REQUIRE(served.size() == 1);
  CHECK(served[0].to == 1);
  CHECK(std::get<VoxelData>(served[0].msg).brick == b);
  // Slave 2 does not: back to the master at once, not down the chain to 3.
  net.at(2).handle(0, on, slave::Link::Master);
  const auto back = net.at(2).take_outbox();
  REQUIRE(back.size() == 1);
  CHECK(back[0].to == kMaster);
  const auto& r = std::get<VoxelRequest>(back[0].msg);
  CHECK(r.redirected);
  CHECK(r.from == 2);
  CHECK(r.origin == 1);
  // From a neighbour it would be a forgery of the master's word: refused.
  const std::uint32_t rejected = net.at(4).rejected();
  net.at(4).handle(0, on, slave::Link::Neighbour, MiniNet::from(3));
  CHECK(net.at(4).take_outbox().empty());
  CHECK(net.at(4).rejected() == rejected + 1);
}

TEST_CASE("a slave that lacks a brick forwards the request; the far slave serves it; the chain's end asks the master") {
  MiniNet net(3);
  const BrickId b = 5, c = 6;
  net.give(3, b);
  for (SlaveId id : {1u, 2u, 3u}) net.start(id, {0, 0});
  net.drain();
  net.to_master.clear();
  const std::uint64_t ds = net.vol->meta.content_hash;
  // Slave 1 asks its down neighbour; 2 does not have it and passes it on to 3.
  net.at(2).handle(0, VoxelRequest{7, 1, ds, b, 1, 1, 1}, slave::Link::Neighbour, MiniNet::from(1));
  net.drain();
  CHECK(net.at(2).stats().voxel_requests_forwarded == 1);
  CHECK(net.at(3).stats().voxel_requests_served == 1);
  CHECK(net.count["VoxelData"] == 1);  // straight to slave 1 ...
  CHECK_FALSE(net.holds(1, b));        // ... which refuses it: the test, not slave 1, asked for it
  CHECK(net.at(1).rejected() == 1);
  CHECK(net.holds(3, b));  // COPY
  // Nobody has c: 3 is the end of the chain, so the master gets the request.
  net.at(2).handle(0, VoxelRequest{7, 1, ds, c, 1, 1, 1}, slave::Link::Neighbour, MiniNet::from(1));
  net.drain();
  const auto to_master = of_type<VoxelRequest>(net.to_master);
  REQUIRE(to_master.size() == 1);
  CHECK(to_master[0].brick == c);
  CHECK(to_master[0].origin == 1);
}

TEST_CASE("a brick is requested once however many processes wait for it") {
  MiniNet net(1, 40);
  net.start(1, {0, kW * kH});
  net.to_master.clear();
  for (int round = 0; round < 20; ++round) net.at(1).run_round(0);  // no data arrives meanwhile
  net.drain();
  const auto requests = of_type<VoxelRequest>(net.to_master);  // a lone slave asks the master
  REQUIRE(requests.size() > 0);
  std::map<BrickId, int> per_brick;
  for (const auto& r : requests) per_brick[r.brick]++;
  for (const auto& [brick, n] : per_brick) CHECK(n == 1);
  // Every waiting process resumes once the bricks arrive, and the frame completes.
  net.give_all(1);
  net.run_until_idle(1);
  CHECK(net.at(1).stats().computed == kW * kH);
}

TEST_CASE("a refused helper is notified when its neighbour gets work, then helps: work ripples over three slaves") {
  MiniNet net(3, 4, 10);
  for (SlaveId id : {1u, 2u, 3u}) net.give_all(id);
  // 1 has nothing, 2 a few pixels (below the limit), 3 a lot.
  net.start(1, {0, 0});
  net.start(2, {0, 5});
  net.start(3, {5, kW * kH - 5});
  net.drain();
  // 1 offered help to 2, which refused: too little left.
  CHECK(net.at(1).stats().help_offers_sent == 1);
  CHECK(net.at(1).stats().help_offers_refused == 1);
  // 2 finishes, is refused by 1 (idle), offers to 3, is given half of 3's
  // pixels, and so tells 1 there is work; 1 offers again and is given half of that.
  net.run_until_idle(2);
  CHECK(net.at(2).stats().notify_work_sent >= 1);
  CHECK(net.at(2).stats().help_offers_accepted >= 1);
  CHECK(net.at(1).stats().help_offers_sent >= 2);
  CHECK(net.at(1).stats().help_offers_accepted >= 1);
  CHECK(net.at(1).stats().pixels_received > 0);
  for (SlaveId id : {1u, 2u, 3u}) net.run_until_idle(id);
  // Slave 1 computed pixels of slave 3's range, two hops away.
  std::uint32_t from_3 = 0;
  for (const auto& r : of_type<ComputationResult>(net.to_master))
    if (r.from == 1)
      for (const auto& range : r.ranges)
        for (std::uint32_t p = range.first; p < range.first + range.count; ++p) from_3 += p >= 5;
  CHECK(from_3 > 0);
  std::uint32_t total = 0;
  for (SlaveId id : {1u, 2u, 3u}) total += net.at(id).stats().computed;
  CHECK(total == kW * kH);
}

TEST_CASE("after a re-issue, a help reply to an offer of the old assignment is stale: ignored, and nothing is lost") {
  MiniNet net(2);
  for (SlaveId id : {1u, 2u}) net.give_all(id);
  // Issue 0: slave 1 has nothing and offers help to 2, which accepts; the reply is still on its way...
  net.start(1, {0, 0});
  net.start(2, {0, kW * kH});
  const auto offer0 = net.sent_by(1);
  REQUIRE(offer0.size() == 1);
  REQUIRE(std::holds_alternative<HelpOffer>(offer0[0].msg));
  net.at(2).handle(0, offer0[0].msg, slave::Link::Neighbour, MiniNet::from(1));
  const auto reply0 = net.sent_by(2);
  REQUIRE(reply0.size() == 1);
  REQUIRE(std::get<HelpReply>(reply0[0].msg).accept);
  // ... when the master re-issues the frame (issue 1): slave 1 offers again and 2 accepts again.
  net.start(1, {0, 0}, 1);
  net.start(2, {0, kW * kH}, 1);
  const auto offer1 = net.sent_by(1);
  REQUIRE(offer1.size() == 1);
  net.at(2).handle(0, offer1[0].msg, slave::Link::Neighbour, MiniNet::from(1));
  const auto reply1 = net.sent_by(2);
  REQUIRE(reply1.size() == 1);
  const HelpReply fresh = std::get<HelpReply>(reply1[0].msg);
  REQUIRE(fresh.accept);
  // The old reply arrives first: it must not be taken for the answer to the new offer.
  net.at(1).handle(0, reply0[0].msg, slave::Link::Master);  // as the master passes it on
  CHECK(net.at(1).pixels_remaining() == 0);
  CHECK(net.at(1).stats().help_offers_accepted == 0);
  net.at(1).handle(0, fresh, slave::Link::Master);
  CHECK(net.at(1).pixels_remaining() == fresh.pixels.count);
  // An offer of the old assignment is refused, and takes nothing from the slave's pixels.
  const std::uint32_t left = net.at(2).pixels_remaining();
  net.at(2).handle(0, offer0[0].msg, slave::Link::Neighbour, MiniNet::from(1));
  const auto refusal = net.sent_by(2);
  REQUIRE(refusal.size() == 1);
  CHECK_FALSE(std::get<HelpReply>(refusal[0].msg).accept);
  CHECK(net.at(2).pixels_remaining() == left);
  // Every pixel of the new assignment is computed exactly once.
  net.drain();
  while (net.at(1).runnable() || net.at(2).runnable())
    for (SlaveId id : {1u, 2u}) net.run_until_idle(id);
  CHECK(net.at(1).stats().computed + net.at(2).stats().computed == kW * kH);
}

TEST_CASE(
    "with help from any slave (work stealing), a dry slave takes half of a far slave's pixels, from the far end") {
  for (const bool any : {false, true}) {
    CAPTURE(any);
    MiniNet net(3, 4, 10, any);
    for (SlaveId id : {1u, 2u, 3u}) net.give_all(id);
    // 3 has every pixel; 1, two slaves away, and 2 have none.
    net.start(3, {0, kW * kH});
    net.start(1, {0, 0});
    net.start(2, {0, 0});
    net.drain();
    const auto from_3_to_1 = std::find_if(net.handed_over.begin(), net.handed_over.end(),
                                          [](const HelpReply& r) { return r.from == 3 && r.to == 1; });
    if (!any) {
      // Neighbours only: 1 may ask 2 alone, and takes what 2 was given.
      CHECK(from_3_to_1 == net.handed_over.end());
      CHECK(net.at(1).stats().help_offers_refused >= 1);
    } else {
      REQUIRE(from_3_to_1 != net.handed_over.end());
      CHECK(from_3_to_1->pixels.count == kW * kH / 2);
      CHECK(from_3_to_1->pixels.first + from_3_to_1->pixels.count == kW * kH);  // not a neighbour: the far end
      CHECK(net.at(1).pixels_remaining() == kW * kH / 2);
    }
    // Each runs dry in turn; one that took help meanwhile runs again.
    for (int pass = 0;
         pass < 10 && std::any_of(net.cores.begin(), net.cores.end(), [](auto& c) { return c->runnable(); }); ++pass)
      for (SlaveId id : {1u, 2u, 3u}) net.run_until_idle(id);
    std::uint32_t total = 0;
    for (SlaveId id : {1u, 2u, 3u}) total += net.at(id).stats().computed;
    CHECK(total == kW * kH);
  }
}
