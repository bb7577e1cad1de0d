#include "common/volume/intensity_stats.h"

#include <algorithm>
#include <cstdint>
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
  with_scalar_type(v.type, [&](auto zero) {
    using T = decltype(zero);
    const auto* p = reinterpret_cast<const T*>(v.voxels.data());
    for (std::int64_t i = 0, n = v.voxel_count(); i < n; ++i) {
      const double x = static_cast<double>(p[i]) * v.value_scale + v.value_offset;
      bins[static_cast<std::size_t>(std::clamp((x - s.min) * scale, 0.0, kBins - 1.0))]++;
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
