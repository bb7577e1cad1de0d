#include "common/render/ray_footprint.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <glm/geometric.hpp>

namespace vrc {

namespace {
// The positions whose samples fall in blocks lo..hi (per axis, inclusive),
// widened by a cell for rounding, within the volume box [-0.5, dims - 0.5]:
// samples are clamped into the volume, so the first and last blocks on an
// axis take everything beyond them.
IndexBox blocks_box(const VolumeMeta& meta, const int lo[3], const int hi[3]) {
  const BrickGrid& g = meta.grid;
  const double s = g.block_size();
  IndexBox box;
  box.empty = false;
  for (int a = 0; a < 3; ++a) {
    const double vol_lo = -0.5, vol_hi = static_cast<double>(meta.dims()[a]) - 0.5;
    box.lo[a] = lo[a] == 0 ? vol_lo : std::max(vol_lo, lo[a] * s - 1.0);
    box.hi[a] = hi[a] == g.blocks(a) - 1 ? vol_hi : std::min(vol_hi, (hi[a] + 1) * s + 1.0);
  }
  return box;
}

// Calls f(lo, hi) for each run of visible blocks along x (block coordinates, inclusive).
template <class F>
void for_visible_runs(const BrickGrid& g, const std::vector<unsigned char>& skippable, F&& f) {
  const int n[3] = {g.blocks(0), g.blocks(1), g.blocks(2)};
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        if (skippable[g.block_id(x, y, z)]) continue;
        int last = x;
        while (last + 1 < n[0] && !skippable[g.block_id(last + 1, y, z)]) ++last;
        const int lo[3] = {x, y, z}, hi[3] = {last, y, z};
        f(lo, hi);
        x = last;
      }
}

// A float at most (rounded_down) or at least (rounded_up) x.
float rounded_down(double x) {
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -INFINITY) : f;
}
float rounded_up(double x) {
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, INFINITY) : f;
}

// The box's 8 corners, in world space relative to `eye`, corner k taking hi on axis a where bit a of k is set.
void world_corners(const VolumeMeta& meta, const IndexBox& box, const glm::dvec3& eye, glm::dvec3 corner[8]) {
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a)
      corner[k][a] = meta.origin[a] + ((k >> a) & 1 ? box.hi[a] : box.lo[a]) * meta.spacing[a] - eye[a];
}
}  // namespace

IndexBox visible_box(const VolumeMeta& meta, const std::vector<unsigned char>& skippable) {
  int lo[3] = {INT_MAX, INT_MAX, INT_MAX}, hi[3] = {-1, -1, -1};
  for_visible_runs(meta.grid, skippable, [&](const int* l, const int* h) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], l[a]);
      hi[a] = std::max(hi[a], h[a]);
    }
  });
  return hi[0] < 0 ? IndexBox{} : blocks_box(meta, lo, hi);
}

