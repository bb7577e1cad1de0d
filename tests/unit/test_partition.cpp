#include <doctest/doctest.h>

#include <numeric>
#include <random>

#include "master/partition.h"

using namespace vrc::master;

TEST_CASE("frame 1: equal contiguous ranges, the last taking the remainder") {
  const auto r = equal_ranges(40000, 3);
  REQUIRE(r.size() == 3);
  CHECK(r[0].first == 0);
  CHECK(r[0].count == 13333);
  CHECK(r[1].first == 13333);
  CHECK(r[1].count == 13333);
  CHECK(r[2].first == 26666);
  CHECK(r[2].count == 13334);
  const auto tiny = equal_ranges(2, 5);  // more slaves than pixels
  std::uint32_t total = 0;
  for (auto x : tiny) total += x.count;
  CHECK(total == 2);
}

TEST_CASE("later frames: ranges of equal previous-frame weight") {
  // The first half of the pixels costs three times the second half.
  std::vector<std::uint32_t> w(1000, 1);
  for (int i = 0; i < 500; ++i) w[i] = 3;
  const auto r = weighted_ranges(w, 2);
  REQUIRE(r.size() == 2);
  CHECK(r[0].first == 0);
  CHECK(r[0].count == 333);  // 333 * 3 = 999, half of 2000 is 1000
  CHECK(r[1].first + r[1].count == 1000);
  for (std::size_t k : {1u, 3u, 7u}) {
    const auto rk = weighted_ranges(w, k);
    std::uint32_t next = 0;
    for (auto x : rk) {
      CHECK(x.first == next);
      CHECK(x.count > 0);
      next += x.count;
    }
    CHECK(next == 1000);
  }
}

TEST_CASE("weighted ranges keep every slave busy even when one pixel holds all the weight") {
  std::vector<std::uint32_t> w(10, 0);
  w[9] = 100;
  const auto r = weighted_ranges(w, 4);
  for (auto x : r) CHECK(x.count >= 1);
  CHECK(r.back().first + r.back().count == 10);
  const auto zero = weighted_ranges(std::vector<std::uint32_t>(9, 0), 3);  // no weights: equal split
  CHECK(zero[0].count == 3);
}

TEST_CASE("proportional ranges: sizes follow the shares, every slave keeps a pixel, no shares split evenly") {
  const auto r = proportional_ranges(1000, {1.0, 3.0, 1.0});
  REQUIRE(r.size() == 3);
  CHECK(r[0].first == 0);
  CHECK(r[0].count == 200);
  CHECK(r[1].count == 600);
  CHECK(r[2].first + r[2].count == 1000);
  const auto starved = proportional_ranges(10, {0.0, 1.0, 0.0});
  for (auto x : starved) CHECK(x.count >= 1);
  CHECK(starved[2].first + starved[2].count == 10);
  const auto none = proportional_ranges(9, {0.0, 0.0, 0.0});
  CHECK(none[1].count == 3);
  const auto few = proportional_ranges(2, {1.0, 1.0, 1.0});  // more slaves than pixels
  std::uint32_t total = 0;
  for (auto x : few) total += x.count;
  CHECK(total == 2);
}

TEST_CASE("weighted ranges cut where a walk over every pixel would, whole blocks passed or not") {
  // The split as it was: pixel by pixel to each boundary.
  const auto walked = [](const std::vector<std::uint32_t>& w, std::size_t k) {
    std::uint64_t total = 0;
    for (auto x : w) total += x;
    std::vector<std::uint32_t> cut(k + 1, 0);
    cut[k] = static_cast<std::uint32_t>(w.size());
    std::uint64_t run = 0;
    std::uint32_t p = 0;
    for (std::size_t i = 1; i < k; ++i) {
      const std::uint64_t target = (total * i + k / 2) / k;
      while (p < w.size() && run + w[p] <= target) run += w[p++];
      cut[i] = p;
    }
    return cut;
  };
  std::mt19937 rng(5);
  for (std::uint32_t n : {1u, 4095u, 4096u, 4097u, 50000u, 262144u}) {
    for (std::size_t k : {1u, 2u, 3u, 64u, 300u}) {
      std::vector<std::uint32_t> w(n);
      // Long runs of background (4), empty stretches (0) and costly rays, as a frame has.
      for (std::uint32_t p = 0; p < n; ++p) {
        const std::uint32_t zone = (p / 3000) % 3;
        w[p] = zone == 0 ? 4 : zone == 1 ? 0 : 100 + rng() % 900;
      }
      if (n < k) continue;
      const auto cut = walked(w, k);
      CAPTURE(n);
      CAPTURE(k);
      // Distinct boundaries, which no range keeping a pixel has to move.
      for (std::size_t i = 1; i <= k; ++i) REQUIRE(cut[i] > cut[i - 1]);
      const auto ranges = weighted_ranges(w, k);
      REQUIRE(ranges.size() == k);
      for (std::size_t i = 0; i < k; ++i) CHECK(ranges[i].first == cut[i]);
    }
  }
}
