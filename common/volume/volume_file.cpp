#include "common/volume/volume_file.h"

#include <fmt/format.h>

#include <filesystem>
#include <system_error>

#include "common/volume/volume_checks.h"

namespace vrc {

InputFile open_input(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) fail(path, "cannot open: no such file");
  if (!std::filesystem::is_regular_file(status)) fail(path, "cannot open: not a regular file");
  InputFile f;
  f.size = std::filesystem::file_size(path, ec);
  if (!ec) f.stream.open(path, std::ios::binary);
  if (ec || !f.stream) fail(path, "cannot open: file is not readable");
  return f;
}

namespace {
void read_raw(const VoxelSource& src, InputFile& f, Volume& v) {
  const std::uint64_t bytes = v.byte_size();
  if (src.at_end && f.size < bytes) {
    fail(src.path, fmt::format("truncated data: file has {} bytes, the voxels alone need {}", f.size, bytes));
  }
  const std::uint64_t start = src.at_end ? f.size - bytes : src.offset + src.skip;
  if (f.size != start + bytes) {
    fail(src.path, fmt::format("{}: file has {} bytes, expected {} + {} bytes of voxels = {}",
                               f.size < start + bytes ? "truncated data" : "extra data after the voxels", f.size, start,
                               bytes, start + bytes));
  }
  // Read, not memory-mapped: a master keeps a dataset for as long as jobs
  // use it, and a mapped file cut short or rewritten under it (a data root
  // is a shared folder) would kill it with SIGBUS on the next brick it cuts.
  // Reading a gigabyte from the page cache into fresh memory takes about
  // half a second here, most of it the kernel faulting the pages in.
  allocate_voxels(src.path, v);
  f.stream.seekg(static_cast<std::streamoff>(start));
  f.stream.read(reinterpret_cast<char*>(v.voxels.data()), static_cast<std::streamsize>(bytes));
  if (static_cast<std::uint64_t>(f.stream.gcount()) != bytes) fail(src.path, "read error in voxel data");
}
}  // namespace

void inflate_voxels(const std::string& path, InflateStream& z, std::uint64_t skip, bool big_endian, Volume& v) {
  z.check_can_hold(skip + v.byte_size());
  allocate_voxels(path, v);
  z.skip(skip);
  z.read(v.voxels.data(), v.voxels.size());
  z.expect_end();
  finish_voxels(path, v, big_endian);
}

void read_voxels(const VoxelSource& src, Volume& v) {
  InputFile f = open_input(src.path);
  if (!src.compressed) {
    read_raw(src, f, v);
    finish_voxels(src.path, v, src.big_endian);
    return;
  }
  if (f.size < src.offset) fail(src.path, "truncated compressed data: file ends before the data starts");
  const std::uint64_t input = f.size - src.offset;
  if (src.compressed_bytes && *src.compressed_bytes != input) {
    fail(src.path, fmt::format("header says {} bytes of compressed data, file has {}", *src.compressed_bytes, input));
  }
  f.stream.seekg(static_cast<std::streamoff>(src.offset));
  InflateStream z(src.path, f.stream, input);
  inflate_voxels(src.path, z, src.skip, src.big_endian, v);
}

}  // namespace vrc
