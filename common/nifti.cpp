// NIfTI-1 single files (.nii, and .nii.gz whose header is inside the gzip
// stream). Layout: nifti.nimh.nih.gov/nifti-1, nifti1.h.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "patient_space.h"
#include "volume_checks.h"
#include "volume_file.h"
#include "volume_io.h"

namespace vrc {

namespace {
constexpr std::size_t kHeaderSize = 348;
constexpr double kMinVoxOffset = 352;  // header plus the 4-byte extension flag

using RawHeader = std::array<std::byte, kHeaderSize>;

struct Header {
  Volume geometry;  // everything but the voxels
  std::uint64_t vox_offset = 0;
  bool big_endian = false;
};

// Reads fields in the file's byte order, which sizeof_hdr reveals.
class FieldReader {
 public:
  FieldReader(const RawHeader& h, bool swap) : h_(h), swap_(swap) {}
  template <class T>
  T get(std::size_t offset) const {
    std::array<std::byte, sizeof(T)> b;
    std::memcpy(b.data(), h_.data() + offset, sizeof(T));
    if (swap_) std::reverse(b.begin(), b.end());
    return std::bit_cast<T>(b);
  }

 private:
  const RawHeader& h_;
  bool swap_;
};

bool scalar_type_of(std::int16_t datatype, ScalarType& t) {
  switch (datatype) {
    case 2: t = ScalarType::UInt8; return true;
    case 4: t = ScalarType::Int16; return true;
    case 8: t = ScalarType::Int32; return true;
    case 16: t = ScalarType::Float32; return true;
    case 64: t = ScalarType::Float64; return true;
    case 256: t = ScalarType::Int8; return true;
    case 512: t = ScalarType::UInt16; return true;
    case 768: t = ScalarType::UInt32; return true;
    default: return false;
  }
}

// Trailing sizes of 1 (a 4-D file holding one volume) still make a 3-D volume.
void check_dims(const std::string& path, const FieldReader& r) {
  const auto ndim = r.get<std::int16_t>(40);
  if (ndim < 1 || ndim > 7) fail(path, fmt::format("malformed header: dim[0] is {}, must be 1..7", ndim));
  std::int64_t used = ndim;
  while (used > 3 && r.get<std::int16_t>(40 + 2 * used) == 1) --used;
  check_dimension(path, used);
}

// Where the voxels lie, as nibabel reads it: the sform if its code is set,
// else the qform if its code is, else no orientation at all (ANALYZE's
// "method 1", taken as LPS axes from the origin). Both forms map to RAS;
// vrc works in LPS (patient_space.h).
void read_geometry(const FieldReader& r, Volume& v) {
  if (r.get<std::int16_t>(254) > 0) {
    for (int row = 0; row < 3; ++row) {
      const std::size_t at = 280 + 16 * static_cast<std::size_t>(row);
      const double sign = row < 2 ? -1.0 : 1.0;
      for (int a = 0; a < 3; ++a) v.directions[a][row] = sign * r.get<float>(at + 4 * static_cast<std::size_t>(a));
      v.origin[row] = sign * r.get<float>(at + 12);
    }
    for (int a = 0; a < 3; ++a) v.spacing[a] = glm::length(v.directions[a]);  // exact along an axis
    return;
  }
  if (r.get<std::int16_t>(252) <= 0) return;
  const double b = r.get<float>(256), c = r.get<float>(260), d = r.get<float>(264);
  const double a = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
  // nifti1.h's rotation of the quaternion (a, b, c, d); qfac (pixdim[0]) -1 reverses the third axis.
  const double qfac = r.get<float>(76) < 0 ? -1.0 : 1.0;
  const glm::dmat3 rotation{{a * a + b * b - c * c - d * d, 2 * b * c + 2 * a * d, 2 * b * d - 2 * a * c},
                            {2 * b * c - 2 * a * d, a * a + c * c - b * b - d * d, 2 * c * d + 2 * a * b},
                            {qfac * (2 * b * d + 2 * a * c), qfac * (2 * c * d - 2 * a * b),
                             qfac * (a * a + d * d - c * c - b * b)}};
  for (int a2 = 0; a2 < 3; ++a2) v.directions[a2] = ras_to_lps(rotation[a2]);
  v.origin = ras_to_lps({r.get<float>(268), r.get<float>(272), r.get<float>(276)});
}

Header parse_header(const std::string& path, const RawHeader& raw, std::uint64_t max_voxel_bytes) {
  std::int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, raw.data(), sizeof sizeof_hdr);
  const bool swap = sizeof_hdr != static_cast<std::int32_t>(kHeaderSize);
  const FieldReader r(raw, swap);
  if (r.get<std::int32_t>(0) != static_cast<std::int32_t>(kHeaderSize)) {
    fail(path, "bad magic: sizeof_hdr is not 348 in either byte order, not a NIfTI-1 file");
  }
  const std::string_view magic(reinterpret_cast<const char*>(raw.data() + 344), 4);
  if (magic == std::string_view("ni1\0", 4)) fail(path, "NIfTI header/image pairs (.hdr/.img) not supported");
  if (magic != std::string_view("n+1\0", 4)) fail(path, fmt::format("bad magic {}, expected 'n+1'", quote(magic)));

