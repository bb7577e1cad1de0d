// NIfTI-1 and NIfTI-2 single files (.nii, and .nii.gz whose header is
// inside the gzip stream). Layouts: nifti.nimh.nih.gov, nifti1.h, nifti2.h.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>

#include "common/volume/patient_space.h"
#include "common/volume/volume_checks.h"
#include "common/volume/volume_file.h"
#include "common/volume/volume_io.h"

namespace vrc {

namespace {

// Where each field lies. NIfTI-2 (nifti2.h) keeps NIfTI-1's fields in
// another order, its integers 64-bit and its reals double.
struct Layout {
  std::size_t size;  // sizeof_hdr
  bool wide;
  std::size_t magic, dim, datatype, bitpix, pixdim, vox_offset, scl_slope, scl_inter;
  std::size_t qform_code, sform_code, quatern, qoffset, srow;
  std::string_view single_magic, pair_magic;
  const char* name;
};
constexpr Layout kNifti1{348,
                         false,
                         344,
                         40,
                         70,
                         72,
                         76,
                         108,
                         112,
                         116,
                         252,
                         254,
                         256,
                         268,
                         280,
                         std::string_view("n+1\0", 4),
                         std::string_view("ni1\0", 4),
                         "NIfTI-1"};
constexpr Layout kNifti2{540,
                         true,
                         4,
                         16,
                         12,
                         14,
                         104,
                         168,
                         176,
                         184,
                         344,
                         348,
                         352,
                         376,
                         400,
                         std::string_view("n+2\0\r\n\032\n", 8),
                         std::string_view("ni2\0\r\n\032\n", 8),
                         "NIfTI-2"};
constexpr std::size_t kMaxHeader = 540;

using RawHeader = std::array<std::byte, kMaxHeader>;

struct Header {
  Volume geometry;  // everything but the voxels
  std::uint64_t vox_offset = 0;
  std::size_t header_size = 0;
  bool big_endian = false;
};

// Reads fields in the file's byte order, which sizeof_hdr reveals, at the
// width of its version.
class FieldReader {
 public:
  FieldReader(const RawHeader& h, const Layout& l, bool swap) : h_(h), l_(l), swap_(swap) {}
  template <class T>
  T get(std::size_t offset) const {
    std::array<std::byte, sizeof(T)> b;
    std::memcpy(b.data(), h_.data() + offset, sizeof(T));
    if (swap_) std::reverse(b.begin(), b.end());
    return std::bit_cast<T>(b);
  }
  // Element i of a real (float or double) array at `offset`.
  double real(std::size_t offset, int i = 0) const {
    const auto at = static_cast<std::size_t>(i);
    return l_.wide ? get<double>(offset + 8 * at) : get<float>(offset + 4 * at);
  }
  std::int64_t dim(int i) const {
    const auto at = static_cast<std::size_t>(i);
    return l_.wide ? get<std::int64_t>(l_.dim + 8 * at) : get<std::int16_t>(l_.dim + 2 * at);
  }
  std::int32_t code(std::size_t offset) const {
    return l_.wide ? get<std::int32_t>(offset) : get<std::int16_t>(offset);
  }
  const Layout& layout() const { return l_; }

