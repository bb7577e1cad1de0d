// A scalar volume as it came from disk: voxels kept in their stored type
// (never widened to float), plus the geometry that places them in the world.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vrc {

enum class ScalarType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

// Calls f(T{}) with T the C++ type of t: the one place that maps the enum to types.
template <class F>
decltype(auto) with_scalar_type(ScalarType t, F&& f) {
  switch (t) {
    case ScalarType::Int8:
      return f(std::int8_t{});
    case ScalarType::UInt8:
      return f(std::uint8_t{});
    case ScalarType::Int16:
      return f(std::int16_t{});
    case ScalarType::UInt16:
      return f(std::uint16_t{});
    case ScalarType::Int32:
      return f(std::int32_t{});
    case ScalarType::UInt32:
      return f(std::uint32_t{});
    case ScalarType::Float32:
      return f(float{});
    case ScalarType::Float64:
      break;
  }
  return f(double{});
}

std::size_t scalar_size(ScalarType t);
std::string_view scalar_name(ScalarType t);  // "int16", "float32", ...
// Accepts our names and the common aliases of NRRD/MetaImage ("short", "MET_SHORT", ...).
bool parse_scalar_name(std::string_view s, ScalarType& out);

// Thrown by every loader; what() is one line that names the file and the problem.
struct VolumeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Volume {
  std::array<std::int64_t, 3> dims{0, 0, 0};  // x fastest, then y, then z
  glm::dvec3 spacing{1.0, 1.0, 1.0};          // mm, all > 0
  glm::dvec3 origin{0.0, 0.0, 0.0};           // voxel (0,0,0) in patient space (LPS, mm; patient_space.h)
  // Column a: the direction of index axis a in LPS (unit or not: loaders
  // store the file's vectors; to_lps_axes() leaves the identity).
  glm::dmat3 directions{1.0};
  ScalarType type = ScalarType::UInt8;
  // physical value = stored * value_scale + value_offset (NIfTI scl_slope/scl_inter)
  double value_scale = 1.0;
  double value_offset = 0.0;
  std::string modality;           // DICOM's Modality (CT, MR, ...); empty where the format does not say
  std::vector<std::byte> voxels;  // host byte order, dims[0]*dims[1]*dims[2] elements

  std::int64_t voxel_count() const { return dims[0] * dims[1] * dims[2]; }
  std::size_t byte_size() const { return static_cast<std::size_t>(voxel_count()) * scalar_size(type); }
  // Physical value of one voxel (slow path: loaders' checks and tests, not the ray loop).
  double value_at(std::int64_t i, std::int64_t j, std::int64_t k) const;
  // Min and max physical value over all voxels.
  std::array<double, 2> value_range() const;
};

}  // namespace vrc
