// Every inbound message is checked before use (DESIGN.md, invariant 4).
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "common/volume/synthetic_volumes.h"
#include "proto/codec.h"
#include "proto/convert.h"
#include "proto/pixel_packing.h"
#include "proto/pixel_weights.h"

using namespace vrc::proto;

TEST_CASE("every message type survives encoding") {
  ComputationResult r{3, 2, 1, {{10, 2}, {20, 1}}, std::vector<char>(48, 'x'), 4, std::vector<char>(12, 'y')};
  auto d = decode(encode(r));
  REQUIRE(d.message);
  const auto& back = std::get<ComputationResult>(*d.message);
  CHECK(back.ranges.size() == 2);
  CHECK(back.ranges[1].first == 20);
  CHECK(back.colors == r.colors);
  Message all[] = {Hello{"a", "tcp://x:1", 40},
                   Welcome{},
                   Heartbeat{},
                   SubmitJob{},
                   JobAccepted{},
                   JobRejected{"no"},
                   FrameDelivery{},
                   JobDone{},
                   JobFailed{},
                   JobSetup{},
                   NewComputation{},
                   FrameEnd{},
                   VoxelRequest{},
                   VoxelData{},
                   HelpOffer{},
                   HelpReply{},
                   NotifyWork{},
                   ComputationResult{},
                   FrameStats{},
                   ErrorMsg{},
                   Goodbye{},
                   CancelJob{},
                   StatusRequest{},
                   StatusReport{},
                   JobQueued{},
                   JobEnded{},
                   DealReceived{}};
  for (const auto& m : all) {
    auto x = decode(encode(m));
    CAPTURE(message_name(m));
    REQUIRE(x.message);
    CHECK(x.message->index() == m.index());
  }
}

TEST_CASE("the messages for failures and status: fields survive, type numbers are appended after Error") {
  // The variant's order is the wire's type number: new messages go at the end.
  CHECK(Message(ErrorMsg{}).index() == 19);
  CHECK(Message(Goodbye{}).index() == 20);
  CHECK(Message(CancelJob{}).index() == 21);
  CHECK(Message(StatusRequest{}).index() == 22);
  CHECK(Message(StatusReport{}).index() == 23);
  CHECK(std::string(message_name(StatusReport{})) == "StatusReport");
  CHECK(Message(JobQueued{}).index() == 24);
  CHECK(Message(JobEnded{}).index() == 25);
  CHECK(std::get<JobEnded>(*decode(encode(JobEnded{9})).message).job == 9);
  CHECK(Message(DealReceived{}).index() == 26);
  const auto dr = std::get<DealReceived>(*decode(encode(DealReceived{9, 3, 1234567890123})).message);
  CHECK(dr.job == 9);
  CHECK(dr.from == 3);
  CHECK(dr.bytes == 1234567890123);

  CHECK(std::get<CancelJob>(*decode(encode(CancelJob{42})).message).job == 42);
  const auto accepted = std::get<JobAccepted>(*decode(encode(JobAccepted{1, 2, 3, 250, 4})).message);
  CHECK(accepted.heartbeat_ms == 250);
  CHECK(accepted.liveness == 4);
  NewComputation nc;
  nc.issue = 3;
  nc.dealt = {5, 1, 4};
  const auto nc_back = std::get<NewComputation>(*decode(encode(nc)).message);
  CHECK(nc_back.issue == 3);
  CHECK(nc_back.dealt == nc.dealt);
  CHECK(std::get<HelpOffer>(*decode(encode(HelpOffer{1, 2, 3, 5})).message).issue == 5);
  CHECK(std::get<HelpReply>(*decode(encode(HelpReply{1, 2, 3, true, {4, 5}, 6})).message).issue == 6);
  CHECK(std::get<NotifyWork>(*decode(encode(NotifyWork{1, 2, 3, 7})).message).issue == 7);

  StatusReport r{1000, 3, 9, 4, 35, 1, {}, {{"wrong_link", 2}}};
  SlaveStatus s;
  s.id = 2;
  s.name = "workstation";
  s.alive = true;
  s.silent_s = 0.25;
  s.bricks_held = 17;
  s.last_job = 9;
  s.last_frame = 3;
  s.computed = 1234;
  s.stats_reported = true;
  s.last.cost = 99;
  r.slaves = {s};
  const auto back = std::get<StatusReport>(*decode(encode(r)).message);
  CHECK(back.job == 9);
  CHECK(back.frames == 35);
  CHECK(back.rejected == std::map<std::string, std::uint64_t>{{"wrong_link", 2}});
  REQUIRE(back.slaves.size() == 1);
  CHECK(back.slaves[0].name == "workstation");
  CHECK(back.slaves[0].silent_s == 0.25);
  CHECK(back.slaves[0].bricks_held == 17);
  CHECK(back.slaves[0].computed == 1234);
  CHECK(back.slaves[0].last.cost == 99);
}

