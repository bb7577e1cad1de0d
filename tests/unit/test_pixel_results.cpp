// A slave's finished pixels, kept by pixel: what a batch sends is every
// finished pixel not yet sent, as runs, whatever order the rays finished in.
#include <doctest/doctest.h>

#include "proto/pixel_weights.h"
#include "slave/pixel_results.h"

using namespace vrc;
using vrc::slave::PixelResults;

namespace {

struct Batch {
  std::vector<std::array<std::uint32_t, 2>> ranges;
  std::vector<std::uint8_t> colors;
  std::vector<std::uint32_t> weights;
  std::uint8_t weight_bytes;
};

Batch take(PixelResults& results, std::size_t max_pixels = 1 << 20) {
  proto::ComputationResult r;
  results.take(r, max_pixels);
  Batch b;
  for (const auto& x : r.ranges) b.ranges.push_back({x.first, x.count});
  b.colors.assign(r.colors.begin(), r.colors.end());
  b.weight_bytes = r.weight_bytes;
  b.weights.resize(r.weights.size() / r.weight_bytes);
  proto::read_weights(r.weights.data(), r.weight_bytes, b.weights);
  return b;
}

// Pixel p's colour is p / 255 in red, its cost 10 * p.
void put(PixelResults& results, std::uint32_t p, std::uint32_t cost_scale = 10) {
  results.put(p, {static_cast<float>(p) / 255.0f, 0.0f, 1.0f, 1.0f}, cost_scale * p);
}

using Ranges = std::vector<std::array<std::uint32_t, 2>>;

}  // namespace

TEST_CASE("finished pixels go once each, as runs in pixel order, in 16 bits when they fit") {
  PixelResults results(PixelFormat::Rgb8);
  results.open({100, 20});
  for (std::uint32_t p : {103u, 100u, 101u, 105u, 104u}) put(results, p);
  CHECK(results.unsent() == 5);
  const Batch a = take(results);
  CHECK(results.unsent() == 0);
  CHECK(a.ranges == Ranges{{100, 2}, {103, 3}});
  CHECK(a.weight_bytes == 2);
  CHECK(a.weights == std::vector<std::uint32_t>{1000, 1010, 1030, 1040, 1050});
  CHECK(a.colors == std::vector<std::uint8_t>{100, 0, 255, 101, 0, 255, 103, 0, 255, 104, 0, 255, 105, 0, 255});
  // Pixel 102 finishes late; the next batch holds it and the new ones, and nothing sent before.
  put(results, 102);
  put(results, 106, 1000);  // 106000: past 16 bits
  const Batch b = take(results);
  CHECK(b.ranges == Ranges{{102, 1}, {106, 1}});
  CHECK(b.weight_bytes == 4);
  CHECK(b.weights == std::vector<std::uint32_t>{1020, 106000});
  CHECK(take(results).ranges.empty());
}

TEST_CASE("pixels given away as help are never sent; handed back, they are sent from their new range") {
  PixelResults results(PixelFormat::RgbaF32);
  results.open({0, 10});
  put(results, 0);
  put(results, 1);
  results.give_away({2, 4});  // the up neighbour took the front of what was left
  for (std::uint32_t p = 6; p < 10; ++p) put(results, p);
  CHECK(take(results).ranges == Ranges{{0, 2}, {6, 4}});
  results.open({3, 2});  // help: two of them come back
  put(results, 4);
  put(results, 3);
  const Batch back = take(results);
  CHECK(back.ranges == Ranges{{3, 2}});
  CHECK(back.weights == std::vector<std::uint32_t>{30, 40});
  CHECK(back.colors.size() == 2 * sizeof(PixelColor));
}

TEST_CASE("a batch holds at most the pixels asked for; the rest go in the next, none twice") {
  PixelResults results(PixelFormat::Rgb8);
  results.open({0, 20});
  for (std::uint32_t p : {0u, 1u, 2u, 5u, 6u, 7u, 8u}) put(results, p);
  const Batch a = take(results, 4);
  CHECK(a.ranges == Ranges{{0, 3}, {5, 1}});
  CHECK(a.weights == std::vector<std::uint32_t>{0, 10, 20, 50});
  CHECK(results.unsent() == 3);
  const Batch b = take(results, 4);
  CHECK(b.ranges == Ranges{{6, 3}});
  CHECK(results.unsent() == 0);
  CHECK(take(results, 4).ranges.empty());
}
