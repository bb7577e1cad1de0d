#include "brick_dealer.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace vrc::master {

namespace {
// The pixel index a world point projects to, clamped into the image.
std::uint32_t project(const FrameSetup& f, const glm::dvec3& p) {
  const Camera& c = f.camera;
  const glm::dvec3 fwd = glm::normalize(c.center - c.eye);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
  const glm::dvec3 up = glm::cross(right, fwd);
  const glm::dvec3 d = p - c.eye;
  double u, v;
  if (c.projection == Projection::Orthographic) {
    u = glm::dot(d, right) / (0.5 * c.ortho_height * f.width / f.height);
    v = glm::dot(d, up) / (0.5 * c.ortho_height);
  } else {
    const double depth = std::max(1e-9, glm::dot(d, fwd));
    const double t = std::tan(c.fov_deg * 3.14159265358979323846 / 360.0);
    u = glm::dot(d, right) / depth / (t * f.width / f.height);
    v = glm::dot(d, up) / depth / t;
  }
  const auto x = static_cast<std::int64_t>(std::floor((u + 1.0) * 0.5 * f.width));
  const auto y = static_cast<std::int64_t>(std::floor((1.0 - v) * 0.5 * f.height));
  const auto cx = std::clamp<std::int64_t>(x, 0, f.width - 1), cy = std::clamp<std::int64_t>(y, 0, f.height - 1);
  return static_cast<std::uint32_t>(cy * f.width + cx);
}
}  // namespace

std::vector<int> deal_bricks(const FrameSetup& frame, const std::vector<proto::PixelRange>& bands) {
  const VolumeMeta& m = frame.meta;
  const BrickGrid& g = m.grid;
  std::vector<int> owner(g.brick_count(), -1);
  if (bands.empty()) return owner;
  for (BrickId id = 0; id < g.brick_count(); ++id) {
    if (frame.brick_transparent(id)) continue;
    const auto bc = g.coords(id);
    glm::dvec3 centre;
    for (int a = 0; a < 3; ++a)
      centre[a] = 0.5 * static_cast<double>(g.cell_begin(a, bc[a]) + g.cell_end(a, bc[a]));
    const std::uint32_t pixel = project(frame, m.origin + centre * m.spacing);
    int pos = static_cast<int>(bands.size()) - 1;
    for (std::size_t i = 0; i < bands.size(); ++i)
      if (pixel < bands[i].first + bands[i].count) {
        pos = static_cast<int>(i);
        break;
      }
    owner[id] = pos;
  }
  return owner;
}

}  // namespace vrc::master