void ImageFootprint::keep_box(const VolumeMeta& meta, const IndexBox& box, const Camera& camera,
                              const ImagePlane& plane, int width, int height) {
  const bool ortho = camera.projection == Projection::Orthographic;
  // The box in world space, widened by a cell, as seen from the eye.
  glm::dvec3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    const double p = meta.origin[a] + (box.lo[a] - 1.0) * meta.spacing[a];
    const double q = meta.origin[a] + (box.hi[a] + 1.0) * meta.spacing[a];
    lo[a] = std::min(p, q) - camera.eye[a];
    hi[a] = std::max(p, q) - camera.eye[a];
  }
  if (!ortho && lo.x <= 0.0 && hi.x >= 0.0 && lo.y <= 0.0 && hi.y >= 0.0 && lo.z <= 0.0 && hi.z >= 0.0) return;
  glm::dvec3 corner[8];
  for (int k = 0; k < 8; ++k) corner[k] = {k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z};

  for (int y = 0; y < height; ++y) {
    const double v = (1.0 - (y + 0.5) / height * 2.0) * plane.half_h;
    // Signed side of the row's plane: points q (from the eye) with
    // q.up = v q.forward (perspective) or q.up = v (orthographic) lie on it.
    double side[8];
    for (int k = 0; k < 8; ++k) {
      const double along = glm::dot(corner[k], plane.up);
      side[k] = ortho ? along - v : along - v * glm::dot(corner[k], plane.forward);
    }
    if (!std::all_of(side, side + 8, [](double s) { return std::isfinite(s); })) continue;
    double u_lo = INFINITY, u_hi = -INFINITY;
    bool whole_row = false;
    auto extend = [&](const glm::dvec3& q) {
      double u = glm::dot(q, plane.right);
      if (!ortho) {
        const double depth = glm::dot(q, plane.forward);
        if (!(depth > 0.0)) {
          whole_row = true;
          return;
        }
        u /= depth;
      }
      if (!std::isfinite(u)) {
        whole_row = true;
        return;
      }
      u_lo = std::min(u_lo, u);
      u_hi = std::max(u_hi, u);
    };
    for (int k = 0; k < 8; ++k) {
      if (side[k] == 0.0) extend(corner[k]);
      for (int a = 0; a < 3; ++a) {
        const int j = k | (1 << a);
        if (j == k) continue;  // each edge once, from its lower corner
        if ((side[k] < 0.0 && side[j] > 0.0) || (side[k] > 0.0 && side[j] < 0.0))
          extend(corner[k] + (side[k] / (side[k] - side[j])) * (corner[j] - corner[k]));
      }
    }
    if (whole_row) continue;
    if (u_lo > u_hi) {  // no point: the row's plane misses the box
      end_[y] = 0;
      continue;
    }
    // Column x's ray is at u = ((x + 0.5) / width * 2 - 1) half_w.
    const double x_lo = (u_lo / plane.half_w + 1.0) * 0.5 * width - 0.5;
    const double x_hi = (u_hi / plane.half_w + 1.0) * 0.5 * width - 0.5;
    if (!std::isfinite(x_lo) || !std::isfinite(x_hi)) continue;
    first_[y] = static_cast<std::int32_t>(std::clamp(std::floor(x_lo) - 1.0, 0.0, static_cast<double>(width)));
    end_[y] = static_cast<std::int32_t>(std::clamp(std::ceil(x_hi) + 2.0, 0.0, static_cast<double>(width)));
  }
}

