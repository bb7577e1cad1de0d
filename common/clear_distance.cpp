#include "clear_distance.h"

#include <algorithm>

namespace vrc {

// The two-pass chamfer transform with the 26 unit-weight neighbours, which is
// exact for the Chebyshev metric: a forward raster pass takes each block's
// 13 neighbours that come before it, a backward pass the 13 after it.
std::vector<std::uint8_t> clear_distance(const BrickGrid& g, const std::vector<unsigned char>& skippable) {
  const int n[3] = {g.blocks(0), g.blocks(1), g.blocks(2)};
  std::vector<std::uint8_t> d(skippable.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = skippable[i] ? 255 : 0;
  auto pass = [&](int sign) {
    for (int zi = 0; zi < n[2]; ++zi)
      for (int yi = 0; yi < n[1]; ++yi)
        for (int xi = 0; xi < n[0]; ++xi) {
          const int z = sign > 0 ? zi : n[2] - 1 - zi, y = sign > 0 ? yi : n[1] - 1 - yi,
                    x = sign > 0 ? xi : n[0] - 1 - xi;
          std::uint8_t& here = d[g.block_id(x, y, z)];
          if (here == 0) continue;
          // The neighbours already visited in this pass's order: offsets
          // (dx, dy, dz) that are lexicographically (dz, dy, dx) before zero.
          for (int dz = -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= (dz < 0 ? 1 : 0); ++dy)
              for (int dx = -1; dx <= (dz < 0 || dy < 0 ? 1 : -1); ++dx) {
                const int nx = x + sign * dx, ny = y + sign * dy, nz = z + sign * dz;
                if (nx < 0 || ny < 0 || nz < 0 || nx >= n[0] || ny >= n[1] || nz >= n[2]) continue;
                const std::uint8_t there = d[g.block_id(nx, ny, nz)];
                if (there < 255) here = std::min<std::uint8_t>(here, static_cast<std::uint8_t>(there + 1));
              }
        }
  };
  pass(+1);
  pass(-1);
  return d;
}

}  // namespace vrc
