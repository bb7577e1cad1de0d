// The master's assembly of a frame from results of either weight width, the
// owner runs it delivers (what was taken, in pixel order, joined), and its
// ledger: a pixel is taken only from the slave responsible for it, once.
#include <doctest/doctest.h>

#include <numeric>

#include "master/frame_assembly.h"
#include "proto/pixel_packing.h"
#include "proto/pixel_weights.h"

using namespace vrc;
using vrc::master::FrameAssembly;

namespace {

// A result of pixels [first, first + count) whose weights are pixel + extra.
proto::ComputationResult result(std::uint32_t first, std::uint32_t count, std::uint8_t bytes, std::uint32_t extra = 0) {
  proto::ComputationResult r{1, 1, 0, {{first, count}}, std::vector<char>(std::size_t{count} * 3, 'c'), bytes, {}};
  std::vector<std::uint32_t> w(count);
  std::iota(w.begin(), w.end(), first + extra);
  proto::append_weights(r.weights, w, bytes);
  return r;
}

std::vector<std::array<std::uint32_t, 3>> runs(const FrameAssembly& a) {
  std::vector<std::array<std::uint32_t, 3>> out;
  for (const auto& r : a.owner_runs()) out.push_back({r.first, r.count, r.position});
  return out;
}

}  // namespace

TEST_CASE("results in 16- and 32-bit weights assemble into full weights and joined owner runs") {
  FrameAssembly a(5, 2, PixelFormat::Rgb8);
  a.assign({0, 3}, 0);
  a.assign({3, 2}, 1);
  a.assign({7, 3}, 1);
  a.assign({6, 1}, 0);
  a.assign({2, 4}, 2);  // a re-issue: pixel 2 keeps 0 as its backup, 3 and 4 keep 1
  CHECK(a.outstanding(0) == 3);
  CHECK(a.outstanding(2) == 4);
  CHECK(a.add(result(7, 3, 4, 70000), 1).taken == 3);
  CHECK(a.add(result(0, 2, 2), 0).taken == 2);
  CHECK(a.add(result(2, 1, 2), 0).taken == 1);  // as the backup; joins the run before it
  CHECK(a.add(result(3, 2, 4, 70000), 1).taken == 2);
  const auto late = a.add(result(2, 4, 2), 2);  // pixels 2..4 are held: only 5 is taken
  CHECK(late.taken == 1);
  CHECK(late.held_already == 3);
  CHECK(a.outstanding(2) == 0);
  CHECK_FALSE(a.complete());
  CHECK(a.add(result(6, 1, 2), 0).taken == 1);
  REQUIRE(a.complete());
  CHECK(a.computed_by(0) == 4);
  CHECK(a.computed_by(1) == 5);
  CHECK(a.computed_by(2) == 1);
  CHECK(a.weights() == std::vector<std::uint32_t>{0, 1, 2, 70003, 70004, 5, 6, 70007, 70008, 70009});
  using Run = std::array<std::uint32_t, 3>;
  CHECK(runs(a) == std::vector<Run>{{0, 3, 0}, {3, 2, 1}, {5, 1, 2}, {6, 1, 0}, {7, 3, 1}});
}

TEST_CASE("a result whose weight width or weight bytes do not fit its ranges is taken not at all") {
  FrameAssembly a(4, 1, PixelFormat::Rgb8);
  auto three = result(0, 2, 2);
  three.weight_bytes = 3;
  three.weights.resize(6);
  CHECK(a.add(three, 0).error == "weights are 2 or 4 bytes a pixel");
  auto claims_narrow = result(0, 2, 4);
  claims_narrow.weight_bytes = 2;  // 8 bytes: four 16-bit weights for two pixels
  CHECK(a.add(claims_narrow, 0).error == "colour or weight bytes do not match the pixel ranges");
  auto claims_wide = result(0, 2, 2);
  claims_wide.weight_bytes = 4;
  CHECK(a.add(claims_wide, 0).error == "colour or weight bytes do not match the pixel ranges");
  CHECK(a.received() == 0);
  CHECK(a.owner_runs().empty());
}

TEST_CASE("a pixel comes only from the slave responsible for it: any other slave's copy is refused and counted") {
  FrameAssembly a(4, 2, PixelFormat::Rgb8);
  a.assign({0, 4}, 0);
  a.assign({4, 4}, 1);
  const auto liar = a.add(result(0, 8, 2), 1);  // slave 1 sends every pixel of the frame
  CHECK(liar.taken == 4);
  CHECK(liar.not_responsible == 4);
  CHECK(a.outstanding(0) == 4);
  CHECK(a.outstanding(1) == 0);
  CHECK(a.computed_by(1) == 4);
  CHECK(a.add(result(0, 4, 2), 0).taken == 4);
  CHECK(a.add(result(0, 4, 2), 0).held_already == 4);  // once
  CHECK(a.complete());
}

