#include "brick_dealer.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <glm/geometric.hpp>

namespace vrc::master {

namespace {
struct View {
  glm::dvec3 eye, fwd, right, up;
  double half_w, half_h;  // of the image plane, at depth 1 (perspective) or in mm (orthographic)
  bool ortho;
};

View view_of(const FrameSetup& f) {
  const Camera& c = f.camera;
  View v;
  v.eye = c.eye;
  v.fwd = glm::normalize(c.center - c.eye);
  v.right = glm::normalize(glm::cross(v.fwd, c.up));
  v.up = glm::cross(v.right, v.fwd);
  v.ortho = c.projection == Projection::Orthographic;
  v.half_h = v.ortho ? 0.5 * c.ortho_height : std::tan(c.fov_deg * 3.14159265358979323846 / 360.0);
  v.half_w = v.half_h * f.width / f.height;
  return v;
}

// The pixel (x, y) a world point projects to, clamped into the image.
std::pair<std::int64_t, std::int64_t> project(const FrameSetup& f, const View& v, const glm::dvec3& p) {
  const glm::dvec3 d = p - v.eye;
  const double depth = v.ortho ? 1.0 : std::max(1e-9, glm::dot(d, v.fwd));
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
  const View v = view_of(frame);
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
    keyed[pos].emplace_back(std::max(top, first_row), glm::dot(centre - v.eye, v.fwd), id);
  }
  for (std::size_t i = 0; i < bands.size(); ++i) {
    std::sort(keyed[i].begin(), keyed[i].end());
    for (const auto& k : keyed[i]) dealt[i].push_back(std::get<2>(k));
  }
  return dealt;
}

}  // namespace vrc::master
