#include "common/render/clear_reach.h"

#include <algorithm>

namespace vrc {

// The forward cube of side k at b is b itself and the 7 cubes of side k - 1
// at its forward neighbours, so one pass from the far corner towards the
// near one finds every block's k from those already done: exactly.
ClearReach clear_reach(const BrickGrid& g, const std::vector<unsigned char>& skippable) {
  const int n[3] = {g.blocks(0), g.blocks(1), g.blocks(2)};
  const std::int64_t stride[3] = {1, n[0], std::int64_t{n[0]} * n[1]};
  ClearReach reach;
  for (int o = 0; o < 8; ++o) {
    std::vector<std::uint8_t>& k = reach[o];
    k.assign(skippable.size(), 0);
    const int s[3] = {o & 1 ? -1 : 1, o & 2 ? -1 : 1, o & 4 ? -1 : 1};
    // The offsets of the 7 forward neighbours: d's bit a steps along axis a.
    std::int64_t off[8] = {};
    for (int d = 1; d < 8; ++d)
      for (int a = 0; a < 3; ++a)
        if (d & (1 << a)) off[d] += s[a] * stride[a];
    // The far corner first: on an axis going forward (+1), from the last block down.
    auto at = [&](int axis, int i) { return s[axis] > 0 ? n[axis] - 1 - i : i; };
    for (int zi = 0; zi < n[2]; ++zi)
      for (int yi = 0; yi < n[1]; ++yi) {
        // Neighbours outside the grid set no limit: the axes with none ahead
        // are the first y and z of the pass, and its first x in each row.
        const int ahead_yz = (yi > 0 ? 2 : 0) | (zi > 0 ? 4 : 0);
        const std::int64_t row = g.block_id(0, at(1, yi), at(2, zi));
        for (int xi = 0; xi < n[0]; ++xi) {
          const std::int64_t id = row + at(0, xi);
          if (!skippable[id]) continue;
          const int ahead = ahead_yz | (xi > 0 ? 1 : 0);
          int m = 255;
          for (int d = 1; d < 8; ++d)
            if ((d & ahead) == d) m = std::min<int>(m, k[id + off[d]]);
          k[id] = static_cast<std::uint8_t>(std::min(255, m + 1));
        }
      }
  }
  return reach;
}

}  // namespace vrc
