#include "common/render/visible_box.h"

#include <algorithm>
#include <limits>

#include "common/render/classification.h"

namespace vrc {

std::optional<Box> visible_box(const VolumeMeta& meta, const TransferFunction& tf, const RenderSettings& settings) {
  const BrickGrid& g = meta.grid;
  const auto world = [&](int axis, std::int64_t cell) {
    return meta.origin[axis] + meta.spacing[axis] * static_cast<double>(cell);
  };
  if (settings.blend.value_or(tf.blend) != Blend::Composite) {
    Box whole;
    for (int a = 0; a < 3; ++a) {
      whole.lo[a] = world(a, 0);
      whole.hi[a] = world(a, g.cells(a));
    }
    return whole;
  }
  const ClassificationTable table(tf, effective_step(settings, meta));
  Box box{glm::dvec3(std::numeric_limits<double>::infinity()), glm::dvec3(-std::numeric_limits<double>::infinity())};
  bool any = false;
  for (BrickId id = 0; id < g.brick_count(); ++id) {
    if (table.transparent(meta.ranges[id].min, meta.ranges[id].max)) continue;
    any = true;
    const auto c = g.coords(id);
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::min(box.lo[a], world(a, g.cell_begin(a, c[a])));
      box.hi[a] = std::max(box.hi[a], world(a, g.cell_end(a, c[a])));
    }
  }
  if (!any) return std::nullopt;
  return box;
}

}  // namespace vrc
