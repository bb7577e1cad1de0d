#include "frame_setup.h"

#include <stdexcept>

#include "det_math.h"

namespace vrc {

namespace {
constexpr int kSpecularEntries = 1024;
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
      light_position(s.shading.light_position.value_or(c.eye)) {
  if (w < 1 || h < 1) throw std::invalid_argument("image size must be at least 1x1");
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
