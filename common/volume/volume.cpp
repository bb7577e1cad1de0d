#include "common/volume/volume.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

namespace vrc {

std::size_t scalar_size(ScalarType t) {
  return with_scalar_type(t, [](auto v) { return sizeof v; });
}

std::string_view scalar_name(ScalarType t) {
  switch (t) {
    case ScalarType::Int8:
      return "int8";
    case ScalarType::UInt8:
      return "uint8";
    case ScalarType::Int16:
      return "int16";
    case ScalarType::UInt16:
      return "uint16";
    case ScalarType::Int32:
      return "int32";
    case ScalarType::UInt32:
      return "uint32";
    case ScalarType::Float32:
      return "float32";
    case ScalarType::Float64:
      return "float64";
  }
  return "?";
}

bool parse_scalar_name(std::string_view s, ScalarType& out) {
  static const std::pair<std::string_view, ScalarType> names[] = {
      {"int8", ScalarType::Int8},
      {"signed char", ScalarType::Int8},
      {"int8_t", ScalarType::Int8},
      {"MET_CHAR", ScalarType::Int8},
      {"uint8", ScalarType::UInt8},
      {"uchar", ScalarType::UInt8},
      {"unsigned char", ScalarType::UInt8},
      {"uint8_t", ScalarType::UInt8},
      {"MET_UCHAR", ScalarType::UInt8},
      {"int16", ScalarType::Int16},
      {"short", ScalarType::Int16},
      {"short int", ScalarType::Int16},
      {"signed short", ScalarType::Int16},
      {"signed short int", ScalarType::Int16},
      {"int16_t", ScalarType::Int16},
      {"MET_SHORT", ScalarType::Int16},
      {"uint16", ScalarType::UInt16},
      {"ushort", ScalarType::UInt16},
      {"unsigned short", ScalarType::UInt16},
      {"unsigned short int", ScalarType::UInt16},
      {"uint16_t", ScalarType::UInt16},
      {"MET_USHORT", ScalarType::UInt16},
      {"int32", ScalarType::Int32},
      {"int", ScalarType::Int32},
      {"signed int", ScalarType::Int32},
      {"int32_t", ScalarType::Int32},
      {"MET_INT", ScalarType::Int32},
      {"uint32", ScalarType::UInt32},
      {"uint", ScalarType::UInt32},
      {"unsigned int", ScalarType::UInt32},
      {"uint32_t", ScalarType::UInt32},
      {"MET_UINT", ScalarType::UInt32},
      {"float32", ScalarType::Float32},
      {"float", ScalarType::Float32},
      {"MET_FLOAT", ScalarType::Float32},
      {"float64", ScalarType::Float64},
      {"double", ScalarType::Float64},
      {"MET_DOUBLE", ScalarType::Float64},
  };
  for (const auto& [name, type] : names) {
    if (name == s) {
      out = type;
      return true;
    }
  }
  return false;
}

namespace {
double stored_at(const Volume& v, std::size_t index) {
  return with_scalar_type(v.type, [&](auto zero) {
    decltype(zero) x;
    std::memcpy(&x, v.voxels.data() + index * sizeof x, sizeof x);
    return static_cast<double>(x);
  });
}
}  // namespace

double Volume::value_at(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const auto index = static_cast<std::size_t>(i + dims[0] * (j + dims[1] * k));
  return stored_at(*this, index) * value_scale + value_offset;
}

std::array<double, 2> Volume::value_range() const {
  const auto n = static_cast<std::size_t>(voxel_count());
  if (n == 0) return {0.0, 0.0};
  // One pass in the stored type (a dataset of gigabytes: a second, not ten).
  const auto [lo, hi] = with_scalar_type(type, [&](auto zero) {
    using T = decltype(zero);
    const T* p = reinterpret_cast<const T*>(voxels.data());
    T a = p[0], b = p[0];
    for (std::size_t i = 1; i < n; ++i) {
      a = std::min(a, p[i]);
      b = std::max(b, p[i]);
    }
    return std::pair{static_cast<double>(a), static_cast<double>(b)};
  });
  double a = lo * value_scale + value_offset, b = hi * value_scale + value_offset;
  if (a > b) std::swap(a, b);
  return {a, b};
}

}  // namespace vrc
