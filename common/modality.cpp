#include "modality.h"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

namespace vrc {

namespace {
constexpr int kBins = 4096;
constexpr double kAirHu = -500;  // below any MRI, above CT air (-1000)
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

AutoTransferFunction auto_transfer_function(const IntensityStats& s) {
  if (s.modality == "CT")
    return {load_transfer_function("ct-bone"),
            fmt::format("ct-bone: the file's Modality is CT (values from {:g} to {:g})", s.min, s.max)};
  const bool says_mr = s.modality == "MR";
  if (!says_mr && s.min <= kAirHu)
    return {load_transfer_function("ct-bone"),
            fmt::format("ct-bone: values from {:g} to {:g}, a CT in Hounsfield units (air below {:g})", s.min, s.max,
                        kAirHu)};
  const TransferFunction brain = load_transfer_function("mri-brain");
  if (!(s.p99 > s.p01))
    return {brain, fmt::format("mri-brain as it is: values from {:g} to {:g}, too few above the background to "
                               "stretch it over",
                               s.min, s.max)};
  TransferFunction tf = windowed(brain, s.p99 - s.p01, (s.p01 + s.p99) / 2);
  tf.name = "mri-brain (auto)";
  return {tf, fmt::format("mri-brain over {:g} to {:g}, the 1st to 99th percentile of the values above the "
                          "background ({:g}): {}",
                          s.p01, s.p99, s.min,
                          says_mr ? "the file's Modality is MR" : fmt::format("no value below {:g}, so not a CT", kAirHu))};
}

}  // namespace vrc
