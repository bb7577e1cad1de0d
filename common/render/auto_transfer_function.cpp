#include "common/render/auto_transfer_function.h"

#include <fmt/format.h>

namespace vrc {

namespace {
constexpr double kAirHu = -500;  // below any MRI, above CT air (-1000)
}  // namespace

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
  return {tf,
          fmt::format("mri-brain over {:g} to {:g}, the 1st to 99th percentile of the values above the "
                      "background ({:g}): {}",
                      s.p01, s.p99, s.min,
                      says_mr ? "the file's Modality is MR" : fmt::format("no value below {:g}, so not a CT", kAirHu))};
}

}  // namespace vrc
