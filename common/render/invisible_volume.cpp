#include "common/render/invisible_volume.h"

#include <fmt/format.h>

namespace vrc {

std::string invisible_volume_warning(std::uint32_t transparent, std::uint32_t bricks, BrickRange values) {
  if (bricks == 0 || transparent < kInvisibleShare * bricks) return {};
  return fmt::format(
      "the transfer function leaves {} of the volume's {} bricks transparent{}: its values run from "
      "{:g} to {:g}; choose a transfer function (--tf) that shows some of them",
      transparent, bricks, transparent == bricks ? " (all of them: the frames will be empty)" : "", values.min,
      values.max);
}

}  // namespace vrc
