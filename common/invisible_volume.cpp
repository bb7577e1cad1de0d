#include "invisible_volume.h"

#include <fmt/format.h>

#include <algorithm>

namespace vrc {

BrickRange value_range(const VolumeMeta& meta) {
  if (meta.ranges.empty()) return {};
  BrickRange r = meta.ranges.front();
  for (const BrickRange& b : meta.ranges) {
    r.min = std::min(r.min, b.min);
    r.max = std::max(r.max, b.max);
  }
  return r;
}

std::string invisible_volume_warning(std::uint32_t transparent, std::uint32_t bricks, BrickRange values) {
  if (bricks == 0 || transparent < kInvisibleShare * bricks) return {};
  return fmt::format("the transfer function leaves {} of the volume's {} bricks transparent{}: its values run from "
                     "{:g} to {:g}; choose a transfer function (--tf) that shows some of them",
                     transparent, bricks, transparent == bricks ? " (all of them: the frames will be empty)" : "",
                     values.min, values.max);
}

}  // namespace vrc
