// How far each block lies from the nearest block a ray must look into.
//
// The ray caster visits skippable blocks only to step past them. Around a
// block at Chebyshev distance d (in blocks) from every unskippable one, the
// cube of blocks within d - 1 of it holds nothing to sample, so a ray can
// leap out of that whole cube at once: in the air around a head that is
// tens of blocks per visit.
#pragma once

#include <cstdint>
#include <vector>

#include "bricks.h"

namespace vrc {

// Per block: 0 if skippable[block] is 0, else the Chebyshev distance in
// blocks to the nearest block with skippable 0, at most 255 (also when there
// is none). Blocks outside the grid do not count: no sample lies there.
std::vector<std::uint8_t> clear_distance(const BrickGrid& grid, const std::vector<unsigned char>& skippable);

}  // namespace vrc
