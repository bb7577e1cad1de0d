#include "frame_setup.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "det_math.h"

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
}  // namespace

FrameSetup::FrameSetup(const VolumeMeta& m, const TransferFunction& t, const RenderSettings& s, const Camera& c,
                       int w, int h, std::shared_ptr<const CellMasks> reuse)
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
      gradient_scale(gradient_scale_of(m)) {
  if (w < 1 || h < 1) throw std::invalid_argument("image size must be at least 1x1");
  check_step(s, m);
  specular_table.resize(kSpecularEntries + 1);
  for (int i = 0; i <= kSpecularEntries; ++i)
    specular_table[i] = static_cast<float>(det::pow(static_cast<double>(i) / kSpecularEntries, s.shading.shininess));
  skippable.assign(m.grid.block_count(), 0);
  if (s.skip_empty && blend == Blend::Composite)
    for (std::uint32_t b = 0; b < skippable.size(); ++b)
      skippable[b] = table.transparent(m.block_ranges[b].min, m.block_ranges[b].max) ? 1 : 0;
  if (s.skip_empty && blend == Blend::Composite)
    cells = reuse && reuse->fits(m, table) ? std::move(reuse) : std::make_shared<const CellMasks>(m, table);
}

std::uint32_t FrameSetup::transparent_bricks() const {
  if (!settings.skip_empty || blend != Blend::Composite) return 0;
  std::uint32_t n = 0;
  for (BrickId id = 0; id < meta.grid.brick_count(); ++id) n += table.transparent(meta.ranges[id].min, meta.ranges[id].max);
  return n;
}

}  // namespace vrc