  Header h;
  h.big_endian = swap != (std::endian::native == std::endian::big);
  check_dims(path, r);
  Volume& v = h.geometry;
  for (int a = 0; a < 3; ++a) {
    v.dims[a] = r.get<std::int16_t>(42 + 2 * a);
    v.spacing[a] = r.get<float>(80 + 4 * a);  // pixdim[0] is qfac, not a spacing
  }
  const auto datatype = r.get<std::int16_t>(70);
  if (!scalar_type_of(datatype, v.type)) fail(path, fmt::format("unsupported type: NIfTI datatype {}", datatype));
  if (const auto bitpix = r.get<std::int16_t>(72); bitpix != static_cast<std::int16_t>(8 * scalar_size(v.type))) {
    fail(path, fmt::format("bitpix {} does not match datatype {} ({})", bitpix, datatype, scalar_name(v.type)));
  }
  const double vox_offset = r.get<float>(108);
  if (!(vox_offset >= kMinVoxOffset && vox_offset < 0x1p32 && std::floor(vox_offset) == vox_offset)) {
    fail(path, fmt::format("bad vox_offset {} (must be a whole number >= 352)", vox_offset));
  }
  h.vox_offset = static_cast<std::uint64_t>(vox_offset);
  const double slope = r.get<float>(112), inter = r.get<float>(116);
  if (!std::isfinite(slope) || !std::isfinite(inter)) {
    fail(path, fmt::format("scl_slope {} and scl_inter {} must be finite", slope, inter));
  }
  // Per the spec a zero slope means the stored values are the physical ones.
  if (slope != 0.0) {
    v.value_scale = slope;
    v.value_offset = inter;
  }
  read_geometry(r, v);
  check_geometry(path, v, max_voxel_bytes);
  return h;
}

bool is_gzip(InputFile& f) {
  std::array<unsigned char, 2> magic{};
  f.stream.read(reinterpret_cast<char*>(magic.data()), magic.size());
  const bool gzip = f.stream.gcount() == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
  f.stream.clear();
  f.stream.seekg(0);
  return gzip;
}
}  // namespace

Volume load_nifti(const std::string& path, const LoadLimits& limits) {
  InputFile f = open_input(path);
  RawHeader raw;
  if (is_gzip(f)) {
    InflateStream z(path, f.stream, f.size);
    z.read(raw.data(), raw.size());
    Header h = parse_header(path, raw, limits.max_voxel_bytes);
    inflate_voxels(path, z, h.vox_offset - kHeaderSize, h.big_endian, h.geometry);
    return std::move(h.geometry);
  }
  if (f.size < kHeaderSize) fail(path, fmt::format("truncated header: file has {} bytes, NIfTI-1 needs 348", f.size));
  f.stream.read(reinterpret_cast<char*>(raw.data()), raw.size());
  if (f.stream.gcount() != static_cast<std::streamsize>(raw.size())) fail(path, "read error in header");
  Header h = parse_header(path, raw, limits.max_voxel_bytes);
  read_voxels({.path = path, .offset = h.vox_offset, .big_endian = h.big_endian}, h.geometry);
  return std::move(h.geometry);
}

}  // namespace vrc
