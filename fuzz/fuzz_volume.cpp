// libFuzzer target: the volume loaders on any file. The first byte picks the
// file's suffix (volume_suffixes(), modulo their number); the rest is the file, written where the loader can reach only
// its own folder (a header may name a data file, which must stay there too). Every outcome is a Volume or a
// VolumeError.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/volume/volume_formats.h"
#include "common/volume/volume_io.h"

using namespace vrc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string_view> suffixes = volume_suffixes();
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("vrc-fuzz-volume-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  if (size < 1) return 0;
  const std::string path = (dir / ("in" + std::string(suffixes[data[0] % suffixes.size()]))).string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  LoadLimits limits;
  limits.max_voxel_bytes = 16 << 20;
  limits.confine_to = dir.string();
  try {
    load_volume(path, limits);
  } catch (const VolumeError&) {
  }
  return 0;
}
