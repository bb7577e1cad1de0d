// Everything a pixel is a pure function of (invariant 1), baked once per frame:
// volume geometry, classification table, settings, camera and image size.
#pragma once

#include <memory>
#include <vector>

#include "common/render/camera.h"
#include "common/render/cell_masks.h"
#include "common/render/classification.h"
#include "common/render/clear_reach.h"
#include "common/render/preintegration.h"
#include "common/render/ray_footprint.h"
#include "common/render/ray_frame_consts.h"
#include "common/render/render_settings.h"
#include "common/render/transfer_function.h"
#include "common/volume/bricks.h"

namespace vrc {

struct FrameSetup {
  // `reuse`: the cell masks of an earlier frame of the same job, kept if
  // they still fit (they cost a pass over each brick the first time).
  // `rows`: those whose pixels' footprint depths are tabled (ray_footprint.h):
  // a slave's own; the others' cost a little more a ray.
  FrameSetup(const VolumeMeta& meta, const TransferFunction& tf, const RenderSettings& settings, const Camera& camera,
             int width, int height, std::shared_ptr<const CellMasks> reuse = nullptr, RowSpan rows = {});
  // The same job's setup for another camera: all but the camera, its rays
  // and a light at the eye is kept (the tables, the skippable blocks and
  // their clear reach cost a slave milliseconds at every frame's start).
  FrameSetup(const FrameSetup& same_job, const Camera& camera, RowSpan rows = {});

  const VolumeMeta& meta;
  TransferFunction tf;
  RenderSettings settings;
  Camera camera;
  int width, height;
  Blend blend;
  double step_mm;
  ClassificationTable table;
  std::shared_ptr<const PreintegrationTable> preintegration;  // set when pre-integrating (composite only)
  CameraRays rays;
  glm::dvec3 light_position;
  // Turns a sample's central differences of stored values into its gradient
  // in value per mm, times a power of two (see frame_setup.cpp).
  glm::vec3 gradient_scale;
  std::vector<float> specular_table;  // (n.h)^shininess over [0, 1]
  // The ray caster's per-frame constants (ray_frame_consts.h).
  GridConsts grid_consts;
  ShadeConsts shade;
  RayBox box;
  // Per block: transparent under the table (composite, skipping on). When
  // pre-integrating, a segment can reach from a skipped block as far as a
  // step goes, so a block is skippable only if every segment among the
  // values within that reach is transparent: then a skipped block changes no
  // segment, and the first segment past it (whose front sample was jumped
  // over) is transparent too.
  std::vector<unsigned char> skippable;
  // Per octant of ray directions, per block: how many blocks forward on
  // every axis are all skippable (see clear_reach.h). A ray leaps out of
  // that cube in one visit.
  ClearReach clear;
  // Where a ray can meet a block that is not skippable (the whole volume box
  // when none is), and the pixels whose rays may (ray_footprint.h).
  IndexBox visible;
  ImageFootprint footprint;
  std::shared_ptr<const CellMasks> cells;  // transparent cells (composite, skipping on, not pre-integrating), else null

  // True if no ray needs the brick: composite, skipping on, and every block
  // of it skippable.
  bool brick_transparent(BrickId id) const;
  std::uint32_t transparent_bricks() const;

  std::uint32_t pixel_count() const { return static_cast<std::uint32_t>(width) * static_cast<std::uint32_t>(height); }
  // False if the footprint leaves the pixel (index y * width + x) out.
  bool may_see(std::uint32_t pixel) const {
    const auto w = static_cast<std::uint32_t>(width);
    return footprint.may_see(static_cast<int>(pixel % w), static_cast<int>(pixel / w));
  }
};

}  // namespace vrc