void ImageFootprint::keep_blocks(const VolumeMeta& meta, const std::vector<unsigned char>& skippable,
                                 const Camera& camera, const ImagePlane& plane, int width, int height,
                                 RowSpan painted) {
  const bool ortho = camera.projection == Projection::Orthographic;
  std::vector<Outline> outlines;
  std::vector<std::pair<int, int>> rows;  // each outline's rows [r0, r1)
  bool ok = true;
  for_visible_runs(meta.grid, skippable, [&](const int* lo, const int* hi) {
    if (!ok) return;
    glm::dvec3 corner[8];
    world_corners(meta, blocks_box(meta, lo, hi), camera.eye, corner);
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    // How far along a ray a point of the run can lie. Perspective: a ray
    // from the eye meets a point at its distance from the eye, which is at
    // least the box's and at most its farthest corner's. Orthographic: a ray
    // starts on the plane through the eye and runs along forward, so the
    // distance is the point's depth.
    double near = INFINITY, far = 0.0;
    if (!ortho) {
      glm::dvec3 gap(0.0);
      for (int a = 0; a < 3; ++a)
        gap[a] = std::max({0.0, std::min(corner[0][a], corner[7][a]), -std::max(corner[0][a], corner[7][a])});
      near = glm::length(gap);
    }
    for (const glm::dvec3& q : corner) {
      double u = glm::dot(q, plane.right), v = glm::dot(q, plane.up);
      const double depth = glm::dot(q, plane.forward);
      if (ortho) {
        near = std::min(near, depth);
        far = std::max(far, depth);
      } else {
        if (!(depth > 0.0)) ok = false;  // partly behind the eye: its outline is not that of its corners
        u /= depth;
        v /= depth;
        far = std::max(far, glm::length(q));
      }
      // Column x's and row y's rays are at u = ((x + 0.5) / width * 2 - 1) half_w, v = (1 - (y + 0.5) / height * 2)
      // half_h.
      const double x = (u / plane.half_w + 1.0) * 0.5 * width - 0.5;
      const double y = (1.0 - v / plane.half_h) * 0.5 * height - 0.5;
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(near) || !std::isfinite(far)) ok = false;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    if (!ok) return;
    const auto clamp_to = [](double v, int n) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(n))); };
    rows.emplace_back(clamp_to(std::floor(y0) - 1.0, height), clamp_to(std::ceil(y1) + 2.0, height));
    outlines.push_back({clamp_to(std::floor(x0) - 1.0, width), clamp_to(std::ceil(x1) + 2.0, width), rounded_down(near),
                        rounded_up(far)});
  });
  if (!ok) return;
  std::vector<std::int32_t> first(first_.size(), width), end(end_.size(), 0);
  std::vector<std::uint32_t> start(static_cast<std::size_t>(height) + 1, 0);
  for (std::size_t i = 0; i < outlines.size(); ++i)
    for (int r = rows[i].first; r < rows[i].second; ++r) {
      first[r] = std::min(first[r], outlines[i].c0);
      end[r] = std::max(end[r], outlines[i].c1);
      start[static_cast<std::size_t>(r) + 1]++;
    }
  for (std::size_t r = 0; r < static_cast<std::size_t>(height); ++r) start[r + 1] += start[r];
  row_outlines_.resize(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < outlines.size(); ++i)
    for (int r = rows[i].first; r < rows[i].second; ++r)
      row_outlines_[fill[static_cast<std::size_t>(r)]++] = static_cast<std::uint32_t>(i);
  painted_ = {std::clamp(painted.lo, 0, height), std::clamp(painted.hi, 0, height)};
  painted_.hi = std::max(painted_.lo, painted_.hi);
  width_ = width;
  near_.assign(static_cast<std::size_t>(painted_.hi - painted_.lo) * static_cast<std::size_t>(width), INFINITY);
  far_.assign(near_.size(), -INFINITY);
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    const Outline& o = outlines[i];
    for (int r = std::max(rows[i].first, painted_.lo); r < std::min(rows[i].second, painted_.hi); ++r) {
      const std::size_t row = static_cast<std::size_t>(r - painted_.lo) * static_cast<std::size_t>(width);
      for (int c = o.c0; c < o.c1; ++c) {
        near_[row + static_cast<std::size_t>(c)] = std::min(near_[row + static_cast<std::size_t>(c)], o.near);
        far_[row + static_cast<std::size_t>(c)] = std::max(far_[row + static_cast<std::size_t>(c)], o.far);
      }
    }
  }
  outlines_ = std::move(outlines);
  row_start_ = std::move(start);
  for (std::size_t y = 0; y < first_.size(); ++y) {
    first_[y] = std::max(first_[y], first[y]);
    end_[y] = std::max(first_[y], std::min(end_[y], end[y]));
  }
}

ImageFootprint::ImageFootprint(const VolumeMeta& meta, const std::vector<unsigned char>& skippable,
                               const IndexBox& visible, const Camera& camera, int width, int height, RowSpan painted)
    : first_(static_cast<std::size_t>(height), 0), end_(static_cast<std::size_t>(height), width) {
  if (visible.empty) {
    std::fill(end_.begin(), end_.end(), 0);
    return;
  }
  const ImagePlane plane(camera, width, height);
  keep_box(meta, visible, camera, plane, width, height);
  if (std::find(skippable.begin(), skippable.end(), 1) != skippable.end())
    keep_blocks(meta, skippable, camera, plane, width, height, painted);
}

}  // namespace vrc
