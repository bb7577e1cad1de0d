// Everything besides volume, transfer function and camera that a pixel depends on.
#pragma once

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>
#include <optional>

#include "common/render/transfer_function.h"

namespace vrc {

struct VolumeMeta;

struct Shading {
  bool enabled = true;
  double ambient = 0.25;
  double diffuse = 0.7;
  double specular = 0.3;
  double shininess = 24.0;
  glm::dvec3 light_color{1.0, 1.0, 1.0};
  std::optional<glm::dvec3> light_position;  // world mm; unset: at the eye (headlight)
};

struct RenderSettings {
  double step_mm = 0.0;             // 0: half the smallest voxel spacing
  double early_termination = 0.99;  // stop a ray at this opacity; 1 turns it off
  bool skip_empty = true;           // skip bricks the transfer function makes transparent
  bool preintegrate = false;        // classify whole segments (preintegration.h); composite blending only
  Shading shading;
  std::optional<Blend> blend;  // unset: the transfer function's
  glm::dvec3 background{0.0, 0.0, 0.0};
};

double effective_step(const RenderSettings& s, const VolumeMeta& meta);
// Throws std::invalid_argument if the step would give the volume's longest
// ray (its box diagonal) more than kMaxRaySamples samples: a pixel's cost is
// counted in 32 bits, and such a ray would take hours anyway.
inline constexpr double kMaxRaySamples = 1 << 30;
void check_step(const RenderSettings& s, const VolumeMeta& meta);
nlohmann::json to_json(const RenderSettings& s, const VolumeMeta& meta, const TransferFunction& tf);

}  // namespace vrc
