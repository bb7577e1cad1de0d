#include "common/volume/dicom.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <span>
#include <type_traits>

#include "common/system/isolated_call.h"
#include "common/system/path_confine.h"
#include "common/volume/dicom_file.h"
#include "common/volume/dicom_slice.h"
#include "common/volume/text_header.h"
#include "common/volume/volume_checks.h"

namespace vrc {

namespace fs = std::filesystem;

namespace {

bool named_dicomdir(const fs::path& p) { return lower(p.filename().string()) == "dicomdir"; }

bool dicom_extension(const fs::path& p) {
  const std::string ext = lower(p.extension().string());
  return ext == ".dcm" || ext == ".dicom" || ext == ".ima";
}

bool has_dicm(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[4] = {};
  return in.seekg(128) && in.read(magic, 4) && std::memcmp(magic, "DICM", 4) == 0;
}

// Every file of a series lies below the data root, a link's target too; the
// path returned is the one read.
std::string confined(const std::string& input, const fs::path& file, const LoadLimits& limits) {
  if (limits.confine_to.empty()) return file.string();
  const auto real = confined_path(limits.confine_to, file.string());
  if (!real)
    fail(input, fmt::format("its file {} is outside the data root {}", quote(file.string()), limits.confine_to));
  return real->string();
}

// Said before each file GDCM parses: the file to name if it brings the reader down.
using Reading = std::function<void(const std::string& file)>;

// The images of one folder (not of its subfolders), in name order. Only
// files that say they are DICOM ("DICM" at byte 128, or a DICOM extension)
// are parsed: the rest of a folder (notes, other formats) is no business of
// GDCM's parser.

std::vector<DicomSlice> folder_slices(const std::string& input, const fs::path& dir, const LoadLimits& limits,
                                      const Reading& reading) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    if (!named_dicomdir(it->path())) files.push_back(it->path());
  if (ec) fail(input, fmt::format("cannot list the folder {}: {}", dir.string(), ec.message()));
  std::sort(files.begin(), files.end());
  std::vector<DicomSlice> slices;
  for (const fs::path& f : files) {
    const std::string real = confined(input, f, limits);
    if (!fs::is_regular_file(real, ec) || !(has_dicm(real) || dicom_extension(f))) continue;
    reading(real);
    if (auto s = read_dicom_header(real)) slices.push_back(std::move(*s));
  }
  if (slices.empty())
    fail(input, "holds no DICOM images (subfolders are not searched: give the folder of one series, or a DICOMDIR)");
  return slices;
}

std::vector<DicomSlice> dicomdir_slices(const std::string& input, const LoadLimits& limits, const Reading& reading) {
  const fs::path base = fs::path(input).parent_path();
  std::vector<DicomSlice> slices;
  reading(input);
  for (const std::string& id : dicomdir_images(input)) {
    const std::string real = confined(input, base / id, limits);
    std::error_code ec;
    if (!fs::is_regular_file(real, ec)) fail(input, fmt::format("lists the image {}, which is missing", quote(id)));
    reading(real);
    auto s = read_dicom_header(real);
    if (!s) fail(real, "is listed by the DICOMDIR as an image but is no DICOM image");
    slices.push_back(std::move(*s));
  }
  if (slices.empty()) fail(input, "lists no images");
  return slices;
}

// The slices of the series the input names, before stacking.
std::vector<DicomSlice> series_slices(const std::string& input, const LoadLimits& limits, const Reading& reading) {
  std::error_code ec;
  if (!fs::exists(input, ec)) fail(input, "cannot open: no such file or folder");
  if (fs::is_directory(input, ec))
    return pick_series(input, folder_slices(input, input, limits, reading), limits.series);
  if (named_dicomdir(input)) return pick_series(input, dicomdir_slices(input, limits, reading), limits.series);
  const std::string real = confined(input, input, limits);
  reading(real);
  const auto one = read_dicom_header(real);
  // DICOM without an image: a DICOMDIR under another name, or nothing vrc reads.
  if (!one) return pick_series(input, dicomdir_slices(input, limits, reading), limits.series);
  if (!limits.series.empty() && limits.series != one->series_uid)
    fail(input, fmt::format("belongs to the series {}, not to {}", quote(one->series_uid), quote(limits.series)));
  const fs::path dir = fs::path(input).parent_path();
  return pick_series(input, folder_slices(input, dir.empty() ? fs::path(".") : dir, limits, reading), one->series_uid);
}

// One slice's stored values as physical values in float32: the series'
// slices do not share one rescale.
void rescale_into(const DicomSlice& s, ScalarType stored, const std::vector<std::byte>& pixels, float* out) {
  with_scalar_type(stored, [&](auto zero) {
    using T = decltype(zero);
    const std::size_t n = pixels.size() / sizeof(T);
    for (std::size_t i = 0; i < n; ++i) {
      T x;
      std::memcpy(&x, pixels.data() + i * sizeof(T), sizeof(T));
      out[i] = static_cast<float>(static_cast<double>(x) * s.slope + s.intercept);
    }
  });
}

Volume read_series(const std::string& path, const LoadLimits& limits, const Reading& reading) {
  DicomStack stack = stack_series(series_slices(path, limits, reading));
  Volume v = std::move(stack.geometry);
  check_geometry(path, v, limits.max_voxel_bytes);
  allocate_voxels(path, v);
  const std::size_t per_slice = static_cast<std::size_t>(v.dims[0] * v.dims[1]);
  for (std::size_t k = 0; k < stack.slices.size(); ++k) {
    reading(stack.slices[k].file);
    const std::vector<std::byte> pixels = read_dicom_pixels(stack.slices[k]);
    std::byte* out = v.voxels.data() + k * per_slice * scalar_size(v.type);
    if (stack.uniform_rescale) std::memcpy(out, pixels.data(), pixels.size());
    else rescale_into(stack.slices[k], stack.stored, pixels, reinterpret_cast<float*>(out));
  }
  finish_voxels(path, v, std::endian::native == std::endian::big);  // read_dicom_pixels gives host order
  v.modality = stack.slices.front().modality;
  return v;
}

// A Volume but its modality and voxels, as the child sends it.
struct Shape {
  std::array<std::int64_t, 3> dims;
  glm::dvec3 spacing, origin;
  glm::dmat3 directions;
  ScalarType type;
  double value_scale, value_offset;

