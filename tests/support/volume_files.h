// Writes small volume files in every format the loaders read, so tests can
// check what comes back and corrupt headers one field at a time.
#pragma once

#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/volume/volume.h"

namespace vrc::test {

// A fresh directory under the system temp dir, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> serial{0};
    dir_ = std::filesystem::temp_directory_path() / fmt::format("vrc-volume-io-{}-{}", ::getpid(), serial++);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() { std::filesystem::remove_all(dir_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(std::string_view name) const { return (dir_ / name).string(); }
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

// What a test writes and what the loader must give back.
struct Sample {
  std::array<std::int64_t, 3> dims{5, 4, 3};
  ScalarType type = ScalarType::Int16;
  glm::dvec3 spacing{0.5, 0.75, 2.0};
  glm::dvec3 origin{-10.0, 20.5, 3.25};
  std::vector<double> values;  // stored values, x fastest
};

// Values that differ per voxel and reach the sign bit and the high bytes of
// wide types, so a wrong axis order or byte swap shows.
inline Sample make_sample(ScalarType type) {
  struct Range {
    double step, low, fraction;
  };
  static const Range ranges[] = {
      // in ScalarType order
      {1, -50, 0},      {1, 0, 0},   {300, -15000, 0},    {300, 0, 0},
      {3e5, -1.5e7, 0}, {4e7, 0, 0}, {300, -15000, 0.25}, {300, -15000, 0.25},
  };
  const Range r = ranges[static_cast<int>(type)];
  Sample s;
  s.type = type;
  const auto count = s.dims[0] * s.dims[1] * s.dims[2];
  for (std::int64_t i = 0; i < count; ++i) {
    s.values.push_back(static_cast<double>(i * 37 % 101) * r.step + r.low + r.fraction);
  }
  return s;
}

template <class T>
void append(std::vector<std::byte>& out, T value, bool big_endian) {
  auto bytes = std::bit_cast<std::array<std::byte, sizeof(T)>>(value);
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(bytes.begin(), bytes.end());
  out.insert(out.end(), bytes.begin(), bytes.end());
}

inline std::vector<std::byte> voxel_bytes(const Sample& s, bool big_endian) {
  std::vector<std::byte> out;
  for (const double v : s.values) {
    switch (s.type) {
      case ScalarType::Int8:
        append(out, static_cast<std::int8_t>(v), big_endian);
        break;
      case ScalarType::UInt8:
        append(out, static_cast<std::uint8_t>(v), big_endian);
        break;
      case ScalarType::Int16:
        append(out, static_cast<std::int16_t>(v), big_endian);
        break;
      case ScalarType::UInt16:
        append(out, static_cast<std::uint16_t>(v), big_endian);
        break;
      case ScalarType::Int32:
        append(out, static_cast<std::int32_t>(v), big_endian);
        break;
      case ScalarType::UInt32:
        append(out, static_cast<std::uint32_t>(v), big_endian);
        break;
      case ScalarType::Float32:
        append(out, static_cast<float>(v), big_endian);
        break;
      case ScalarType::Float64:
        append(out, v, big_endian);
        break;
    }
  }
  return out;
}

// gzip when `gzip`, else a zlib stream (MetaImage).
inline std::vector<std::byte> compress(std::span<const std::byte> data, bool gzip) {
  z_stream zs{};
  if (deflateInit2(&zs, Z_BEST_SPEED, Z_DEFLATED, gzip ? 15 + 16 : 15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw std::runtime_error("deflateInit2 failed");
  }
  std::vector<std::byte> out(deflateBound(&zs, data.size()) + 32);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw std::runtime_error("deflate failed");
  return out;
}

inline void write_file(const std::string& path, std::string_view text, std::span<const std::byte> data = {}) {
  std::ofstream f(path, std::ios::binary);
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  if (!f) throw std::runtime_error("cannot write " + path);
}

inline std::string nrrd_type_name(ScalarType t) {
  switch (t) {
    case ScalarType::Int8:
      return "signed char";
    case ScalarType::UInt8:
      return "uchar";
    case ScalarType::Int16:
      return "short";
    case ScalarType::UInt16:
      return "unsigned short";
    case ScalarType::Int32:
      return "int";
    case ScalarType::UInt32:
      return "uint";
    case ScalarType::Float32:
      return "float";
    case ScalarType::Float64:
      return "double";
  }
  return "?";
}

struct Layout {
  bool compressed = false;
  bool big_endian = false;
  bool detached = false;  // NRRD/MetaImage: voxels in a file of their own
};

inline std::string nrrd_header(const Sample& s, const Layout& l, std::string_view data_file = {}) {
  std::string h = fmt::format(
      "NRRD0004\n# written by the vrc tests\ntype: {}\ndimension: 3\nsizes: {} {} {}\n"
      "space dimension: 3\nspace directions: ({},0,0) (0,{},0) (0,0,{})\nspace origin: ({},{},{})\n"
      "encoding: {}\nendian: {}\nkinds: domain domain domain\nvrc_note:=written by a test\n",
      nrrd_type_name(s.type), s.dims[0], s.dims[1], s.dims[2], s.spacing[0], s.spacing[1], s.spacing[2], s.origin[0],
      s.origin[1], s.origin[2], l.compressed ? "gzip" : "raw", l.big_endian ? "big" : "little");
  if (!data_file.empty()) h += fmt::format("data file: {}\n", data_file);
  return h;
}

// The encoded payload of s as the layout stores it.
inline std::vector<std::byte> payload(const Sample& s, const Layout& l, bool gzip) {
  const auto raw = voxel_bytes(s, l.big_endian);
  return l.compressed ? compress(raw, gzip) : raw;
}

// Returns the header's path; a detached header gets its data next to it.
inline std::string write_nrrd(const TempDir& dir, const std::string& name, const Sample& s, const Layout& l) {
  const auto data = payload(s, l, true);
  if (!l.detached) {
    const auto path = dir.file(name + ".nrrd");
    write_file(path, nrrd_header(s, l) + "\n", data);
    return path;
  }
  const auto data_name = name + (l.compressed ? ".raw.gz" : ".raw");
  write_file(dir.file(data_name), {}, data);
  const auto path = dir.file(name + ".nhdr");
  write_file(path, nrrd_header(s, l, data_name));
  return path;
}

inline std::string metaimage_header(const Sample& s, const Layout& l, std::string_view data_file,
                                    std::size_t compressed_size = 0) {
  static const char* const names[] = {"MET_CHAR", "MET_UCHAR", "MET_SHORT", "MET_USHORT",
                                      "MET_INT",  "MET_UINT",  "MET_FLOAT", "MET_DOUBLE"};
  std::string h = fmt::format(
      "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = {}\nCompressedData = {}\n",
      l.big_endian ? "True" : "False", l.compressed ? "True" : "False");
  if (compressed_size > 0) h += fmt::format("CompressedDataSize = {}\n", compressed_size);
  h += fmt::format(
      "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = {} {} {}\nElementSpacing = {} {} {}\nDimSize = {} {} {}\n"
      "ElementNumberOfChannels = 1\nElementType = {}\nElementDataFile = {}\n",
      s.origin[0], s.origin[1], s.origin[2], s.spacing[0], s.spacing[1], s.spacing[2], s.dims[0], s.dims[1], s.dims[2],
      names[static_cast<int>(s.type)], data_file);
  return h;
}

// .mha with LOCAL data, or .mhd plus a data file when detached.
inline std::string write_metaimage(const TempDir& dir, const std::string& name, const Sample& s, const Layout& l) {
  const auto data = payload(s, l, false);
  const std::size_t compressed_size = l.compressed ? data.size() : 0;
  if (!l.detached) {
    const auto path = dir.file(name + ".mha");
    write_file(path, metaimage_header(s, l, "LOCAL", compressed_size), data);
    return path;
  }
  const auto data_name = name + (l.compressed ? ".zraw" : ".raw");
  write_file(dir.file(data_name), {}, data);
  const auto path = dir.file(name + ".mhd");
  write_file(path, metaimage_header(s, l, data_name, compressed_size));
  return path;
}

template <class T>
void poke(std::vector<std::byte>& bytes, std::size_t offset, T value, bool big_endian) {
  std::vector<std::byte> v;
  append(v, value, big_endian);
  std::copy(v.begin(), v.end(), bytes.begin() + static_cast<std::ptrdiff_t>(offset));
}

inline std::int16_t nifti_datatype(ScalarType t) {
  static const std::int16_t codes[] = {256, 2, 4, 512, 8, 768, 16, 64};
  return codes[static_cast<int>(t)];
}

struct NiftiScaling {
  float slope = 0.0f;
  float inter = 0.0f;
};

// 348-byte header, the 4-byte extension flag, then voxels from offset 352.
inline std::vector<std::byte> nifti_header(const Sample& s, bool big_endian, NiftiScaling scaling = {}) {
  std::vector<std::byte> h(352);
  poke<std::int32_t>(h, 0, 348, big_endian);
  const std::int16_t dim[8] = {3,
                               static_cast<std::int16_t>(s.dims[0]),
                               static_cast<std::int16_t>(s.dims[1]),
                               static_cast<std::int16_t>(s.dims[2]),
                               1,
                               1,
                               1,
                               1};
  for (int i = 0; i < 8; ++i) poke(h, 40 + 2 * i, dim[i], big_endian);
  poke(h, 70, nifti_datatype(s.type), big_endian);
  poke(h, 72, static_cast<std::int16_t>(8 * scalar_size(s.type)), big_endian);
  poke(h, 76, 1.0f, big_endian);  // qfac
  for (int a = 0; a < 3; ++a) poke(h, 80 + 4 * a, static_cast<float>(s.spacing[a]), big_endian);
  poke(h, 108, 352.0f, big_endian);
  poke(h, 112, scaling.slope, big_endian);
  poke(h, 116, scaling.inter, big_endian);
  // The sample's LPS axes in NIfTI's RAS: a half turn about z (quaternion d = 1), the origin's x and y negated.
  poke<std::int16_t>(h, 252, 1, big_endian);  // qform_code: scanner
  poke(h, 264, 1.0f, big_endian);             // quatern_d
  const float ras[3] = {static_cast<float>(-s.origin[0]), static_cast<float>(-s.origin[1]),
                        static_cast<float>(s.origin[2])};
  for (int a = 0; a < 3; ++a) poke(h, 268 + 4 * a, ras[a], big_endian);
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return h;
}

template <class T>
T peek(const std::vector<std::byte>& bytes, std::size_t offset, bool big_endian) {
  std::array<std::byte, sizeof(T)> b;
  std::memcpy(b.data(), bytes.data() + offset, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b.begin(), b.end());
  return std::bit_cast<T>(b);
}

// The same header as NIfTI-2 (nifti2.h): 540 bytes and the extension flag,
// each field at its NIfTI-2 place and width, voxels from offset 544.
inline std::vector<std::byte> nifti2_from(const std::vector<std::byte>& h1, bool big_endian) {
  std::vector<std::byte> h(544);
  const auto copy_real = [&](std::size_t from, std::size_t to, int count) {
    for (int i = 0; i < count; ++i)
      poke(h, to + 8 * static_cast<std::size_t>(i),
           static_cast<double>(peek<float>(h1, from + 4 * static_cast<std::size_t>(i), big_endian)), big_endian);
  };
  poke<std::int32_t>(h, 0, 540, big_endian);
  std::memcpy(h.data() + 4, "n+2\0\r\n\032\n", 8);
  poke(h, 12, peek<std::int16_t>(h1, 70, big_endian), big_endian);  // datatype
  poke(h, 14, peek<std::int16_t>(h1, 72, big_endian), big_endian);  // bitpix
  for (int i = 0; i < 8; ++i)
    poke(h, 16 + 8 * static_cast<std::size_t>(i),
         static_cast<std::int64_t>(peek<std::int16_t>(h1, 40 + 2 * static_cast<std::size_t>(i), big_endian)),
         big_endian);
  copy_real(76, 104, 8);                                                                         // pixdim
  poke<std::int64_t>(h, 168, 544, big_endian);                                                   // vox_offset
  copy_real(112, 176, 2);                                                                        // scl_slope, scl_inter
  poke(h, 344, static_cast<std::int32_t>(peek<std::int16_t>(h1, 252, big_endian)), big_endian);  // qform_code
  poke(h, 348, static_cast<std::int32_t>(peek<std::int16_t>(h1, 254, big_endian)), big_endian);  // sform_code
  copy_real(256, 352, 6);   // quatern_b..d, qoffset_x..z
  copy_real(280, 400, 12);  // srow_x, srow_y, srow_z
  return h;
}

inline std::string write_nifti(const std::string& path, const std::vector<std::byte>& header, const Sample& s,
                               bool big_endian, bool gz) {
  std::vector<std::byte> file = header;
  const auto voxels = voxel_bytes(s, big_endian);
  file.insert(file.end(), voxels.begin(), voxels.end());
  write_file(path, {}, gz ? compress(file, true) : file);
  return path;
}

}  // namespace vrc::test
