#include "common/render/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "common/render/det_math.h"
#include "common/volume/bricks.h"

namespace vrc {

ImagePlane::ImagePlane(const Camera& cam, int width, int height) {
  forward = glm::normalize(cam.center - cam.eye);
  right = glm::cross(forward, cam.up);
  if (glm::length(right) < 1e-12) throw std::invalid_argument("camera up vector is parallel to the view direction");
  right = glm::normalize(right);
  up = glm::cross(right, forward);
  const double aspect = static_cast<double>(width) / height;
  half_h =
      cam.projection == Projection::Orthographic ? cam.ortho_height * 0.5 : det::tan(det::radians(cam.fov_deg) * 0.5);
  half_w = half_h * aspect;
}

CameraRays::CameraRays(const Camera& cam, int width, int height)
    : orthographic_(cam.projection == Projection::Orthographic), eye_(cam.eye) {
  const ImagePlane p(cam, width, height);
  forward_ = p.forward;
  const glm::dvec3 base = orthographic_ ? cam.eye : forward_;
  across_.resize(static_cast<std::size_t>(std::max(width, 0)));
  for (int x = 0; x < width; ++x) across_[x] = base + ((x + 0.5) / width * 2.0 - 1.0) * p.half_w * p.right;
  down_.resize(static_cast<std::size_t>(std::max(height, 0)));
  for (int y = 0; y < height; ++y) down_[y] = (1.0 - (y + 0.5) / height * 2.0) * p.half_h * p.up;
}

glm::dvec3 volume_center(const VolumeMeta& m) {
  const auto& d = m.dims();
  return m.origin + 0.5 * glm::dvec3(d[0] - 1, d[1] - 1, d[2] - 1) * m.spacing;
}

double volume_radius(const VolumeMeta& m) {
  const auto& d = m.dims();
  return 0.5 * glm::length(glm::dvec3(d[0], d[1], d[2]) * m.spacing);
}

bool patient_view(std::string_view name, double& azimuth_deg, double& elevation_deg) {
  // Azimuth 0 looks from -y (anterior), 90 from +x (the patient's left). At
  // elevation +-90 orbit_camera's up is the horizontal direction away from
  // the azimuth's side: azimuth 180 from above and 0 from below put the front up.
  struct View {
    std::string_view name;
    double azimuth, elevation;
  };
  static constexpr View views[] = {{"anterior", 0, 0}, {"left", 90, 0},       {"posterior", 180, 0},
                                   {"right", 270, 0},  {"superior", 180, 90}, {"inferior", 0, -90}};
  for (const View& v : views)
    if (v.name == name) {
      azimuth_deg = v.azimuth;
      elevation_deg = v.elevation;
      return true;
    }
  return false;
}

namespace {
// From the volume centre to the eye (unit), and the camera's up (unit, orthogonal to it).
void orbit_directions(const OrbitSpec& spec, glm::dvec3& dir, glm::dvec3& cam_up) {
  if (glm::length(spec.up_axis) == 0.0) throw std::invalid_argument("orbit up axis must not be zero");
  const glm::dvec3 up = glm::normalize(spec.up_axis);
  // Reference direction: the world axis least aligned with up, made orthogonal.
  // For up = +z that is -y, so azimuth 0 faces the patient's front.
  glm::dvec3 ref{0.0, -1.0, 0.0};
  if (std::abs(up.y) > std::abs(up.x) || std::abs(up.y) > std::abs(up.z)) {
    ref = std::abs(up.x) <= std::abs(up.z) ? glm::dvec3{1.0, 0.0, 0.0} : glm::dvec3{0.0, 0.0, 1.0};
  }
  ref = glm::normalize(ref - glm::dot(ref, up) * up);
  const glm::dvec3 side = glm::cross(up, ref);

  double sa, ca, se, ce;
  det::sincos(det::radians(spec.azimuth_deg), sa, ca);
  det::sincos(det::radians(spec.elevation_deg), se, ce);
  dir = ce * (ca * ref + sa * side) + se * up;
  // Up vector orthogonal to the view, so that elevation +-90 still works.
  cam_up = up - glm::dot(up, dir) * dir;
  if (glm::length(cam_up) < 1e-9) cam_up = -(ca * ref + sa * side) * (se > 0 ? 1.0 : -1.0);
  cam_up = glm::normalize(cam_up);
}
}  // namespace

Camera explicit_camera(const VolumeMeta& meta, const glm::dvec3& eye, const glm::dvec3& center, const glm::dvec3& up,
                       double fov_deg, Projection projection) {
  Camera c;
  c.eye = eye;
  c.center = center;
  c.up = up;
  c.fov_deg = fov_deg;
  c.projection = projection;
  c.ortho_height = 2.0 * volume_radius(meta);
  return c;
}

Camera turned(const Camera& c, double degrees) {
  if (degrees == 0.0) return c;
  // Rodrigues' rotation of the eye's offset about the unit up axis.
  const glm::dvec3 k = c.up / std::sqrt(glm::dot(c.up, c.up));
  const glm::dvec3 v = c.eye - c.center;
  double s = 0, co = 1;
  det::sincos(det::radians(degrees), s, co);
  Camera out = c;
  out.eye = c.center + v * co + glm::cross(k, v) * s + k * (glm::dot(k, v) * (1.0 - co));
  return out;
}

Camera orbit_orientation(const OrbitSpec& spec) {
  glm::dvec3 dir, up;
  orbit_directions(spec, dir, up);
  Camera cam;
  cam.center = glm::dvec3(0.0);
  cam.eye = dir;
  cam.up = up;
  cam.fov_deg = spec.fov_deg;
  cam.projection = spec.projection;
  return cam;
}

Camera orbit_camera(const VolumeMeta& meta, const OrbitSpec& spec, double aspect) {
  glm::dvec3 dir, cam_up;
  orbit_directions(spec, dir, cam_up);
  Camera cam;
  cam.center = spec.fit ? (spec.fit->lo + spec.fit->hi) * 0.5 : volume_center(meta);
  cam.fov_deg = spec.fov_deg;
  cam.projection = spec.projection;
  const double r = spec.fit ? 0.5 * glm::length(spec.fit->hi - spec.fit->lo) : volume_radius(meta);
  double dist = spec.distance;
  if (dist <= 0.0) {
    if (spec.projection == Projection::Perspective) {
      // The bounding sphere touches the narrower side of the view.
      const double half_v = det::radians(spec.fov_deg) * 0.5;
      const double t = det::tan(half_v) * std::min(1.0, aspect);
      dist = r * std::sqrt(1.0 + t * t) / t;
    } else {
      dist = 3.0 * r;
    }
  }
  cam.ortho_height = 2.0 * r / std::min(1.0, aspect);
  cam.eye = cam.center + dist * dir;
  cam.up = cam_up;
  return cam;
}

glm::dvec3 parse_axis(const std::string& s) {
  const std::string t = s.empty() || (s[0] != '+' && s[0] != '-') ? s : s.substr(1);
  const double sign = !s.empty() && s[0] == '-' ? -1.0 : 1.0;
  if (t == "x") return {sign, 0, 0};
  if (t == "y") return {0, sign, 0};
  if (t == "z") return {0, 0, sign};
  std::stringstream ss(s);
  glm::dvec3 v;
  char c1 = 0, c2 = 0;
  if (ss >> v.x >> c1 >> v.y >> c2 >> v.z && c1 == ',' && c2 == ',' && ss.peek() == EOF && std::isfinite(v.x) &&
      std::isfinite(v.y) && std::isfinite(v.z))
    return v;
  throw std::invalid_argument("'" + s + "' is not an axis: use x, -y, +z or X,Y,Z");
}

std::string_view projection_name(Projection p) { return p == Projection::Perspective ? "perspective" : "orthographic"; }

nlohmann::json to_json(const Camera& c) {
  nlohmann::json j{{"eye", {c.eye.x, c.eye.y, c.eye.z}},
                   {"center", {c.center.x, c.center.y, c.center.z}},
                   {"up", {c.up.x, c.up.y, c.up.z}},
                   {"fov_deg", c.fov_deg},
                   {"projection", projection_name(c.projection)}};
  if (c.projection == Projection::Orthographic) j["ortho_height"] = c.ortho_height;
  return j;
}

}  // namespace vrc
