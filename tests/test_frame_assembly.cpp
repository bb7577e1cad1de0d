// The master's assembly of a frame from results of either weight width, and
// the owner runs it delivers: what was taken, in pixel order, joined.
#include <doctest/doctest.h>

#include <numeric>

#include "master/frame_assembly.h"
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
  CHECK(a.add(result(7, 3, 4, 70000), 1).empty());
  CHECK(a.add(result(0, 2, 2), 0).empty());
  CHECK(a.add(result(2, 1, 2), 0).empty());  // joins the run before it
  CHECK(a.add(result(3, 2, 4, 70000), 1).empty());
  CHECK(a.add(result(2, 4, 2), 2).empty());  // pixels 2..4 are held: only 5 is taken
  CHECK_FALSE(a.complete());
  CHECK(a.add(result(6, 1, 2), 0).empty());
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
  CHECK(a.add(three, 0) == "weights are 2 or 4 bytes a pixel");
  auto claims_narrow = result(0, 2, 4);
  claims_narrow.weight_bytes = 2;  // 8 bytes: four 16-bit weights for two pixels
  CHECK(a.add(claims_narrow, 0) == "colour or weight bytes do not match the pixel ranges");
  auto claims_wide = result(0, 2, 2);
  claims_wide.weight_bytes = 4;
  CHECK(a.add(claims_wide, 0) == "colour or weight bytes do not match the pixel ranges");
  CHECK(a.received() == 0);
  CHECK(a.owner_runs().empty());
}
