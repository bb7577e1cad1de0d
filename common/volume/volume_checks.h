// Checks every loader applies before trusting a header, and the fix-ups it
// applies to voxels once they are read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/volume/volume.h"

namespace vrc {

// Past these a header is taken to be lying or corrupt rather than big.
inline constexpr std::int64_t kMaxVoxels = std::int64_t{1} << 34;
inline constexpr std::uint64_t kMaxVolumeBytes = std::uint64_t{16} << 30;

[[noreturn]] void fail(const std::string& path, std::string_view what);
// Header text made safe for a one-line message: printable and short.
std::string quote(std::string_view text);

// Only 3-D volumes of one scalar per voxel are rendered.
void check_dimension(const std::string& path, std::int64_t dimension);
ScalarType parse_type(const std::string& path, std::string_view name);

// Returns the voxel byte count once dims, spacing and origin are sane and
// within the limits, so callers can compare it with the data they have.
std::uint64_t check_geometry(const std::string& path, const Volume& v, std::uint64_t max_bytes = kMaxVolumeBytes);
// A header's data file must lie below `root` (if set), like the header.
void check_confined(const std::string& header_path, const std::string& data_path, const std::string& root);
// Sizes v.voxels for its geometry; only after check_geometry has passed.
void allocate_voxels(const std::string& path, Volume& v);
// Brings voxels stored in the given byte order to host order, then rejects
// NaN and Inf, and values (stored or scaled) that float32 cannot hold or
// whose differences it cannot hold: the renderer works in float32.
void finish_voxels(const std::string& path, Volume& v, bool big_endian);

}  // namespace vrc
