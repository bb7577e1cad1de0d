// Which pixels of a frame can see anything: begin_ray() asks this first.
//
// Most rays of a frame see no part of the volume that the transfer function
// leaves visible: for the sample CT at 512x512, 64% of them miss the volume
// box, and more pass only through blocks the table makes transparent. Such a
// ray takes no sample outside skipped blocks, so it ends as the background,
// and it is told apart per image row before its camera ray and ray-box test
// are computed.
//
// The rays of one row sweep a plane (through the eye in perspective); the
// plane cuts a box in a convex polygon, and the rays that meet the polygon
// are those between its extreme vertices as seen along the rays. So the
// columns of a row that may see the box form an interval, found from the
// polygon's vertices and widened by a column on each side, and the box by a
// cell, so that rounding cannot move a ray outside the interval into the box.
// Where the eye is inside the box, or part of the polygon lies behind it, the
// whole row is kept. Where some blocks are skippable, each row is then
// narrowed to the union of the outlines of the visible blocks (runs of them
// along x, each outline the rectangle about its projected corners, widened
// by a column or row), unless one lies partly behind the eye.
//
// The same outlines bound where along its ray a kept pixel can meet a
// visible block: between the least distance of the runs whose outlines
// cover the pixel and the greatest (from the eye to the run's box, or the
// box's depths in orthographic view). begin_ray() starts the ray's samples
// there and ends them there: the samples outside lie in skipped blocks,
// which the ray then never visits. For the sample CT this drops a quarter of
// the skipped blocks' visits (282 K -> 211 K a frame at 512x512).
//
// The outlines are kept, listed by the rows they cover, and painted into
// per-pixel tables only for the rows asked for: a slave's own (painted for
// the whole image they cost every slave 6.4 ms of every frame at 2048x2048,
// whatever its share, with the daemons' heap, and 117 ms with glibc's
// default one, which hands the tables back to the kernel every frame). A pixel of another row (help from a neighbour)
// takes its bounds from its row's list: the same numbers, some 20 ns a ray dearer (the sample CT at 512x512 rendered
// 11% slower with no tables at all).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/vec3.hpp>
#include <limits>
#include <vector>

#include "common/render/camera.h"
#include "common/volume/bricks.h"

namespace vrc {

// A box in the index space of the ray caster (voxel centres at integers).
struct IndexBox {
  glm::dvec3 lo{0.0}, hi{0.0};
  bool empty = true;
};

// Rows [lo, hi) of an image; by default all.
struct RowSpan {
  int lo = 0, hi = std::numeric_limits<int>::max();
};

// The positions whose samples fall in a block that `skippable` does not mark,
// widened by a cell and kept within the volume box [-0.5, dims - 0.5]; the
// whole volume box if nothing is skippable. Samples are clamped into the
// volume, so the first and last blocks on an axis cover everything beyond them.
IndexBox visible_box(const VolumeMeta& meta, const std::vector<unsigned char>& skippable);

class ImageFootprint {
 public:
  ImageFootprint() = default;
  // `visible`: visible_box(meta, skippable); `painted`: the rows whose
  // pixels' depths are tabled (the others' are looked up).
  ImageFootprint(const VolumeMeta& meta, const std::vector<unsigned char>& skippable, const IndexBox& visible,
                 const Camera& camera, int width, int height, RowSpan painted = {});

  // False only if the ray of pixel (x, y) misses the box.
  bool may_see(int x, int y) const { return x >= first_[y] && x < end_[y]; }
  // The columns [first, end) of row y that may see the box.
  int first(int y) const { return first_[y]; }
  int end(int y) const { return end_[y]; }
  // The distances along the ray of pixel (x, y), from its origin (the eye,
  // or its point on the orthographic image plane), between which it may
  // meet a visible block; near > far if it meets none.
  struct Depths {
    float near, far;
  };
  Depths depths(int x, int y) const {
    if (row_start_.empty()) return {0.0f, INFINITY};
    if (y >= painted_.lo && y < painted_.hi) {
      const std::size_t i =
          static_cast<std::size_t>(y - painted_.lo) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
      return {near_[i], far_[i]};
    }
    Depths d{INFINITY, -INFINITY};
    for (std::uint32_t i = row_start_[static_cast<std::size_t>(y)]; i < row_start_[static_cast<std::size_t>(y) + 1];
         ++i) {
      const Outline& o = outlines_[row_outlines_[i]];
      if (x < o.c0 || x >= o.c1) continue;
      d.near = std::min(d.near, o.near);
      d.far = std::max(d.far, o.far);
    }
    return d;
  }

 private:
  // Narrows each row to the columns that may see `box` (its plane's polygon).
  void keep_box(const VolumeMeta& meta, const IndexBox& box, const Camera& camera, const ImagePlane& plane, int width,
                int height);
  // Narrows each row further to the union of the outlines of the runs of
  // visible blocks (each the rectangle about its projected corners), unless
  // a run lies partly behind the eye.
  void keep_blocks(const VolumeMeta& meta, const std::vector<unsigned char>& skippable, const Camera& camera,
                   const ImagePlane& plane, int width, int height, RowSpan painted);

  struct Outline {
    int c0, c1;       // columns [c0, c1)
    float near, far;  // distances along the rays, rounded outwards
  };

  std::vector<std::int32_t> first_, end_;
  // The outlines of the runs of visible blocks, and per row (CSR: row y's
  // are row_outlines_[row_start_[y] .. row_start_[y + 1])) those covering
  // it; empty (no bound) unless keep_blocks() narrowed the rows.
  std::vector<Outline> outlines_;
  std::vector<std::uint32_t> row_start_, row_outlines_;
  // The painted rows (within the image), and their pixels' depths, row by row.
  RowSpan painted_{0, 0};
  int width_ = 0;
  std::vector<float> near_, far_;
};

}  // namespace vrc
