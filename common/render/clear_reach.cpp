#include "common/render/clear_reach.h"

#include <algorithm>

namespace vrc {

// The forward cube of side k at b is b itself and the 7 cubes of side k - 1
// at its forward neighbours, so one pass from the far corner towards the
// near one finds every block's k from those already done: exactly.
ClearReach clear_reach(const BrickGrid& g, const std::vector<unsigned char>& skippable) {
  const int n[3] = {g.blocks(0), g.blocks(1), g.blocks(2)};
  ClearReach reach;
  for (int o = 0; o < 8; ++o) {
    std::vector<std::uint8_t>& k = reach[o];
    k.assign(skippable.size(), 0);
    const int s[3] = {o & 1 ? -1 : 1, o & 2 ? -1 : 1, o & 4 ? -1 : 1};
    // The far corner first: on an axis going forward (+1), from the last block down.
    auto at = [&](int axis, int i) { return s[axis] > 0 ? n[axis] - 1 - i : i; };
    for (int zi = 0; zi < n[2]; ++zi)
      for (int yi = 0; yi < n[1]; ++yi)
        for (int xi = 0; xi < n[0]; ++xi) {
          const int x = at(0, xi), y = at(1, yi), z = at(2, zi);
          const std::uint32_t id = g.block_id(x, y, z);
          if (!skippable[id]) continue;
          int m = 255;
          for (int d = 1; d < 8; ++d) {
            const int nx = x + (d & 1 ? s[0] : 0), ny = y + (d & 2 ? s[1] : 0), nz = z + (d & 4 ? s[2] : 0);
            if (nx < 0 || ny < 0 || nz < 0 || nx >= n[0] || ny >= n[1] || nz >= n[2]) continue;  // outside: no limit
            m = std::min<int>(m, k[g.block_id(nx, ny, nz)]);
          }
          k[id] = static_cast<std::uint8_t>(std::min(255, m + 1));
        }
  }
  return reach;
}

}  // namespace vrc
