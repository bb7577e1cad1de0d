#include "common/render/render_settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/volume/bricks.h"

namespace vrc {

double effective_step(const RenderSettings& s, const VolumeMeta& meta) {
  if (s.step_mm > 0.0) return s.step_mm;
  return 0.5 * std::min({meta.spacing.x, meta.spacing.y, meta.spacing.z});
}

void check_step(const RenderSettings& s, const VolumeMeta& meta) {
  const auto& d = meta.dims();
  const double diagonal = glm::length(glm::dvec3(d[0], d[1], d[2]) * meta.spacing);
  const double step = effective_step(s, meta), samples = diagonal / step;
  if (!(samples <= kMaxRaySamples))
    throw std::invalid_argument(
        fmt::format("step {:g} mm is too small for this volume: its longest ray would take "
                    "{:.3g} samples, more than 2^30",
                    step, samples));
}

nlohmann::json to_json(const RenderSettings& s, const VolumeMeta& meta, const TransferFunction& tf) {
  const auto& sh = s.shading;
  nlohmann::json j{{"step_mm", effective_step(s, meta)},
                   {"early_termination", s.early_termination},
                   {"skip_empty", s.skip_empty},
                   {"preintegrate", s.preintegrate},
                   {"blend", blend_name(s.blend.value_or(tf.blend))},
                   {"shading", sh.enabled},
                   {"ambient", sh.ambient},
                   {"diffuse", sh.diffuse},
                   {"specular", sh.specular},
                   {"shininess", sh.shininess},
                   {"light_color", {sh.light_color.r, sh.light_color.g, sh.light_color.b}},
                   {"brick_size", meta.grid.brick_size},
                   {"background", {s.background.r, s.background.g, s.background.b}},
                   {"transfer_function", tf.name}};
  if (sh.light_position) j["light_position"] = {sh.light_position->x, sh.light_position->y, sh.light_position->z};
  else j["light_position"] = "eye";
  return j;
}

}  // namespace vrc
