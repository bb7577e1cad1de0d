// Bricking a large volume, in a binary of its own so that the process's peak
// memory is this one's: the bricks and a layer of the volume's slices, not
// the bricks beside the whole volume (a dataset of gigabytes in `vrc render`).
#include <doctest/doctest.h>

#include <algorithm>

#include "common/system/process_memory.h"
#include "common/volume/bricks.h"

using namespace vrc;

TEST_CASE("bricking a 256 MiB volume peaks at its bricks and a layer of slices, and cuts every brick as ever") {
  const std::uint64_t before = peak_rss_bytes();
  Volume v;
  v.dims = {512, 512, 512};
  v.type = ScalarType::UInt16;
  v.voxels.resize(v.byte_size());
  // Every voxel its own value along x and z, so a brick cut from a released page (zeros) would show.
  auto* p = reinterpret_cast<std::uint16_t*>(v.voxels.data());
  for (std::int64_t z = 0; z < v.dims[2]; ++z)
    for (std::int64_t i = 0; i < v.dims[0] * v.dims[1]; ++i)
      p[z * v.dims[0] * v.dims[1] + i] = static_cast<std::uint16_t>(1 + (i % 512) + 7 * z);
  const BrickedVolume b = make_bricks(std::move(v), 32);
  const std::uint64_t bricks = b.bricks.held_bytes();
  MESSAGE("peak RSS grew " << (peak_rss_bytes() - before) / (1 << 20) << " MiB; bricks " << bricks / (1 << 20)
                           << " MiB, volume 256 MiB");
  // Without handing the volume's pages back as the layers are cut, the peak is the volume and the bricks.
  CHECK(peak_rss_bytes() < before + bricks + (std::uint64_t{48} << 20));
  // The last layer's bricks, cut after every other layer's slices went back, hold the values.
  const BrickGrid& g = b.meta.grid;
  for (BrickId id : {BrickId{0}, g.id(3, 5, g.bricks(2) - 1), g.brick_count() - 1}) {
    const Brick& k = *b.bricks.find(id);
    const auto* q = reinterpret_cast<const std::uint16_t*>(k.data.data());
    CAPTURE(id);
    for (std::int64_t z = 0; z < k.size[2]; z += 5)
      for (std::int64_t x = 0; x < k.size[0]; x += 3) {
        const std::int64_t gx = std::clamp<std::int64_t>(k.origin[0] + x, 0, 511);
        const std::int64_t gz = std::clamp<std::int64_t>(k.origin[2] + z, 0, 511);
        CHECK(q[x + k.size[0] * k.size[1] * z] == 1 + gx + 7 * gz);
      }
  }
}
