// Pinhole (perspective) and orthographic cameras, and the orbit that turns the
// eye about the volume centre. Pixel (x, y), y = 0 the top row, is sampled
// through its centre.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

namespace vrc {

struct VolumeMeta;

enum class Projection { Perspective, Orthographic };

struct Camera {
  glm::dvec3 eye{0.0, -1.0, 0.0};
  glm::dvec3 center{0.0, 0.0, 0.0};
  glm::dvec3 up{0.0, 0.0, 1.0};
  double fov_deg = 30.0;  // vertical field of view (perspective)
  Projection projection = Projection::Perspective;
  double ortho_height = 1.0;  // world height of the view (orthographic)
};

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 dir;  // unit length
};

// A camera's image plane for a width x height image: the centre of pixel
// (x, y) lies at u right + v up from the plane's centre, with
// u = ((x + 0.5) / width * 2 - 1) half_w and v = (1 - (y + 0.5) / height * 2) half_h.
// In perspective the plane is at distance 1 in front of the eye (a pixel's
// ray runs along forward + u right + v up); orthographic rays start on the
// plane through the eye and run along forward.
struct ImagePlane {
  glm::dvec3 forward, right, up;  // orthonormal
  double half_w, half_h;          // tangents (perspective) or world units (orthographic)

  ImagePlane(const Camera& cam, int width, int height);
};

// Per-frame constants of a camera, so a pixel's ray costs a few adds (and,
// in perspective, a normalisation). The point on the image plane is
// (base + u right) + v up for the pixel centre's (u, v): the first sum
// depends on the column only and v up on the row only, so each is kept per
// column and per row.
class CameraRays {
 public:
  CameraRays(const Camera& cam, int width, int height);
  Ray ray(int x, int y) const {
    const glm::dvec3 p = across_[static_cast<std::size_t>(x)] + down_[static_cast<std::size_t>(y)];
    if (orthographic_) return {p, forward_};
    return {eye_, glm::normalize(p)};
  }

 private:
  bool orthographic_;
  glm::dvec3 eye_, forward_;
  std::vector<glm::dvec3> across_;  // per column: base + u right, base the eye (ortho) or the forward vector
  std::vector<glm::dvec3> down_;    // per row: v up
};

// A box in world space (mm), for the camera to frame.
struct Box {
  glm::dvec3 lo, hi;
};

struct OrbitSpec {
  // What the eye's distance fits in view, and the orbit turns about: the
  // whole volume, or this box (visible_box(): what the transfer function shows).
  std::optional<Box> fit;
  glm::dvec3 up_axis{0.0, 0.0, 1.0};
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double distance = 0.0;  // 0: fit the whole volume in view
  double fov_deg = 30.0;
  Projection projection = Projection::Perspective;
};

// The eye on a sphere about the volume centre. Azimuth 0 looks along the
// volume's +y from its -y side (the anterior side of a CT in DICOM axes) when
// the up axis is +z; in general from the direction of the world axis least
// aligned with the up axis.
Camera orbit_camera(const VolumeMeta& meta, const OrbitSpec& spec, double aspect);
// An explicit camera (eye, centre and up given), whose orthographic view
// spans the volume's diameter.
Camera explicit_camera(const VolumeMeta& meta, const glm::dvec3& eye, const glm::dvec3& center, const glm::dvec3& up,
                       double fov_deg, Projection projection);
// The camera with its eye turned `degrees` about the line through its centre
// along its up vector, right-handed (the orbit of an explicit camera: frame
// i turned by its azimuth). Deterministic (det_math.h): the cluster's frames
// equal vrc render's.
Camera turned(const Camera& c, double degrees);
// The same orbit's orientation alone (eye one unit from the origin): what
// the frame's edges face, known without the volume (orientation_marker.h).
Camera orbit_orientation(const OrbitSpec& spec);
// The six views of a patient, for an orbit about the superior axis (the
// default up axis, +z: volumes are in LPS axes, patient_space.h): the
// azimuth and elevation that look at the patient from that side. From the
// front, back and sides the head is up; from above (superior) and below
// (inferior) the front is, as radiologists read axial images. Names:
// anterior, posterior, left, right, superior, inferior. False for any other.
bool patient_view(std::string_view name, double& azimuth_deg, double& elevation_deg);

// World-space centre and bounding-sphere radius of the volume box.
glm::dvec3 volume_center(const VolumeMeta& meta);
double volume_radius(const VolumeMeta& meta);

// "x", "-y", "+z" or "x,y,z".
glm::dvec3 parse_axis(const std::string& s);
std::string_view projection_name(Projection p);
nlohmann::json to_json(const Camera& c);

}  // namespace vrc
