#include "partition.h"

#include <algorithm>

namespace vrc::master {

std::vector<proto::PixelRange> equal_ranges(std::uint32_t pixels, std::size_t slaves) {
  std::vector<proto::PixelRange> out(slaves);
  const auto base = static_cast<std::uint32_t>(pixels / slaves);
  for (std::size_t i = 0; i < slaves; ++i) out[i] = {static_cast<std::uint32_t>(i * base), base};
  if (slaves) out.back().count = pixels - out.back().first;
  return out;
}

std::vector<proto::PixelRange> weighted_ranges(const std::vector<std::uint32_t>& weights, std::size_t slaves) {
  const auto n = static_cast<std::uint32_t>(weights.size());
  std::uint64_t total = 0;
  for (auto w : weights) total += w;
  if (slaves == 0) return {};
  if (total == 0) return equal_ranges(n, slaves);
  // Boundary i sits where the running weight would pass i/k of the total;
  // then every range keeps at least one pixel while there are enough.
  std::vector<std::uint32_t> cut(slaves + 1, 0);
  cut[slaves] = n;
  std::uint64_t run = 0;
  std::uint32_t p = 0;
  for (std::size_t i = 1; i < slaves; ++i) {
    const std::uint64_t target = (total * i + slaves / 2) / slaves;
    while (p < n && run + weights[p] <= target) run += weights[p++];
    if (n < slaves) cut[i] = std::min<std::uint32_t>(static_cast<std::uint32_t>(i), n);
    else cut[i] = std::clamp<std::uint32_t>(p, cut[i - 1] + 1, n - static_cast<std::uint32_t>(slaves - i));
  }
  std::vector<proto::PixelRange> out(slaves);
  for (std::size_t i = 0; i < slaves; ++i) out[i] = {cut[i], cut[i + 1] - cut[i]};
  return out;
}

}  // namespace vrc::master
