#include "common/render/frame_setup.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/render/det_math.h"

namespace vrc {

namespace {
constexpr int kSpecularEntries = 1024;

// Shading squares the gradient in float, which overflows past 1.8e19 per mm
// (values near float's limit) and then loses the normal. Only the gradient's
// direction matters, so it is scaled down by the power of two that keeps the
// largest possible one below 2^62: multiplying by a power of two is exact, so
// for every volume that needs no scaling (any CT or MRI) no bit changes.
glm::vec3 gradient_scale_of(const VolumeMeta& m) {
  double lo = 0.0, hi = 0.0;
  if (!m.ranges.empty()) {
    lo = m.ranges[0].min;
    hi = m.ranges[0].max;
    for (const BrickRange& r : m.ranges) {
      lo = std::min(lo, static_cast<double>(r.min));
      hi = std::max(hi, static_cast<double>(r.max));
    }
  }
  const double largest = (hi - lo) / (2.0 * std::min({m.spacing.x, m.spacing.y, m.spacing.z}));
  int shift = 0;
  if (std::isfinite(largest) && largest > 0x1p62) shift = std::ilogb(largest) - 61;
  auto axis = [&](double s) { return static_cast<float>(std::ldexp(m.value_scale / (2.0 * s), -shift)); };
  return {axis(m.spacing.x), axis(m.spacing.y), axis(m.spacing.z)};
}

// Blocks within `r` blocks of each block on every axis: the union of their value ranges.
std::vector<BrickRange> dilated_block_ranges(const VolumeMeta& m, int r) {
  const BrickGrid& g = m.grid;
  std::vector<BrickRange> cur = m.block_ranges, next(cur.size());
  const int n[3] = {g.blocks(0), g.blocks(1), g.blocks(2)};
  for (int axis = 0; axis < 3; ++axis) {
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          int c[3] = {x, y, z};
          const int at = c[axis];
          BrickRange u = cur[g.block_id(x, y, z)];
          for (int o = std::max(0, at - r); o <= std::min(n[axis] - 1, at + r); ++o) {
            c[axis] = o;
            const BrickRange& v = cur[g.block_id(c[0], c[1], c[2])];
            u.min = std::min(u.min, v.min);
            u.max = std::max(u.max, v.max);
          }
          next[g.block_id(x, y, z)] = u;
        }
    std::swap(cur, next);
  }
  return cur;
}

// How many cells apart (on any axis) two consecutive samples can lie: a step
// moves at most step / spacing cells along an axis, so its cells differ by
// at most floor of that plus one (2 for steps below twice the smallest spacing).
double step_reach_in_cells(const VolumeMeta& m, double step_mm) {
  double reach = 1.0;
  for (int a = 0; a < 3; ++a) reach = std::max(reach, std::floor(step_mm / m.spacing[a] * (1.0 + 1e-9)) + 1.0);
  return reach;
}
}  // namespace

FrameSetup::FrameSetup(const VolumeMeta& m, const TransferFunction& t, const RenderSettings& s, const Camera& c, int w,
                       int h, std::shared_ptr<const CellMasks> reuse, RowSpan rows)
    : meta(m),
      tf(t),
      settings(s),
      camera(c),
      width(w),
      height(h),
      blend(s.blend.value_or(t.blend)),
      step_mm(effective_step(s, m)),
      table(t, step_mm),
      rays(c, w, h),
      light_position(s.shading.light_position.value_or(c.eye)),
      gradient_scale(gradient_scale_of(m)),
      specular_table(kSpecularEntries + 1),
      grid_consts(m.grid),
      shade(s.shading, light_position, c, specular_table.size()),
      box(m, c, step_mm) {
  if (w < 1 || h < 1) throw std::invalid_argument("image size must be at least 1x1");
  check_step(s, m);
  for (int i = 0; i <= kSpecularEntries; ++i)
    specular_table[i] = static_cast<float>(det::pow(static_cast<double>(i) / kSpecularEntries, s.shading.shininess));
  if (s.preintegrate && blend == Blend::Composite) preintegration = shared_preintegration_table(t, step_mm);
  skippable.assign(m.grid.block_count(), 0);
  if (s.skip_empty && blend == Blend::Composite) {
    if (preintegration) {
      // The values within reach of each block: its border range if the reach
      // is within it, else its range and its neighbours' as far as the reach goes.
      const double reach = step_reach_in_cells(m, step_mm);
      const std::vector<BrickRange> around =
          reach <= kBorderVoxels ? m.block_border_ranges
                                 : dilated_block_ranges(m, static_cast<int>(std::ceil(reach / m.grid.block_size())));
      for (std::uint32_t b = 0; b < skippable.size(); ++b)
        skippable[b] = preintegration->transparent(around[b].min, around[b].max) ? 1 : 0;
    } else {
      for (std::uint32_t b = 0; b < skippable.size(); ++b)
        skippable[b] = table.transparent(m.block_ranges[b].min, m.block_ranges[b].max) ? 1 : 0;
      // Pre-integration does without: a step into or out of a transparent cell need not be transparent.
      cells = reuse && reuse->fits(m, table) ? std::move(reuse) : std::make_shared<const CellMasks>(m, table);
    }
  }
  clear = clear_reach(m.grid, skippable);
  visible = visible_box(m, skippable);
  footprint = ImageFootprint(m, skippable, visible, c, w, h, rows);
}

FrameSetup::FrameSetup(const FrameSetup& j, const Camera& c, RowSpan rows) : FrameSetup(j) {
  camera = c;
  rays = CameraRays(c, width, height);
  light_position = settings.shading.light_position.value_or(c.eye);
  shade = ShadeConsts(settings.shading, light_position, c, specular_table.size());
  box = RayBox(meta, c, step_mm);
  footprint = ImageFootprint(meta, skippable, visible, c, width, height, rows);
}

bool FrameSetup::brick_transparent(BrickId id) const {
  if (!settings.skip_empty || blend != Blend::Composite) return false;
  if (!preintegration) return table.transparent(meta.ranges[id].min, meta.ranges[id].max);
  const BrickGrid& g = meta.grid;
  const int per = g.brick_size / g.block_size();
  const auto bc = g.coords(id);
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = bc[a] * per;
    hi[a] = std::min(lo[a] + per, g.blocks(a));
  }
  for (int z = lo[2]; z < hi[2]; ++z)
    for (int y = lo[1]; y < hi[1]; ++y)
      for (int x = lo[0]; x < hi[0]; ++x)
        if (!skippable[g.block_id(x, y, z)]) return false;
  return true;
}

std::uint32_t FrameSetup::transparent_bricks() const {
  std::uint32_t n = 0;
  for (BrickId id = 0; id < meta.grid.brick_count(); ++id) n += brick_transparent(id);
  return n;
}

}  // namespace vrc
