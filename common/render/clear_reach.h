// How far a ray can leap from a skipped block without looking.
//
// The ray caster visits skippable blocks only to step past them. A ray
// moving with the signs of its direction on each axis (an octant) only ever
// meets blocks ahead of it, so what matters is the cube of blocks that
// starts at its block and extends k blocks forward on every axis: if all of
// it is skippable, the ray leaps out of the whole cube in one visit. In the
// air around a head that is tens of blocks a visit, and beside a visible
// block behind or beside the ray it is still several.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/volume/bricks.h"

namespace vrc {

// The octant of a direction: bit a set if its axis-a component is negative.
inline int octant_of(double dx, double dy, double dz) {
  return (dx < 0.0 ? 1 : 0) | (dy < 0.0 ? 2 : 0) | (dz < 0.0 ? 4 : 0);
}

// Per octant, per block: the largest k (at most 255) such that every block
// b + s * o, with o in [0, k) on each axis and s the octant's signs, is
// skippable or outside the grid (no sample lies there); 0 if the block
// itself is not skippable.
using ClearReach = std::array<std::vector<std::uint8_t>, 8>;
ClearReach clear_reach(const BrickGrid& grid, const std::vector<unsigned char>& skippable);

}  // namespace vrc
