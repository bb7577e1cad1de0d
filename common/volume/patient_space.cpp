#include "common/volume/patient_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <glm/common.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <type_traits>

#include "common/volume/volume_checks.h"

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
    if (!std::isfinite(len) || len == 0.0)
      fail(path, fmt::format("direction of axis {} is {}: not a direction", a, vec_text(d)));
    out[a] = d / len;
  }
  if (std::abs(glm::determinant(out)) < 1e-6)
    fail(path, "the axes' directions are not independent (a degenerate geometry)");
  return out;
}

glm::dvec3 ras_to_lps(const glm::dvec3& p) { return {-p.x, -p.y, p.z}; }

namespace {

// Stored value at (i, j, k), the voxels' type kept.
template <class T>
double stored(const Volume& v, std::int64_t i, std::int64_t j, std::int64_t k) {
  return static_cast<double>(reinterpret_cast<const T*>(v.voxels.data())[i + v.dims[0] * (j + v.dims[1] * k)]);
}

// The oblique volume on an axis-aligned LPS grid over its patient-space box,
// at its smallest spacing on every axis: each new voxel trilinear between the
// eight stored voxels around its position, the lowest stored value (the
// background) outside them. Integer types round to nearest.
Volume resampled(const Volume& v, const glm::dmat3& dir, const std::string& path, std::uint64_t max_bytes) {
  glm::dmat3 m;  // index -> patient offset from the origin
  for (int a = 0; a < 3; ++a) m[a] = dir[a] * v.spacing[a];
  const glm::dmat3 to_index = glm::inverse(m);
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner =
        v.origin + m * glm::dvec3(c & 1 ? v.dims[0] - 1 : 0, c & 2 ? v.dims[1] - 1 : 0, c & 4 ? v.dims[2] - 1 : 0);
    lo = glm::min(lo, corner);
    hi = glm::max(hi, corner);
  }
  Volume out;
  out.type = v.type;
  out.value_scale = v.value_scale;
  out.value_offset = v.value_offset;
  out.origin = lo;
  // Each patient axis gets the spacings of the index axes that run along
  // it, weighted by how much they do: thick slices stay thick, and the grid
  // holds about the voxels the file did, times its box's growth.
  double grid = 1;
  for (int p = 0; p < 3; ++p) {
    double weight = 0, sum = 0;
    for (int a = 0; a < 3; ++a) {
      weight += std::abs(dir[a][p]);
      sum += std::abs(dir[a][p]) * v.spacing[a];
    }
    out.spacing[p] = sum / weight;
    grid *= std::floor((hi[p] - lo[p]) / out.spacing[p] + 1e-9) + 1;
  }
  // In double first: a lying header's grid may not fit an integer.
  const double limit = std::min(static_cast<double>(max_bytes) / static_cast<double>(scalar_size(v.type)),
                                8.0 * static_cast<double>(v.voxel_count()) + 4096.0);
  if (!(grid <= limit))
    fail(path, fmt::format("oblique directions: the axis-aligned grid that would hold it has {:g} voxels, more than "
                           "{:g} (eight times the file's, and the voxel limit)",
                           grid, limit));
  for (int p = 0; p < 3; ++p)
    out.dims[p] = static_cast<std::int64_t>(std::floor((hi[p] - lo[p]) / out.spacing[p] + 1e-9)) + 1;
  const auto count = static_cast<std::uint64_t>(out.dims[0] * out.dims[1] * out.dims[2]);
  out.voxels.resize(count * scalar_size(v.type));
  with_scalar_type(v.type, [&](auto zero) {
    using T = decltype(zero);
    double background = std::numeric_limits<double>::infinity();
    for (std::int64_t i = 0, n = v.voxel_count(); i < n; ++i)
      background = std::min(background, static_cast<double>(reinterpret_cast<const T*>(v.voxels.data())[i]));
    T* dst = reinterpret_cast<T*>(out.voxels.data());
    for (std::int64_t z = 0; z < out.dims[2]; ++z)
      for (std::int64_t y = 0; y < out.dims[1]; ++y)
        for (std::int64_t x = 0; x < out.dims[0]; ++x) {
          const glm::dvec3 p = lo + out.spacing * glm::dvec3(x, y, z);
          const glm::dvec3 f = to_index * (p - v.origin);
          double value = background;
          if (f.x >= -1e-9 && f.y >= -1e-9 && f.z >= -1e-9 && f.x <= v.dims[0] - 1 + 1e-9 &&
              f.y <= v.dims[1] - 1 + 1e-9 && f.z <= v.dims[2] - 1 + 1e-9) {
            std::int64_t i0[3];
            double t[3];
            for (int a = 0; a < 3; ++a) {
              const double c = std::clamp(f[a], 0.0, static_cast<double>(v.dims[a] - 1));
              i0[a] = std::min<std::int64_t>(static_cast<std::int64_t>(c), std::max<std::int64_t>(v.dims[a] - 2, 0));
              t[a] = v.dims[a] > 1 ? c - static_cast<double>(i0[a]) : 0.0;
            }
            value = 0;
            for (int c = 0; c < 8; ++c) {
              const std::int64_t i = std::min(i0[0] + (c & 1), v.dims[0] - 1),
                                 j = std::min(i0[1] + (c >> 1 & 1), v.dims[1] - 1),
                                 k = std::min(i0[2] + (c >> 2 & 1), v.dims[2] - 1);
              const double w = (c & 1 ? t[0] : 1 - t[0]) * (c & 2 ? t[1] : 1 - t[1]) * (c & 4 ? t[2] : 1 - t[2]);
              value += w * stored<T>(v, i, j, k);
            }
          }
          if constexpr (std::is_integral_v<T>) value = std::nearbyint(value);
          *dst++ = static_cast<T>(value);
        }
  });
  return out;
}

}  // namespace

bool to_lps_axes(Volume& v, const std::string& path, std::uint64_t max_bytes) {
  const glm::dmat3 dir = unit_directions(path, v.directions);
  // For each index axis a: the patient axis it runs along and its sign.
  std::array<int, 3> along{};
  std::array<bool, 3> reversed{};
  std::array<bool, 3> taken{};
  for (int a = 0; a < 3; ++a) {
    int best = 0;
    for (int p = 1; p < 3; ++p)
      if (std::abs(dir[a][p]) > std::abs(dir[a][best])) best = p;
    if (std::abs(std::abs(dir[a][best]) - 1.0) > kAxisTolerance || taken[best]) {
      v = resampled(v, dir, path, max_bytes);
      return true;
    }
    taken[best] = true;
    along[a] = best;
    reversed[a] = dir[a][best] < 0;
  }
  if (along == std::array<int, 3>{0, 1, 2} && reversed == std::array<bool, 3>{false, false, false}) {
    v.directions = glm::dmat3(1.0);
    return false;
  }
  // The new origin: the voxel that becomes (0,0,0), at the far end of each reversed axis.
  glm::dvec3 origin = v.origin;
  // Along the axis itself (a direction within the tolerance counts as the axis), so that a header's exact values stay
  // exact.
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
  return false;
}

}  // namespace vrc
