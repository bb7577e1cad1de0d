#include "patient_space.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstring>

#include <glm/mat3x3.hpp>

#include "volume_checks.h"

namespace vrc {

namespace {
// A direction within this of a signed axis (after normalising) is that axis:
// headers print directions with a handful of digits.
constexpr double kAxisTolerance = 1e-4;

std::string vec_text(const glm::dvec3& d) { return fmt::format("({:g},{:g},{:g})", d.x, d.y, d.z); }
}  // namespace

glm::dmat3 unit_directions(const std::string& path, const glm::dmat3& directions) {
  glm::dmat3 out;
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 d = directions[a];
    const double len = glm::length(d);
    if (!std::isfinite(len) || len == 0.0) fail(path, fmt::format("direction of axis {} is {}: not a direction", a, vec_text(d)));
    out[a] = d / len;
  }
  if (std::abs(glm::determinant(out)) < 1e-6) fail(path, "the axes' directions are not independent (a degenerate geometry)");
  return out;
}

glm::dvec3 ras_to_lps(const glm::dvec3& p) { return {-p.x, -p.y, p.z}; }

void to_lps_axes(Volume& v, const std::string& path) {
  const glm::dmat3 dir = unit_directions(path, v.directions);
  // For each index axis a: the patient axis it runs along and its sign.
  std::array<int, 3> along{};
  std::array<bool, 3> reversed{};
  std::array<bool, 3> taken{};
  for (int a = 0; a < 3; ++a) {
    int best = 0;
    for (int p = 1; p < 3; ++p)
      if (std::abs(dir[a][p]) > std::abs(dir[a][best])) best = p;
    if (std::abs(std::abs(dir[a][best]) - 1.0) > kAxisTolerance || taken[best])
      fail(path, fmt::format("oblique directions {} {} {} (in LPS): vrc renders volumes whose axes run along the "
                             "patient's axes, in any order and sense; resample this one axis-aligned first",
                             vec_text(dir[0]), vec_text(dir[1]), vec_text(dir[2])));
    taken[best] = true;
    along[a] = best;
    reversed[a] = dir[a][best] < 0;
  }
  if (along == std::array<int, 3>{0, 1, 2} && reversed == std::array<bool, 3>{false, false, false}) {
    v.directions = glm::dmat3(1.0);
    return;
  }
  // The new origin: the voxel that becomes (0,0,0), at the far end of each reversed axis.
  glm::dvec3 origin = v.origin;
  // Along the axis itself (a direction within the tolerance counts as the axis), so that a header's exact values stay exact.
  for (int a = 0; a < 3; ++a)
    if (reversed[a]) origin[along[a]] -= v.spacing[a] * static_cast<double>(v.dims[a] - 1);
  std::array<std::int64_t, 3> dims{};
  glm::dvec3 spacing{};
  for (int a = 0; a < 3; ++a) {
    dims[along[a]] = v.dims[a];
    spacing[along[a]] = v.spacing[a];
  }
  const std::size_t size = scalar_size(v.type);
  std::vector<std::byte> out(v.voxels.size());
  // Old index (i0,i1,i2) goes to new index n[along[a]] = reversed ? dims-1-i : i.
  std::array<std::int64_t, 3> stride{1, dims[0], dims[0] * dims[1]};
  std::array<std::int64_t, 3> step{}, start{};
  for (int a = 0; a < 3; ++a) {
    step[a] = reversed[a] ? -stride[along[a]] : stride[along[a]];
    start[a] = reversed[a] ? (v.dims[a] - 1) * stride[along[a]] : 0;
  }
  const std::byte* src = v.voxels.data();
  for (std::int64_t k = 0; k < v.dims[2]; ++k)
    for (std::int64_t j = 0; j < v.dims[1]; ++j) {
      std::int64_t to = start[0] + start[1] + start[2] + j * step[1] + k * step[2];
      for (std::int64_t i = 0; i < v.dims[0]; ++i, to += step[0], src += size)
        std::memcpy(out.data() + static_cast<std::size_t>(to) * size, src, size);
    }
  v.voxels = std::move(out);
  v.dims = dims;
  v.spacing = spacing;
  v.origin = origin;
  v.directions = glm::dmat3(1.0);
}

}  // namespace vrc
