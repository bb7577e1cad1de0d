// Volumes made by code, for tests and demos with known answers.
#pragma once

#include <functional>

#include "common/volume/volume.h"

namespace vrc {

// Every voxel holds `value` (float32).
Volume constant_volume(std::array<std::int64_t, 3> dims, glm::dvec3 spacing, float value);
// Voxel (i, j, k) holds f(i, j, k) as the given type (values are rounded for integer types).
Volume function_volume(std::array<std::int64_t, 3> dims, glm::dvec3 spacing, ScalarType type,
                       const std::function<double(std::int64_t, std::int64_t, std::int64_t)>& f);
// A ball of `inside` in a background of `outside`, centred, radius as a fraction of the half-extent.
Volume sphere_volume(std::int64_t n, float inside, float outside, double radius_fraction);
// The 3-D Shepp-Logan head phantom (Kak & Slaney's ellipsoids), int16 in
// pseudo-HU: background -1000, skull about 1000, brain about 20.
Volume shepp_logan_volume(std::int64_t n);

}  // namespace vrc
