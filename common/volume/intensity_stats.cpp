#include "common/volume/intensity_stats.h"

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace vrc {

namespace {
constexpr int kBins = 4096;
}  // namespace

IntensityStats intensity_stats(const Volume& v) {
  IntensityStats s;
  const auto range = v.value_range();
  s.min = s.p01 = s.p99 = range[0];
  s.max = range[1];
  s.modality = v.modality;
  if (!(s.max > s.min)) return s;
  std::vector<std::uint64_t> bins(kBins, 0);
  const double scale = kBins / (s.max - s.min);
  auto bin_of = [&](double stored) {
    const double x = stored * v.value_scale + v.value_offset;
    return static_cast<std::size_t>(std::clamp((x - s.min) * scale, 0.0, kBins - 1.0));
  };
  with_scalar_type(v.type, [&](auto zero) {
    using T = decltype(zero);
    const auto* p = reinterpret_cast<const T*>(v.voxels.data());
    const auto n = static_cast<std::size_t>(v.voxel_count());
    if constexpr (std::is_integral_v<T> && sizeof(T) <= 2) {
      // Counted by stored value first, then binned: the same bins, without
      // the floating point per voxel (a second a gigabyte).
      std::vector<std::uint64_t> count(std::size_t{1} << (8 * sizeof(T)), 0);
      using U = std::make_unsigned_t<T>;
      for (std::size_t i = 0; i < n; ++i) count[static_cast<U>(p[i])]++;
      for (std::size_t u = 0; u < count.size(); ++u)
        if (count[u]) bins[bin_of(static_cast<double>(static_cast<T>(static_cast<U>(u))))] += count[u];
    } else {
      for (std::size_t i = 0; i < n; ++i) bins[bin_of(static_cast<double>(p[i]))]++;
    }
  });
  // The first bin holds the background (and whatever lies within a bin of it).
  std::uint64_t above = 0;
  for (int b = 1; b < kBins; ++b) above += bins[b];
  if (above == 0) return s;
  const auto at = [&](double fraction) {
    std::uint64_t run = 0;
    for (int b = 1; b < kBins; ++b)
      if ((run += bins[b]) >= fraction * static_cast<double>(above)) return s.min + (b + 0.5) / scale;
    return s.max;
  };
  s.p01 = at(0.01);
  s.p99 = at(0.99);
  return s;
}

}  // namespace vrc
