// Everything a pixel is a pure function of (invariant 1), baked once per frame:
// volume geometry, classification table, settings, camera and image size.
#pragma once

#include <memory>
#include <vector>

#include "bricks.h"
#include "camera.h"
#include "cell_masks.h"
#include "classification.h"
#include "render_settings.h"
#include "transfer_function.h"

namespace vrc {

struct FrameSetup {
  // `reuse`: the cell masks of an earlier frame of the same job, kept if
  // they still fit (they cost a pass over each brick the first time).
  FrameSetup(const VolumeMeta& meta, const TransferFunction& tf, const RenderSettings& settings,
             const Camera& camera, int width, int height, std::shared_ptr<const CellMasks> reuse = nullptr);

  const VolumeMeta& meta;
  TransferFunction tf;
  RenderSettings settings;
  Camera camera;
  int width, height;
  Blend blend;
  double step_mm;
  ClassificationTable table;
  CameraRays rays;
  glm::dvec3 light_position;
  // Turns a sample's central differences of stored values into its gradient
  // in value per mm, times a power of two (see frame_setup.cpp).
  glm::vec3 gradient_scale;
  std::vector<float> specular_table;   // (n.h)^shininess over [0, 1]
  std::vector<unsigned char> skippable;  // per block: transparent under the table (composite, skipping on)
  std::shared_ptr<const CellMasks> cells;  // transparent cells (composite, skipping on), else null

  // Bricks whose every block is skippable: no ray ever needs them.
  std::uint32_t transparent_bricks() const;

  std::uint32_t pixel_count() const { return static_cast<std::uint32_t>(width) * static_cast<std::uint32_t>(height); }
};

}  // namespace vrc
