// A transfer function that leaves (nearly) the whole volume transparent
// renders a black frame without complaint: a CT preset on an MRI, say. The
// renderer and the cluster's client say so, with the values the volume holds.
#pragma once

#include <cstdint>
#include <string>

#include "common/volume/bricks.h"

namespace vrc {

// Bricks that may be transparent before the frame counts as invisible: all but a sliver.
inline constexpr double kInvisibleShare = 0.99;

// A one-line warning if `transparent` of the volume's bricks are at least
// kInvisibleShare of them, else empty; `values` the volume's lowest and
// highest physical value (BrickedVolume::intensity).
std::string invisible_volume_warning(std::uint32_t transparent, std::uint32_t bricks, BrickRange values);

}  // namespace vrc
