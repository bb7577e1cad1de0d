#include "common/render/ray_frame_consts.h"

#include <algorithm>
#include <bit>

namespace vrc {

namespace {
bool pow2(int x) { return x > 0 && (x & (x - 1)) == 0; }
}  // namespace

GridConsts::GridConsts(const BrickGrid& g) {
  for (int a = 0; a < 3; ++a) {
    cells[a] = g.cells(a);
    cmax[a] = cells[a] - 1;
  }
  if (pow2(g.brick_size)) {
    block = std::min(g.brick_size, 8);  // the largest divisor of a power of two up to 8
    block_shift = std::countr_zero(static_cast<unsigned>(block));
    for (int a = 0; a < 3; ++a) blocks[a] = static_cast<int>((cells[a] + block - 1) >> block_shift);
  } else {
    block = g.block_size();
    if (pow2(block)) block_shift = std::countr_zero(static_cast<unsigned>(block));
    for (int a = 0; a < 3; ++a) blocks[a] = g.blocks(a);
  }
  for (int a = 0; a < 2; ++a) {
    cmax_xy[a] = static_cast<double>(cmax[a]);
    cells_xy[a] = static_cast<double>(cmax[a] + 1);
  }
  cells_z = static_cast<double>(cmax[2] + 1);
  narrow = cmax[0] < (1 << 30) && cmax[1] < (1 << 30) && cmax[2] < (1 << 30);
  block_brick.resize(g.block_count());
  for (std::uint32_t b = 0; b < block_brick.size(); ++b) block_brick[b] = g.brick_of_block(b);
}

ShadeConsts::ShadeConsts(const Shading& s, const glm::dvec3& light_position, const Camera& camera,
                         std::size_t specular_entries)
    : ka(static_cast<float>(s.ambient)),
      kd(static_cast<float>(s.diffuse)),
      ks(static_cast<float>(s.specular)),
      lc(s.light_color),
      light(light_position),
      headlight(camera.projection == Projection::Perspective && light_position == camera.eye),
      spec_last(static_cast<std::int64_t>(specular_entries) - 1) {}

RayBox::RayBox(const VolumeMeta& m, const Camera& camera, double step_mm)
    : inv_spacing(1.0 / m.spacing), inv_step(1.0 / step_mm) {
  for (int a = 0; a < 3; ++a) hi[a] = static_cast<double>(m.dims()[a]) - 0.5;
  if (camera.projection != Projection::Perspective) return;
  from_eye = true;
  eye = (camera.eye - m.origin) / m.spacing;
  for (int a = 0; a < 3; ++a) {
    eye_lo[a] = lo - eye[a];
    eye_hi[a] = hi[a] - eye[a];
  }
}

}  // namespace vrc