TEST_CASE("a hand-over moves only pixels the giver holds the responsibility for") {
  FrameAssembly a(8, 1, PixelFormat::Rgb8);
  a.assign({0, 4}, 0);
  a.assign({4, 4}, 1);
  CHECK_FALSE(a.hand_over({2, 4}, 0, 1));  // 4 and 5 are not 0's to give
  CHECK_FALSE(a.hand_over({6, 4}, 1, 0));  // beyond the image
  CHECK_FALSE(a.hand_over({0, 2}, 0, 0));
  CHECK(a.outstanding(0) == 4);
  REQUIRE(a.add(result(2, 1, 2), 0).taken == 1);
  CHECK(a.hand_over({2, 2}, 0, 1));  // pixel 2 is held already: only 3 moves
  CHECK(a.outstanding(0) == 2);
  CHECK(a.outstanding(1) == 5);
  CHECK(a.add(result(3, 1, 2), 0).not_responsible == 1);  // the giver gave it away
  CHECK(a.add(result(3, 1, 2), 1).taken == 1);
}

TEST_CASE("a distrusted slave's pixels fall to their backups, and it may send none") {
  FrameAssembly a(6, 1, PixelFormat::Rgb8);
  a.assign({0, 6}, 0);
  a.assign({3, 3}, 1);  // 0 stays the backup of 3..5
  a.distrust(1);
  CHECK(a.outstanding(1) == 0);
  CHECK(a.outstanding(0) == 6);
  CHECK(a.add(result(3, 3, 2), 1).not_responsible == 3);
  a.distrust(0);
  CHECK(a.outstanding(0) == 0);
  CHECK(a.add(result(0, 6, 2), 0).not_responsible == 6);
  a.assign({0, 6}, 2);
  CHECK(a.outstanding(2) == 6);
  CHECK(a.add(result(0, 6, 2), 2).taken == 6);
  CHECK(a.complete());
}

TEST_CASE("a restarted assembly holds nothing and trusts no one, and assembles the next frame as a new one would") {
  FrameAssembly a(5, 2, PixelFormat::Rgb8);
  a.assign({0, 10}, 0);
  REQUIRE(a.add(result(0, 10, 4), 0).taken == 10);
  REQUIRE(a.complete());
  a.restart();
  CHECK(a.received() == 0);
  CHECK(a.computed_by(0) == 0);
  CHECK(a.owner_runs().empty());
  // Nobody is responsible until assigned: the last frame's owner is refused.
  CHECK(a.add(result(0, 2, 2), 0).not_responsible == 2);
  a.assign({0, 4}, 1);
  a.assign({4, 6}, 2);
  CHECK(a.outstanding(0) == 0);
  CHECK(a.outstanding(1) == 4);
  CHECK(a.add(result(4, 6, 2, 100), 2).taken == 6);
  CHECK(a.add(result(0, 4, 4, 100), 1).taken == 4);
  REQUIRE(a.complete());
  CHECK(a.weights() == std::vector<std::uint32_t>{100, 101, 102, 103, 104, 105, 106, 107, 108, 109});
  using Run = std::array<std::uint32_t, 3>;
  CHECK(runs(a) == std::vector<Run>{{0, 4, 1}, {4, 6, 2}});
}

TEST_CASE("a result taken in part goes on to the client cut to the pixels taken, in its own order") {
  FrameAssembly a(5, 2, PixelFormat::Rgb8);
  a.assign({0, 10}, 0);
  REQUIRE(a.add(result(2, 3, 2), 0).taken == 3);  // pixels 2..4 are held
  a.assign({0, 10}, 1);                           // a re-issue: 0 stays the backup
  // Slave 0's late result of pixels 0..7 (colour bytes by pixel) and another range of 8..9.
  proto::ComputationResult r = result(0, 8, 2);
  r.ranges.push_back({8, 2});
  r.colors.resize(30);
  for (std::size_t i = 0; i < r.colors.size(); ++i) r.colors[i] = static_cast<char>(i / 3);
  proto::append_weights(r.weights, std::vector<std::uint32_t>{8, 9}, 2);
  const FrameAssembly::Taken t = a.add(r, 0);
  REQUIRE(t.taken == 7);
  CHECK(t.held_already == 3);
  const proto::ComputationResult cut = a.only_taken(r, t);
  // 0..1, then 5..7 and 8..9, which continue one another: one range.
  REQUIRE(cut.ranges.size() == 2);
  CHECK(cut.ranges[0].first == 0);
  CHECK(cut.ranges[0].count == 2);
  CHECK(cut.ranges[1].first == 5);
  CHECK(cut.ranges[1].count == 5);
  std::vector<char> colors;
  for (char p : {0, 1, 5, 6, 7, 8, 9}) colors.insert(colors.end(), 3, p);
  CHECK(cut.colors == colors);
  std::vector<std::uint32_t> w(7);
  proto::read_weights(cut.weights.data(), cut.weight_bytes, w);
  CHECK(w == std::vector<std::uint32_t>{0, 1, 5, 6, 7, 8, 9});
  CHECK(cut.packing == proto::kPlain);
  CHECK(a.complete());
}
