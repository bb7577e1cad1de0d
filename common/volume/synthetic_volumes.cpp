#include "common/volume/synthetic_volumes.h"

#include <cmath>
#include <cstring>

namespace vrc {

namespace {
void store_as(ScalarType type, std::byte* p, double v) {
  with_scalar_type(type, [&](auto zero) {
    using T = decltype(zero);
    T t;
    if constexpr (std::is_integral_v<T>) t = static_cast<T>(std::llround(v));
    else t = static_cast<T>(v);
    std::memcpy(p, &t, sizeof t);
  });
}
}  // namespace

Volume function_volume(std::array<std::int64_t, 3> dims, glm::dvec3 spacing, ScalarType type,
                       const std::function<double(std::int64_t, std::int64_t, std::int64_t)>& f) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.type = type;
  v.voxels.resize(v.byte_size());
  const std::size_t es = scalar_size(type);
  std::byte* p = v.voxels.data();
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i, p += es) store_as(type, p, f(i, j, k));
  return v;
}

Volume constant_volume(std::array<std::int64_t, 3> dims, glm::dvec3 spacing, float value) {
  return function_volume(dims, spacing, ScalarType::Float32, [value](auto, auto, auto) { return value; });
}

Volume sphere_volume(std::int64_t n, float inside, float outside, double radius_fraction) {
  const double c = 0.5 * static_cast<double>(n - 1), r = radius_fraction * 0.5 * static_cast<double>(n);
  return function_volume({n, n, n}, {1.0, 1.0, 1.0}, ScalarType::Float32, [=](auto i, auto j, auto k) {
    const double dx = i - c, dy = j - c, dz = k - c;
    return dx * dx + dy * dy + dz * dz <= r * r ? inside : outside;
  });
}

Volume shepp_logan_volume(std::int64_t n) {
  struct Ellipsoid {
    double x, y, z, a, b, c, phi_deg, density;
  };
  // Kak & Slaney's 3-D head phantom, densities scaled to pseudo-HU.
  static const Ellipsoid kE[] = {
      {0.0, 0.0, 0.0, 0.69, 0.92, 0.9, 0, 2000},        {0.0, 0.0, 0.0, 0.6624, 0.874, 0.88, 0, -980},
      {-0.22, 0.0, -0.25, 0.41, 0.16, 0.21, 108, -20},  {0.22, 0.0, -0.25, 0.31, 0.11, 0.22, 72, -20},
      {0.0, 0.35, -0.25, 0.21, 0.25, 0.5, 0, 10},       {0.0, 0.1, -0.25, 0.046, 0.046, 0.046, 0, 10},
      {-0.08, -0.65, -0.25, 0.046, 0.023, 0.02, 0, 10}, {0.06, -0.65, -0.25, 0.046, 0.023, 0.02, 90, 10},
      {0.06, -0.105, 0.625, 0.056, 0.04, 0.1, 90, 20},  {0.0, 0.1, 0.625, 0.056, 0.056, 0.1, 0, -20},
  };
  const double h = 0.5 * static_cast<double>(n - 1);
  return function_volume({n, n, n}, {1.0, 1.0, 1.0}, ScalarType::Int16, [&](auto i, auto j, auto k) {
    const double x = (i - h) / h, y = (j - h) / h, z = (k - h) / h;
    double v = -1000.0;
    for (const auto& e : kE) {
      const double phi = e.phi_deg * 3.14159265358979323846 / 180.0;
      const double cx = x - e.x, cy = y - e.y, cz = z - e.z;
      const double u = cx * std::cos(phi) + cy * std::sin(phi), w = -cx * std::sin(phi) + cy * std::cos(phi);
      if ((u * u) / (e.a * e.a) + (w * w) / (e.b * e.b) + (cz * cz) / (e.c * e.c) <= 1.0) v += e.density;
    }
    return v;
  });
}

}  // namespace vrc
