#include "partition.h"

#include <algorithm>

namespace vrc::master {

namespace {

// `cut[i]` is where range i should start (cut[0] = 0, cut[k] = n, rising):
// the ranges between them, each moved to keep at least one pixel while there
// are enough.
std::vector<proto::PixelRange> ranges_between(std::uint32_t n, std::vector<std::uint32_t> cut) {
  const std::size_t slaves = cut.size() - 1;
  for (std::size_t i = 1; i < slaves; ++i)
    cut[i] = n < slaves ? std::min<std::uint32_t>(static_cast<std::uint32_t>(i), n)
                        : std::clamp<std::uint32_t>(cut[i], cut[i - 1] + 1, n - static_cast<std::uint32_t>(slaves - i));
  std::vector<proto::PixelRange> out(slaves);
  for (std::size_t i = 0; i < slaves; ++i) out[i] = {cut[i], cut[i + 1] - cut[i]};
  return out;
}

}  // namespace

std::vector<proto::PixelRange> equal_ranges(std::uint32_t pixels, std::size_t slaves) {
  std::vector<proto::PixelRange> out(slaves);
  const auto base = static_cast<std::uint32_t>(pixels / slaves);
  for (std::size_t i = 0; i < slaves; ++i) out[i] = {static_cast<std::uint32_t>(i * base), base};
  if (slaves) out.back().count = pixels - out.back().first;
  return out;
}

std::vector<proto::PixelRange> weighted_ranges(const std::vector<std::uint32_t>& weights, std::size_t slaves) {
  const auto n = static_cast<std::uint32_t>(weights.size());
  if (slaves == 0) return {};
  // The weights of blocks of pixels: a boundary passes whole blocks that fit
  // below it and walks only the block it falls in (at 2048 x 2048 a walk over
  // every pixel took the master 2.6 ms a frame).
  constexpr std::uint32_t kBlock = 4096;
  std::vector<std::uint64_t> block((n + kBlock - 1) / kBlock, 0);
  std::uint64_t total = 0;
  for (std::size_t b = 0; b < block.size(); ++b) {
    const std::uint32_t end = std::min<std::uint64_t>(std::uint64_t{kBlock} * (b + 1), n);
    std::uint64_t sum = 0;
    for (std::uint32_t p = static_cast<std::uint32_t>(b * kBlock); p < end; ++p) sum += weights[p];
    block[b] = sum;
    total += sum;
  }
  if (total == 0) return equal_ranges(n, slaves);
  // Boundary i sits where the running weight would pass i/k of the total.
  std::vector<std::uint32_t> cut(slaves + 1, 0);
  cut[slaves] = n;
  std::uint64_t run = 0;
  std::uint32_t p = 0;
  for (std::size_t i = 1; i < slaves; ++i) {
    const std::uint64_t target = (total * i + slaves / 2) / slaves;
    // Weights are never negative: a block that fits whole is passed whole, as pixel by pixel.
    while (p < n) {
      if (p % kBlock == 0 && run + block[p / kBlock] <= target) {
        run += block[p / kBlock];
        p = std::min(p + kBlock, n);
      } else if (run + weights[p] <= target) {
        run += weights[p++];
      } else {
        break;
      }
    }
    cut[i] = p;
  }
  return ranges_between(n, std::move(cut));
}

std::vector<proto::PixelRange> proportional_ranges(std::uint32_t pixels, const std::vector<double>& shares) {
  double total = 0;
  for (double s : shares) total += std::max(0.0, s);
  if (shares.empty()) return {};
  if (!(total > 0)) return equal_ranges(pixels, shares.size());
  std::vector<std::uint32_t> cut(shares.size() + 1, 0);
  cut.back() = pixels;
  double run = 0;
  for (std::size_t i = 1; i < shares.size(); ++i) {
    run += std::max(0.0, shares[i - 1]);
    cut[i] = static_cast<std::uint32_t>(std::min<double>(pixels, pixels * (run / total) + 0.5));
  }
  return ranges_between(pixels, std::move(cut));
}

}  // namespace vrc::master
