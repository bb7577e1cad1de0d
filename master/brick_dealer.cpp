#include "brick_dealer.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <tuple>

#include "common/render/camera.h"

namespace vrc::master {

namespace {
// The pixel (x, y) a world point projects to, clamped into the image.
std::pair<std::int64_t, std::int64_t> project(const FrameSetup& f, const ImagePlane& v, const glm::dvec3& p) {
  const glm::dvec3 d = p - f.camera.eye;
  const double depth = f.camera.projection == Projection::Orthographic ? 1.0 : std::max(1e-9, glm::dot(d, v.forward));
  const double u = glm::dot(d, v.right) / depth / v.half_w, w = glm::dot(d, v.up) / depth / v.half_h;
  const auto x = static_cast<std::int64_t>(std::floor((u + 1.0) * 0.5 * f.width));
  const auto y = static_cast<std::int64_t>(std::floor((1.0 - w) * 0.5 * f.height));
  return {std::clamp<std::int64_t>(x, 0, f.width - 1), std::clamp<std::int64_t>(y, 0, f.height - 1)};
}

glm::dvec3 world(const VolumeMeta& m, const glm::dvec3& voxel) { return m.origin + voxel * m.spacing; }
}  // namespace

std::vector<std::vector<BrickId>> deal_bricks(const FrameSetup& frame, const std::vector<proto::PixelRange>& bands) {
  const VolumeMeta& m = frame.meta;
  const BrickGrid& g = m.grid;
  const ImagePlane v(frame.camera, frame.width, frame.height);
  std::vector<std::vector<BrickId>> dealt(bands.size());
  if (bands.empty()) return dealt;
  // Per band: (row first needed, depth of the centre, brick).
  std::vector<std::vector<std::tuple<std::int64_t, double, BrickId>>> keyed(bands.size());
  for (BrickId id = 0; id < g.brick_count(); ++id) {
    if (frame.brick_transparent(id)) continue;
    const auto bc = g.coords(id);
    glm::dvec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = static_cast<double>(g.cell_begin(a, bc[a]));
      hi[a] = static_cast<double>(g.cell_end(a, bc[a]));
    }
    const glm::dvec3 centre = world(m, 0.5 * (lo + hi));
    const auto [cx, cy] = project(frame, v, centre);
    const std::uint64_t pixel = static_cast<std::uint64_t>(cy) * frame.width + static_cast<std::uint64_t>(cx);
    std::size_t pos = bands.size() - 1;
    for (std::size_t i = 0; i < bands.size(); ++i)
      if (pixel < std::uint64_t{bands[i].first} + bands[i].count) {
        pos = i;
        break;
      }
    // The top row of the box's outline: the first rays that may cross it.
    std::int64_t top = frame.height;
    for (int corner = 0; corner < 8; ++corner) {
      const glm::dvec3 p{corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z};
      top = std::min(top, project(frame, v, world(m, p)).second);
    }
    const std::int64_t first_row = bands[pos].first / frame.width;
    keyed[pos].emplace_back(std::max(top, first_row), glm::dot(centre - frame.camera.eye, v.forward), id);
  }
  for (std::size_t i = 0; i < bands.size(); ++i) {
    std::sort(keyed[i].begin(), keyed[i].end());
    for (const auto& k : keyed[i]) dealt[i].push_back(std::get<2>(k));
  }
  return dealt;
}

}  // namespace vrc::master
