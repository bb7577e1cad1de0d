// Small builders shared by the render tests.
#pragma once

#include <cstring>

#include "common/render/frame_setup.h"
#include "common/render/render_image.h"
#include "common/render/transfer_function.h"
#include "common/volume/synthetic_volumes.h"

namespace vrc::test {

// A transfer function with constant colour and opacity over all values.
inline TransferFunction constant_tf(glm::dvec3 rgb, double alpha, double unit_length = 1.0) {
  TransferFunction tf;
  tf.name = "constant";
  tf.unit_length = unit_length;
  tf.color = {{-1e6, rgb}, {1e6, rgb}};
  tf.opacity = {{-1e6, alpha}, {1e6, alpha}};
  return tf;
}

// Stiff, over [0, 60 k]: a peak one unit wide at 20 k and a step from 0 to 1
// within one unit at 40 k, the colour changing across both.
inline TransferFunction stiff_tf(double k = 1.0) {
  TransferFunction tf;
  tf.name = "stiff";
  tf.color = {{0, {0.2, 0.9, 0.3}}, {20 * k, {0.9, 0.3, 0.2}}, {40 * k, {0.3, 0.4, 1.0}}, {60 * k, {1.0, 1.0, 1.0}}};
  tf.opacity = {
      {0, 0.0},     {20 * k - 0.5, 0.0}, {20 * k, 0.6}, {20 * k + 0.5, 0.0}, {40 * k - 0.5, 0.0}, {40 * k + 0.5, 1.0},
      {60 * k, 1.0}};
  return tf;
}

inline RenderSettings unshaded_exact() {
  RenderSettings s;
  s.shading.enabled = false;
  s.early_termination = 1.0;
  return s;
}

// An orthographic camera looking along +x through the whole volume.
inline Camera ortho_along_x(const VolumeMeta& m) {
  Camera c;
  c.projection = Projection::Orthographic;
  c.center = volume_center(m);
  c.eye = c.center - glm::dvec3(10.0 * volume_radius(m) + 10.0, 0.0, 0.0);
  c.up = {0.0, 0.0, 1.0};
  c.ortho_height = 0.5 * volume_radius(m);
  return c;
}

inline bool same_bytes(const std::vector<PixelColor>& a, const std::vector<PixelColor>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(PixelColor)) == 0;
}

}  // namespace vrc::test
