// What every ray of a frame shares in the ray caster (ray_entry.cpp,
// ray_caster.cpp), derived once per frame in FrameSetup instead of at each
// ray's start. Each value is computed exactly as the ray used to compute it.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "common/render/camera.h"
#include "common/render/render_settings.h"
#include "common/volume/bricks.h"

namespace vrc {

// The grid as the ray loop walks it: cells, block counts and each block's
// brick. BrickGrid derives the block counts with divisions (and
// block_size() with a search); for the usual power-of-two brick sizes they
// come from shifts here, and the ray loop's block cursor shifts too. Same
// numbers either way.
struct GridConsts {
  int block = 1, block_shift = -1;  // S, and log2(S) if S is a power of two
  int blocks[3]{};
  std::int64_t cells[3]{};
  std::int64_t cmax[3]{};  // the last cell per axis
  double cmax_xy[2]{};     // cmax[0], cmax[1] as doubles (the ray loop's SIMD lanes)
  double cells_xy[2]{};    // cmax[0] + 1, cmax[1] + 1 as doubles
  double cells_z = 0.0;    // cmax[2] + 1 as a double
  bool narrow = true;      // every axis has fewer than 2^30 cells (32-bit conversions are exact)
  // Per block id, the id of the brick holding it (BrickGrid::brick_of_block):
  // a ray entering a visible block looks its brick up here.
  std::vector<std::uint32_t> block_brick;

  explicit GridConsts(const BrickGrid& g);
};

// The shading constants of a frame (Blinn-Phong, see the ray loop's Shader).
struct ShadeConsts {
  float ka, kd, ks;
  glm::vec3 lc, light;
  // A light at the eye of a perspective camera: the light and half-way
  // vectors are the view vector itself.
  bool headlight;
  std::int64_t spec_last;  // specular table size - 1

  ShadeConsts(const Shading& s, const glm::dvec3& light_position, const Camera& camera, std::size_t specular_entries);
};

// The volume box [-0.5, N - 0.5]^3 in index space (each voxel a cell of its
// spacing, so even a one-voxel axis has thickness) for the rays' slab tests;
// for a perspective camera, whose rays all start at the eye, also the eye in
// index space and the box sides measured from it. A ray's set-up multiplies
// by the reciprocals of the spacing and the step instead of dividing by them:
// a division's latency is several multiplications', and a ray's first sample
// waits on a chain of them (see begin_ray()).
struct RayBox {
  double lo = -0.5, hi[3]{};
  bool from_eye = false;            // perspective: the members below are set
  glm::dvec3 eye{0.0};              // (eye - origin) / spacing
  double eye_lo[3]{}, eye_hi[3]{};  // lo - eye, hi - eye per axis
  glm::dvec3 inv_spacing;           // 1 / spacing
  double inv_step;                  // 1 / step_mm

  RayBox(const VolumeMeta& m, const Camera& camera, double step_mm);
};

}  // namespace vrc