TEST_CASE("malformed messages come back as errors, never as exceptions") {
  const std::string good = encode(HelpOffer{1, 2, 3});
  CHECK(decode("").error.size() > 0);
  CHECK(decode("\xc1").error.size() > 0);
  CHECK(decode(good.substr(0, good.size() - 1)).error.size() > 0);  // truncated
  CHECK(decode(good + "x").error.find("trailing") != std::string::npos);
  // Wrong version, unknown type, wrong field types.
  msgpack::sbuffer b1;
  msgpack::pack(b1, std::make_tuple(99, 14, std::make_tuple(1, 2, 3)));
  CHECK(decode(std::string(b1.data(), b1.size())).error.find("protocol version 99") != std::string::npos);
  msgpack::sbuffer b2;
  msgpack::pack(b2, std::make_tuple(kProtocolVersion, 200, std::make_tuple(1)));
  CHECK(decode(std::string(b2.data(), b2.size())).error.find("unknown message type") != std::string::npos);
  msgpack::sbuffer b3;
  msgpack::pack(b3, std::make_tuple(kProtocolVersion, 14, std::make_tuple("job", "frame", "from")));
  CHECK(decode(std::string(b3.data(), b3.size())).error.find("malformed") != std::string::npos);
  // Over the size limit.
  CHECK(decode(good, 4).error.find("over the limit") != std::string::npos);
  // A few bytes claiming a gigantic array do not allocate it.
  const std::string huge("\x93\x01\x0e\xdd\xff\xff\xff\xff", 8);
  CHECK_FALSE(decode(huge).message);
}

TEST_CASE("random and mutated bytes never crash the decoder") {
  std::mt19937 rng(3);
  const std::string seeds[] = {
      encode(VoxelRequest{1, 2, 3, 4, 0, 5, 6}),
      encode(ComputationResult{1, 1, 1, {{0, 1}}, std::vector<char>(16), 4, std::vector<char>(4)}),
      encode(SubmitJob{})};
  int decoded = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string s = seeds[i % 3];
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) s[rng() % s.size()] = static_cast<char>(rng());
    if (rng() % 4 == 0) s.resize(rng() % s.size());
    decoded += decode(s).message.has_value();
  }
  CHECK(decoded < 20000);  // most mutations are refused; none threw
}

TEST_CASE("wire conversions refuse out-of-range values") {
  CameraMsg c;
  c.fov_deg = 200;
  CHECK_THROWS_AS(from_msg(c), ProtocolError);
  SettingsMsg s;
  s.early_termination = 2;
  CHECK_THROWS_AS(from_msg(s), ProtocolError);
  VolumeMetaMsg m;
  m.dims = {4, 4};
  CHECK_THROWS_AS(from_msg(m), ProtocolError);
  // Border ranges (pre-integration's skipping) arrive as sent, and must hold their blocks' ranges.
  const vrc::BrickedVolume vol = vrc::make_bricks(vrc::shepp_logan_volume(12), 4);
  VolumeMetaMsg good = to_msg(vol.meta);
  const vrc::VolumeMeta back = from_msg(good);
  REQUIRE(back.block_border_ranges.size() == vol.meta.block_border_ranges.size());
  for (std::size_t i = 0; i < back.block_border_ranges.size(); ++i) {
    CHECK(back.block_border_ranges[i].min == vol.meta.block_border_ranges[i].min);
    CHECK(back.block_border_ranges[i].max == vol.meta.block_border_ranges[i].max);
  }
  // The tables travel deflated; plain ones are taken too, and checked alike.
  REQUIRE(good.packing == kDeflated);
  const std::size_t table = vol.meta.block_ranges.size() * sizeof(vrc::BrickRange);
  CHECK(good.block_ranges.size() < table);
  VolumeMetaMsg plain = good;
  REQUIRE(unpack_pixels(plain.block_ranges, plain.block_border_ranges, plain.packing, table, table).empty());
  CHECK(from_msg(plain).content_hash == vol.meta.content_hash);
  // A border that misses its block's minimum.
  VolumeMetaMsg bad = plain;
  float lo = 0;
  std::memcpy(&lo, bad.block_ranges.data(), sizeof lo);
  lo += 1.0f;
  std::memcpy(bad.block_border_ranges.data(), &lo, sizeof lo);
  CHECK_THROWS_AS(from_msg(bad), ProtocolError);
  bad = plain;
  bad.block_ranges.pop_back();  // not a whole number of ranges
  CHECK_THROWS_AS(from_msg(bad), ProtocolError);
  // Deflated tables that inflate to a byte more than the grid's, or that are not zlib.
  bad = plain;
  bad.block_ranges.push_back(0);
  deflate_pixels(bad.block_ranges, bad.block_border_ranges, bad.packing);
  CHECK_THROWS_AS(from_msg(bad), ProtocolError);
  bad = good;
  bad.block_ranges.assign(64, 'x');
  CHECK_THROWS_AS(from_msg(bad), ProtocolError);
  // A small message claiming a grid whose tables would take gigabytes, deflated from nothing.
  bad = good;
  bad.dims = {1 << 20, 1 << 10, 1 << 4};
  bad.brick_size = 1;
  CHECK_THROWS_AS(from_msg(bad), ProtocolError);
}

