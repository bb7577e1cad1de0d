#include "common/volume/volume_checks.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>

#include "common/system/path_confine.h"
#include "common/volume/patient_space.h"

namespace vrc {

void fail(const std::string& path, std::string_view what) { throw VolumeError(fmt::format("{}: {}", path, what)); }

std::string quote(std::string_view text) {
  constexpr std::size_t kMaxShown = 60;
  std::string out = "'";
  for (char c : text.substr(0, kMaxShown)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (text.size() > kMaxShown) out += "...";
  return out + "'";
}

void check_dimension(const std::string& path, std::int64_t dimension) {
  if (dimension >= 4) fail(path, fmt::format("{}-D data not supported (only 3-D volumes)", dimension));
  if (dimension != 3) fail(path, fmt::format("unsupported dimension {} (only 3-D volumes)", dimension));
}

ScalarType parse_type(const std::string& path, std::string_view name) {
  ScalarType t;
  if (!parse_scalar_name(name, t)) {
    fail(path, fmt::format("unsupported type {} (only 8-, 16-, 32-bit integers, float and double)", quote(name)));
  }
  return t;
}

std::uint64_t check_geometry(const std::string& path, const Volume& v, std::uint64_t max_bytes) {
  std::int64_t count = 1;
  for (int a = 0; a < 3; ++a) {
    if (v.dims[a] <= 0) fail(path, fmt::format("size of axis {} must be positive, got {}", a, v.dims[a]));
    // Dividing first keeps the product from overflowing on lying headers.
    if (v.dims[a] > kMaxVoxels / count) {
      fail(path, fmt::format("too many voxels: {} x {} x {} is more than 2^34", v.dims[0], v.dims[1], v.dims[2]));
    }
    count *= v.dims[a];
  }
  const std::uint64_t bytes = static_cast<std::uint64_t>(count) * scalar_size(v.type);
  if (bytes > max_bytes) {
    const std::string limit =
        max_bytes % (1 << 30) == 0 ? fmt::format("{} GiB", max_bytes >> 30) : fmt::format("{} bytes", max_bytes);
    fail(path, fmt::format("{} bytes of voxels exceeds the limit of {}", bytes, limit));
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(v.spacing[a]) || v.spacing[a] <= 0) {
      fail(path, fmt::format("spacing must be positive and finite, axis {} has {}", a, v.spacing[a]));
    }
    if (!std::isfinite(v.origin[a])) fail(path, fmt::format("origin must be finite, axis {} has {}", a, v.origin[a]));
  }
  unit_directions(path, v.directions);  // each a direction, and the three independent
  return bytes;
}

void check_confined(const std::string& header_path, const std::string& data_path, const std::string& root) {
  if (!root.empty() && !confined_path(root, data_path))
    fail(header_path, fmt::format("its data file {} is outside the data root {}", quote(data_path), root));
}

void allocate_voxels(const std::string& path, Volume& v) {
  try {
    v.voxels.resize(v.byte_size());
  } catch (const std::bad_alloc&) {
    fail(path, fmt::format("cannot allocate {} bytes for the voxels", v.byte_size()));
  }
}

namespace {
template <class U>
void swap_each(std::byte* p, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i, p += sizeof(U)) {
    U u;
    std::memcpy(&u, p, sizeof u);
    if constexpr (sizeof(U) == 2) u = __builtin_bswap16(u);
    if constexpr (sizeof(U) == 4) u = __builtin_bswap32(u);
    if constexpr (sizeof(U) == 8) u = __builtin_bswap64(u);
    std::memcpy(p, &u, sizeof u);
  }
}

// The renderer samples, interpolates and differentiates in float32. A NaN or
// Inf voxel would poison every ray that touches it; a value beyond float32's
// range would become Inf there, and values spanning more than that range
// would overflow the differences of neighbouring voxels into Inf and NaN.
// So all of these are refused here, with the voxel or the range named.
template <class T>
void check_values(const std::string& path, const Volume& v) {
  const auto count = static_cast<std::size_t>(v.voxel_count());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < count; ++i) {
    T t;
    std::memcpy(&t, v.voxels.data() + i * sizeof t, sizeof t);
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(t)) {
        const auto x = static_cast<std::int64_t>(i) % v.dims[0];
        const auto y = static_cast<std::int64_t>(i) / v.dims[0] % v.dims[1];
        const auto z = static_cast<std::int64_t>(i) / (v.dims[0] * v.dims[1]);
        fail(path, fmt::format("non-finite voxel value {} at index {} (x {}, y {}, z {})", t, i, x, y, z));
      }
    }
    lo = std::min(lo, static_cast<double>(t));
    hi = std::max(hi, static_cast<double>(t));
  }
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  auto check = [&](std::string_view what, double a, double b) {
    if (a > b) std::swap(a, b);
    if (std::max(-a, b) > kFloatMax)
      fail(path, fmt::format("{} {:g} is beyond float32's range, in which voxels are rendered", what,
                             std::abs(a) > b ? a : b));
    if (b - a > kFloatMax)
      fail(path,
           fmt::format("{}s span {:g} .. {:g}, more than float32 holds: their differences would overflow", what, a, b));
  };
  check("voxel value", lo, hi);
  if (v.value_scale != 1.0 || v.value_offset != 0.0)
    check("scaled voxel value", lo * v.value_scale + v.value_offset, hi * v.value_scale + v.value_offset);
}
}  // namespace

void finish_voxels(const std::string& path, Volume& v, bool big_endian) {
  const auto count = static_cast<std::size_t>(v.voxel_count());
  if (big_endian != (std::endian::native == std::endian::big)) {
    switch (scalar_size(v.type)) {
      case 2:
        swap_each<std::uint16_t>(v.voxels.data(), count);
        break;
      case 4:
        swap_each<std::uint32_t>(v.voxels.data(), count);
        break;
      case 8:
        swap_each<std::uint64_t>(v.voxels.data(), count);
        break;
      default:
        break;
    }
  }
  // Integers of up to 32 bits lie well within float32, unless scaled.
  const bool floating = v.type == ScalarType::Float32 || v.type == ScalarType::Float64;
  if (floating || v.value_scale != 1.0 || v.value_offset != 0.0)
    with_scalar_type(v.type, [&](auto zero) { check_values<decltype(zero)>(path, v); });
}

}  // namespace vrc