 private:
  const RawHeader& h_;
  const Layout& l_;
  bool swap_;
};

bool scalar_type_of(std::int16_t datatype, ScalarType& t) {
  switch (datatype) {
    case 2:
      t = ScalarType::UInt8;
      return true;
    case 4:
      t = ScalarType::Int16;
      return true;
    case 8:
      t = ScalarType::Int32;
      return true;
    case 16:
      t = ScalarType::Float32;
      return true;
    case 64:
      t = ScalarType::Float64;
      return true;
    case 256:
      t = ScalarType::Int8;
      return true;
    case 512:
      t = ScalarType::UInt16;
      return true;
    case 768:
      t = ScalarType::UInt32;
      return true;
    default:
      return false;
  }
}

// Trailing sizes of 1 (a 4-D file holding one volume) still make a 3-D volume.
void check_dims(const std::string& path, const FieldReader& r) {
  const auto ndim = r.dim(0);
  if (ndim < 1 || ndim > 7) fail(path, fmt::format("malformed header: dim[0] is {}, must be 1..7", ndim));
  auto used = static_cast<int>(ndim);
  while (used > 3 && r.dim(used) == 1) --used;
  check_dimension(path, used);
}

// Where the voxels lie, as nibabel reads it: the sform if its code is set,
// else the qform if its code is, else no orientation at all (ANALYZE's
// "method 1", taken as LPS axes from the origin). Both forms map to RAS;
// vrc works in LPS (patient_space.h).
void read_geometry(const FieldReader& r, Volume& v) {
  const Layout& l = r.layout();
  if (r.code(l.sform_code) > 0) {
    for (int row = 0; row < 3; ++row) {
      const std::size_t at = l.srow + (l.wide ? 32 : 16) * static_cast<std::size_t>(row);
      const double sign = row < 2 ? -1.0 : 1.0;
      for (int a = 0; a < 3; ++a) v.directions[a][row] = sign * r.real(at, a);
      v.origin[row] = sign * r.real(at, 3);
    }
    for (int a = 0; a < 3; ++a) v.spacing[a] = glm::length(v.directions[a]);  // exact along an axis
    return;
  }
  if (r.code(l.qform_code) <= 0) return;
  const double b = r.real(l.quatern, 0), c = r.real(l.quatern, 1), d = r.real(l.quatern, 2);
  const double a = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
  // nifti1.h's rotation of the quaternion (a, b, c, d); qfac (pixdim[0]) -1 reverses the third axis.
  const double qfac = r.real(l.pixdim, 0) < 0 ? -1.0 : 1.0;
  const glm::dmat3 rotation{
      {a * a + b * b - c * c - d * d, 2 * b * c + 2 * a * d, 2 * b * d - 2 * a * c},
      {2 * b * c - 2 * a * d, a * a + c * c - b * b - d * d, 2 * c * d + 2 * a * b},
      {qfac * (2 * b * d + 2 * a * c), qfac * (2 * c * d - 2 * a * b), qfac * (a * a + d * d - c * c - b * b)}};
  for (int a2 = 0; a2 < 3; ++a2) v.directions[a2] = ras_to_lps(rotation[a2]);
  v.origin = ras_to_lps({r.real(l.qoffset, 0), r.real(l.qoffset, 1), r.real(l.qoffset, 2)});
}

// The version and byte order, from sizeof_hdr: 348 or 540, either way round.
const Layout* layout_of(const std::byte* first4, bool& swap) {
  std::int32_t n;
  std::memcpy(&n, first4, sizeof n);
  for (const Layout* l : {&kNifti1, &kNifti2}) {
    const auto size = static_cast<std::int32_t>(l->size);
    if (n == size || static_cast<std::int32_t>(__builtin_bswap32(static_cast<std::uint32_t>(n))) == size) {
      swap = n != size;
      return l;
    }
  }
  return nullptr;
}

Header parse_header(const std::string& path, const RawHeader& raw, const Layout& l, bool swap,
                    std::uint64_t max_voxel_bytes) {
  const FieldReader r(raw, l, swap);
  const std::string_view magic(reinterpret_cast<const char*>(raw.data() + l.magic), l.single_magic.size());
  if (magic == l.pair_magic) fail(path, "NIfTI header/image pairs (.hdr/.img) not supported");
  if (magic != l.single_magic)
    fail(path, fmt::format("bad magic {}, expected {} for a {} file (sizeof_hdr {})", quote(magic),
                           quote(l.single_magic.substr(0, 3)), l.name, l.size));

  Header h;
  h.header_size = l.size;
  h.big_endian = swap != (std::endian::native == std::endian::big);
  check_dims(path, r);
  Volume& v = h.geometry;
  for (int a = 0; a < 3; ++a) {
    v.dims[a] = r.dim(1 + a);
    v.spacing[a] = r.real(l.pixdim, 1 + a);  // pixdim[0] is qfac, not a spacing
  }
  const auto datatype = r.get<std::int16_t>(l.datatype);
  if (!scalar_type_of(datatype, v.type)) fail(path, fmt::format("unsupported type: NIfTI datatype {}", datatype));
  if (const auto bitpix = r.get<std::int16_t>(l.bitpix); bitpix != static_cast<std::int16_t>(8 * scalar_size(v.type))) {
    fail(path, fmt::format("bitpix {} does not match datatype {} ({})", bitpix, datatype, scalar_name(v.type)));
  }
  const double vox_offset = l.wide ? static_cast<double>(r.get<std::int64_t>(l.vox_offset)) : r.real(l.vox_offset);
  const double min_offset = static_cast<double>(l.size + 4);  // header plus the 4-byte extension flag
  if (!(vox_offset >= min_offset && vox_offset < 0x1p32 && std::floor(vox_offset) == vox_offset)) {
    fail(path, fmt::format("bad vox_offset {} (must be a whole number >= {})", vox_offset, min_offset));
  }
  h.vox_offset = static_cast<std::uint64_t>(vox_offset);
  const double slope = r.real(l.scl_slope), inter = r.real(l.scl_inter);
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

[[noreturn]] void bad_size(const std::string& path) {
  fail(path, "bad magic: sizeof_hdr is neither 348 (NIfTI-1) nor 540 (NIfTI-2) in either byte order");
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
  RawHeader raw{};
  bool swap = false;
  if (is_gzip(f)) {
    InflateStream z(path, f.stream, f.size);
    z.read(raw.data(), 4);
    const Layout* l = layout_of(raw.data(), swap);
    if (!l) bad_size(path);
    z.read(raw.data() + 4, l->size - 4);
    Header h = parse_header(path, raw, *l, swap, limits.max_voxel_bytes);
    inflate_voxels(path, z, h.vox_offset - h.header_size, h.big_endian, h.geometry);
    return std::move(h.geometry);
  }
  if (f.size < 4) fail(path, fmt::format("truncated header: file has {} bytes", f.size));
  f.stream.read(reinterpret_cast<char*>(raw.data()), 4);
  const Layout* l = layout_of(raw.data(), swap);
  if (!l) bad_size(path);
  if (f.size < l->size)
    fail(path, fmt::format("truncated header: file has {} bytes, {} needs {}", f.size, l->name, l->size));
  f.stream.read(reinterpret_cast<char*>(raw.data()) + 4, static_cast<std::streamsize>(l->size - 4));
  if (f.stream.gcount() != static_cast<std::streamsize>(l->size - 4)) fail(path, "read error in header");
  Header h = parse_header(path, raw, *l, swap, limits.max_voxel_bytes);
  read_voxels({.path = path, .offset = h.vox_offset, .big_endian = h.big_endian}, h.geometry);
  return std::move(h.geometry);
}

}  // namespace vrc