TEST_CASE("every blend mode travels as its row of the blend table, and none beyond it does") {
  vrc::RenderSettings s;
  CHECK_FALSE(from_msg(to_msg(s)).blend.has_value());  // the transfer function's
  for (const vrc::BlendMode& m : vrc::kBlendModes) {
    s.blend = m.blend;
    CAPTURE(m.name);
    CHECK(from_msg(to_msg(s)).blend == m.blend);
  }
  SettingsMsg beyond = to_msg(s);
  beyond.blend = static_cast<std::uint8_t>(vrc::kBlendModes.size() + 1);
  CHECK_THROWS_AS(from_msg(beyond), ProtocolError);
}

TEST_CASE("weights travel in 16 bits when all fit, else 32; both widths and the owner runs survive encoding") {
  CHECK(weight_bytes_for(0) == 2);
  CHECK(weight_bytes_for(65535) == 2);
  CHECK(weight_bytes_for(65536) == 4);
  CHECK_FALSE(valid_weight_bytes(0));
  CHECK_FALSE(valid_weight_bytes(3));
  const std::vector<std::uint32_t> narrow{0, 1, 655, 65535}, wide{7, 65536, 0xffffffffu, 3};
  for (const auto& w : {narrow, wide}) {
    const std::uint8_t bytes = weight_bytes_for(*std::max_element(w.begin(), w.end()));
    ComputationResult r{3, 2, 1, {{10, 4}}, std::vector<char>(12, 'c'), bytes, {}};
    append_weights(r.weights, w, bytes);
    CHECK(r.weights.size() == w.size() * bytes);
    const auto back = std::get<ComputationResult>(*decode(encode(r)).message);
    CHECK(back.weight_bytes == bytes);
    std::vector<std::uint32_t> read(w.size());
    read_weights(back.weights.data(), back.weight_bytes, read);
    CHECK(read == w);
  }
  FrameDelivery d{1, 2, 3, 1, 0, {{0, 2, 1}, {2, 1, 70000}}, "{}"};
  const auto back = std::get<FrameDelivery>(*decode(encode(d)).message);
  REQUIRE(back.owners.size() == 2);
  CHECK(back.owners[1].first == 2);
  CHECK(back.owners[1].count == 1);
  CHECK(back.owners[1].position == 70000);  // positions past a byte (protocol 10)
}

TEST_CASE("pixels packed by deflate and by LZ4 unpack to the same bytes, and only to exactly the bytes promised") {
  std::vector<char> colors(3000, 0), weights(2000, 4);
  for (std::size_t i = 0; i < colors.size(); i += 7) colors[i] = static_cast<char>(i);
  for (const std::uint8_t how : {kPlain, kDeflated, kLz4}) {
    CAPTURE(int{how});
    std::vector<char> c = colors, w = weights, empty_c, empty_w;
    std::uint8_t packing = kPlain, empty_packing = kPlain;
    pack_pixels(c, w, packing, how);
    CHECK(packing == how);
    if (how != kPlain) CHECK(c.size() + w.size() < (colors.size() + weights.size()) / 2);
    std::vector<char> c2 = c, w2 = w;
    std::uint8_t p2 = packing;
    REQUIRE(unpack_pixels(c2, w2, p2, colors.size(), weights.size()).empty());
    CHECK(p2 == kPlain);
    CHECK(c2 == colors);
    CHECK(w2 == weights);
    // A result with no pixels packs and unpacks too.
    pack_pixels(empty_c, empty_w, empty_packing, how);
    CHECK(unpack_pixels(empty_c, empty_w, empty_packing, 0, 0).empty());
    CHECK(empty_c.empty());
    if (how == kPlain) continue;
    // A byte more or less than promised, or bytes of no packing, are refused and left alone.
    for (const std::size_t promised : {colors.size() - 1, colors.size() + 1}) {
      c2 = c, w2 = w, p2 = packing;
      CHECK(unpack_pixels(c2, w2, p2, promised, weights.size()).find("do not unpack") != std::string::npos);
      CHECK(p2 == how);
    }
    c2.assign(100, 'x'), w2 = w, p2 = packing;
    CHECK_FALSE(unpack_pixels(c2, w2, p2, colors.size(), weights.size()).empty());
  }
  std::vector<char> c = colors, w = weights;
  std::uint8_t unknown = 9;
  CHECK(unpack_pixels(c, w, unknown, colors.size(), weights.size()) == "unknown packing 9");
}
