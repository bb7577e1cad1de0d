// Headerless raw volumes, their geometry given on the command line.
#include "common/volume/volume_checks.h"
#include "common/volume/volume_file.h"
#include "common/volume/volume_io.h"

namespace vrc {

Volume load_raw(const std::string& path, const RawSpec& spec) {
  Volume v;
  v.dims = spec.dims;
  v.type = spec.type;
  v.spacing = spec.spacing;
  v.origin = spec.origin;
  check_geometry(path, v);
  read_voxels({.path = path, .offset = spec.header_bytes, .big_endian = spec.big_endian}, v);
  return v;
}

}  // namespace vrc