  static Shape of(const Volume& v) {
    return {v.dims, v.spacing, v.origin, v.directions, v.type, v.value_scale, v.value_offset};
  }
  void onto(Volume& v) const {
    v.dims = dims;
    v.spacing = spacing;
    v.origin = origin;
    v.directions = directions;
    v.type = type;
    v.value_scale = value_scale;
    v.value_offset = value_offset;
  }
};
static_assert(std::is_trivially_copyable_v<Shape>);

}  // namespace

bool is_dicom_input(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  return named_dicomdir(path) || dicom_extension(path) || (fs::is_regular_file(path, ec) && has_dicm(path));
}

Volume load_dicom(const std::string& path, const LoadLimits& limits) {
  // The child reads and stacks the series and sends the volume: its
  // geometry, then its voxels in pieces.
  const auto read_in_child = [&](ChildWriter& out) {
    const Volume v = read_series(path, limits, [&](const std::string& file) { out.note(file); });
    const Shape shape = Shape::of(v);
    out.data(std::as_bytes(std::span(&shape, 1)));
    out.data(std::as_bytes(std::span(v.modality)));
    constexpr std::size_t kPiece = std::size_t{16} << 20;
    for (std::size_t at = 0; at < v.voxels.size(); at += kPiece)
      out.data(std::span(v.voxels).subspan(at, std::min(kPiece, v.voxels.size() - at)));
  };
  Volume v;
  int pieces = 0;
  std::size_t filled = 0;
  const auto receive = [&](std::span<const std::byte> piece) {
    if (pieces == 0) {
      if (piece.size() != sizeof(Shape)) fail(path, "the DICOM reader sent a broken volume");
      Shape shape;
      std::memcpy(&shape, piece.data(), sizeof shape);
      shape.onto(v);
      check_geometry(path, v, limits.max_voxel_bytes);
      allocate_voxels(path, v);
    } else if (pieces == 1) {
      v.modality.assign(reinterpret_cast<const char*>(piece.data()), piece.size());
    } else {
      if (piece.size() > v.voxels.size() - filled) fail(path, "the DICOM reader sent more voxels than the volume has");
      std::memcpy(v.voxels.data() + filled, piece.data(), piece.size());
      filled += piece.size();
    }
    ++pieces;
  };
  const ChildOutcome r = isolated_call(read_in_child, receive);
  if (!r.error.empty()) throw VolumeError(r.error);
  if (!r.death.empty())
    fail(path, fmt::format("GDCM gave up reading {} ({}): a damaged DICOM file",
                           r.last_note.empty() ? std::string("it") : r.last_note, r.death));
  if (pieces < 2 || filled != v.voxels.size()) fail(path, "the DICOM reader ended without the whole volume");
  return v;
}

}  // namespace vrc
