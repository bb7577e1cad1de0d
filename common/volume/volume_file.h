// Reading the bytes of volume files: opening them, and getting voxels from
// raw or compressed data into an already checked Volume.
#pragma once

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

#include "common/volume/volume.h"
#include "common/volume/zlib_stream.h"

namespace vrc {

struct InputFile {
  std::ifstream stream;
  std::uint64_t size = 0;
};
InputFile open_input(const std::string& path);

struct VoxelSource {
  std::string path;          // the file holding the voxels
  std::uint64_t offset = 0;  // where the data (raw bytes or compressed stream) starts
  std::uint64_t skip = 0;    // bytes of decoded data before the voxels
  bool at_end = false;       // raw voxels are the file's last bytes, whatever precedes them
  bool compressed = false;   // one zlib or gzip stream running to the end of the file
  std::optional<std::uint64_t> compressed_bytes = std::nullopt;  // stream length, when the header states it
  bool big_endian = false;
};

// Fills v.voxels, in host order, from src; v's geometry must have passed
// check_geometry. The file size is checked before anything is allocated.
void read_voxels(const VoxelSource& src, Volume& v);
// The same for a stream the caller has already started (the NIfTI header
// lives inside the .nii.gz stream): skips, reads, and demands the end.
void inflate_voxels(const std::string& path, InflateStream& z, std::uint64_t skip, bool big_endian, Volume& v);

}  // namespace vrc
