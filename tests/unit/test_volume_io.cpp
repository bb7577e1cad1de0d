// Loaders on files written by tests/support/volume_files.h: every format, type and
// byte order round-trips, and every kind of broken file is refused with one
// line naming the file and the problem.
#include <doctest/doctest.h>

#include <cctype>
#include <chrono>
#include <functional>
#include <limits>
#include <random>

#include "common/volume/volume_formats.h"
#include "common/volume/volume_io.h"
#include "tests/support/volume_files.h"

using namespace vrc;
using namespace vrc::test;

namespace {
constexpr ScalarType kAllTypes[] = {ScalarType::Int8,  ScalarType::UInt8,  ScalarType::Int16,   ScalarType::UInt16,
                                    ScalarType::Int32, ScalarType::UInt32, ScalarType::Float32, ScalarType::Float64};

void check_matches(const Volume& v, const Sample& s, double scale = 1.0, double offset = 0.0) {
  CHECK(v.dims == s.dims);
  CHECK(v.type == s.type);
  for (int a = 0; a < 3; ++a) {
    CHECK(v.spacing[a] == doctest::Approx(s.spacing[a]));
    CHECK(v.origin[a] == doctest::Approx(s.origin[a]));
  }
  REQUIRE(v.voxels.size() == s.values.size() * scalar_size(s.type));
  int wrong = 0;
  std::string first_wrong;
  for (std::int64_t k = 0, i = 0; k < s.dims[2]; ++k) {
    for (std::int64_t j = 0; j < s.dims[1]; ++j) {
      for (std::int64_t x = 0; x < s.dims[0]; ++x, ++i) {
        const double expected = s.values[static_cast<std::size_t>(i)] * scale + offset;
        if (v.value_at(x, j, k) != doctest::Approx(expected) && wrong++ == 0) {
          first_wrong = fmt::format("voxel {}: {} != {}", i, v.value_at(x, j, k), expected);
        }
      }
    }
  }
  INFO("first wrong ", first_wrong);
  CHECK(wrong == 0);
}

// The load must fail with a VolumeError of one line that starts with the
// file's path and says what is wrong.
void check_error(const std::function<Volume()>& load, const std::string& path, std::string_view phrase) {
  std::string message = "(no error)";
  try {
    load();
  } catch (const VolumeError& e) {
    message = e.what();
  }
  INFO("message: ", message);
  INFO("expected phrase: ", phrase);
  CHECK(message.starts_with(path + ": "));
  CHECK(message.find(phrase) != std::string::npos);
  CHECK(message.find('\n') == std::string::npos);
}

void check_error(const std::string& path, std::string_view phrase) {
  check_error([&] { return load_volume(path); }, path, phrase);
}

// The header with the line that starts with `key` replaced; an empty
// replacement drops the line.
std::string with_line(std::string header, std::string_view key, std::string_view replacement) {
  const auto at = header.starts_with(key) ? 0 : header.find("\n" + std::string(key));
  REQUIRE_MESSAGE(at != std::string::npos, "test header has no line ", key);
  const auto begin = at == 0 ? 0 : at + 1;
  const auto end = header.find('\n', begin) + 1;
  header.replace(begin, end - begin, replacement.empty() ? "" : std::string(replacement) + "\n");
  return header;
}

std::vector<std::byte> bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(chars.size());
  std::memcpy(out.data(), chars.data(), chars.size());
  return out;
}

Sample float_sample_with(ScalarType type, std::size_t index, double value) {
  Sample s = make_sample(type);
  s.values[index] = value;
  return s;
}
}  // namespace

TEST_CASE("NRRD: every scalar type, raw and gzip, little and big endian") {
  TempDir dir;
  for (const ScalarType type : kAllTypes) {
    for (const bool compressed : {false, true}) {
      for (const bool big : {false, true}) {
        CAPTURE(scalar_name(type));
        CAPTURE(compressed);
        CAPTURE(big);
        const Sample s = make_sample(type);
        const auto path = write_nrrd(dir, "v", s, {.compressed = compressed, .big_endian = big});
        check_matches(load_volume(path), s);
      }
    }
  }
}

TEST_CASE("NRRD: detached header finds its data file next to it, raw and gzip") {
  TempDir dir;
  for (const bool compressed : {false, true}) {
    CAPTURE(compressed);
    const Sample s = make_sample(ScalarType::UInt16);
    const auto path = write_nrrd(dir, "detached", s, {.compressed = compressed, .big_endian = true, .detached = true});
    check_matches(load_nrrd(path), s);
  }
}

TEST_CASE("NRRD: spacings field, byte skip, CRLF lines, 'gz' and 'datafile' spellings, defaults") {
  TempDir dir;
  Sample s = make_sample(ScalarType::Int16);
  const auto raw = voxel_bytes(s, false);
  std::string header = with_line(nrrd_header(s, {}), "space directions", "spacings: 0.5 0.75 2");

  SUBCASE("byte skip on raw data") {
    const auto path = dir.file("skip.nrrd");
    std::vector<std::byte> data(7, std::byte{0xAB});
    data.insert(data.end(), raw.begin(), raw.end());
    write_file(path, header + "byte skip: 7\n\n", data);
    check_matches(load_volume(path), s);
  }
  SUBCASE("byte skip -1: voxels are the file's last bytes") {
    const auto path = dir.file("skip.nhdr");
    std::vector<std::byte> data(13, std::byte{0xCD});
    data.insert(data.end(), raw.begin(), raw.end());
    write_file(dir.file("skip.raw"), {}, data);
    write_file(path, header + "byte skip: -1\ndatafile: skip.raw\n");
    check_matches(load_volume(path), s);
  }
  SUBCASE("byte skip on gzip counts decoded bytes") {
    const auto path = dir.file("skip.nrrd");
    std::vector<std::byte> data(5, std::byte{0x11});
    data.insert(data.end(), raw.begin(), raw.end());
    write_file(path, with_line(header, "encoding", "encoding: gz") + "byte skip: 5\n\n", compress(data, true));
    check_matches(load_volume(path), s);
  }
  SUBCASE("CRLF line endings") {
    const auto path = dir.file("crlf.nrrd");
    std::string crlf;
    for (const char c : header + "\n") crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    write_file(path, crlf, raw);
    check_matches(load_volume(path), s);
  }
  SUBCASE("no spacing and no origin give 1 mm and 0") {
    const auto path = dir.file("plain.nrrd");
    header = with_line(with_line(header, "spacings", ""), "space origin", "");
    write_file(path, header + "\n", raw);
    s.spacing = {1, 1, 1};
    s.origin = {0, 0, 0};
    check_matches(load_volume(path), s);
  }
}

TEST_CASE("MetaImage: .mhd and .mha, raw and zlib, every type, both byte orders") {
  TempDir dir;
  for (const ScalarType type : kAllTypes) {
    for (const bool compressed : {false, true}) {
      for (const bool detached : {false, true}) {
        for (const bool big : {false, true}) {
          CAPTURE(scalar_name(type));
          CAPTURE(compressed);
          CAPTURE(detached);
          CAPTURE(big);
          const Sample s = make_sample(type);
          const Layout layout{.compressed = compressed, .big_endian = big, .detached = detached};
          check_matches(load_volume(write_metaimage(dir, "m", s, layout)), s);
        }
      }
    }
  }
}

TEST_CASE("MetaImage: ElementSize, Origin, ElementByteOrderMSB, HeaderSize, zlib without CompressedDataSize") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Float32);
  std::string header = metaimage_header(s, {.big_endian = true}, "m.raw");
  header = with_line(header, "ElementSpacing", "ElementSize = 0.5 0.75 2");
  header = with_line(header, "Offset", "Origin = -10 20.5 3.25");
  header = with_line(header, "BinaryDataByteOrderMSB", "ElementByteOrderMSB = true");
  const auto raw = voxel_bytes(s, true);
  std::vector<std::byte> data(9, std::byte{0x5A});
  data.insert(data.end(), raw.begin(), raw.end());
  write_file(dir.file("m.raw"), {}, data);

  SUBCASE("HeaderSize skips the data file's own header") {
    write_file(dir.file("m.mhd"), with_line(header, "ElementDataFile", "HeaderSize = 9\nElementDataFile = m.raw"));
    check_matches(load_volume(dir.file("m.mhd")), s);
  }
  SUBCASE("HeaderSize -1 takes the file's last bytes") {
    write_file(dir.file("m.mhd"), with_line(header, "ElementDataFile", "HeaderSize = -1\nElementDataFile = m.raw"));
    check_matches(load_volume(dir.file("m.mhd")), s);
  }
  SUBCASE("zlib stream running to the end of an .mha") {
    header = with_line(with_line(header, "CompressedData", "CompressedData = True"), "ElementDataFile",
                       "ElementDataFile = LOCAL");
    write_file(dir.file("z.mha"), header, compress(raw, false));
    check_matches(load_volume(dir.file("z.mha")), s);
  }
}

TEST_CASE("NIfTI: .nii and .nii.gz, every type, both byte orders") {
  TempDir dir;
  for (const ScalarType type : kAllTypes) {
    for (const bool gz : {false, true}) {
      for (const bool big : {false, true}) {
        CAPTURE(scalar_name(type));
        CAPTURE(gz);
        CAPTURE(big);
        const Sample s = make_sample(type);
        const auto path = write_nifti(dir.file(gz ? "n.nii.gz" : "n.nii"), nifti_header(s, big), s, big, gz);
        const Volume v = load_volume(path);
        check_matches(v, s);
        CHECK(v.value_scale == 1.0);
        CHECK(v.value_offset == 0.0);
        // NIfTI-2: the same fields, wider, elsewhere.
        const auto path2 =
            write_nifti(dir.file(gz ? "n2.nii.gz" : "n2.nii"), nifti2_from(nifti_header(s, big), big), s, big, gz);
        check_matches(load_volume(path2), s);
      }
    }
  }
}

TEST_CASE("NIfTI: scl_slope and scl_inter give physical values; slope 0 means unscaled") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Int16);
  for (const bool gz : {false, true}) {
    CAPTURE(gz);
    const auto path = dir.file(gz ? "s.nii.gz" : "s.nii");
    write_nifti(path, nifti_header(s, false, {.slope = 0.5f, .inter = -1024.0f}), s, false, gz);
    const Volume v = load_volume(path);
    CHECK(v.value_scale == 0.5);
    CHECK(v.value_offset == -1024.0);
    check_matches(v, s, 0.5, -1024.0);

    write_nifti(path, nifti_header(s, false, {.slope = 0.0f, .inter = 7.0f}), s, false, gz);
    check_matches(load_volume(path), s);
  }
}

TEST_CASE("NIfTI: 4-D and 5-D headers holding one volume, qform_code 0, extensions before the voxels") {
  TempDir dir;
  Sample s = make_sample(ScalarType::UInt8);
  auto header = nifti_header(s, false);

  SUBCASE("dim[0] 4 with dim[4] 1") { poke<std::int16_t>(header, 40, 4, false); }
  SUBCASE("dim[0] 5 with dim[4] dim[5] 1") { poke<std::int16_t>(header, 40, 5, false); }
  SUBCASE("qform_code 0 leaves the origin at 0") {
    poke<std::int16_t>(header, 252, 0, false);
    s.origin = {0, 0, 0};
  }
  SUBCASE("vox_offset past an extension") {
    poke(header, 108, 368.0f, false);
    header.resize(368, std::byte{0x42});
  }
  check_matches(load_volume(write_nifti(dir.file("d.nii"), header, s, false, false)), s);
}

TEST_CASE("raw: header bytes, byte order, spacing and origin from the spec") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Float64);
  for (const bool big : {false, true}) {
    CAPTURE(big);
    const auto raw = voxel_bytes(s, big);
    std::vector<std::byte> data(16, std::byte{0x77});
    data.insert(data.end(), raw.begin(), raw.end());
    write_file(dir.file("v.raw"), {}, data);
    const RawSpec spec{.dims = s.dims,
                       .type = s.type,
                       .spacing = s.spacing,
                       .origin = s.origin,
                       .big_endian = big,
                       .header_bytes = 16};
    check_matches(load_raw(dir.file("v.raw"), spec), s);
  }
}

TEST_CASE("load_volume picks the loader by extension, in any case") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::UInt8);
  const auto nrrd = write_nrrd(dir, "a", s, {});
  std::filesystem::rename(nrrd, dir.file("A.NRRD"));
  check_matches(load_volume(dir.file("A.NRRD")), s);
  write_nifti(dir.file("b.Nii.Gz"), nifti_header(s, false), s, false, true);
  check_matches(load_volume(dir.file("b.Nii.Gz")), s);

  write_file(dir.file("c.raw"), {}, voxel_bytes(s, false));
  check_error(dir.file("c.raw"), "vrc reads .nrrd .nhdr .mhd .mha .nii .nii.gz and DICOM");
  check_error(dir.file("c.raw"), "--raw-dims");
}

TEST_CASE("the formats table: each suffix finds its row, in any case; the list the errors and help give has them all") {
  for (const VolumeFormat& f : kVolumeFormats)
    for (std::string_view s : f.suffixes) {
      if (s.empty()) continue;
      CAPTURE(s);
      CHECK(volume_format_of("dir/Volume" + std::string(s)) == &f);
      std::string upper(s);
      for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      CHECK(volume_format_of("V" + upper) == &f);
      CHECK(volume_suffix_list().find(std::string(s)) != std::string::npos);
    }
  CHECK(volume_format_of("x.raw") == nullptr);
  CHECK(volume_format_of("x.nii.gz.bak") == nullptr);
  CHECK(volume_suffixes().size() == 6);
}

TEST_CASE("every loader: missing, unreadable or empty files") {
  TempDir dir;
  for (const auto* name : {"none.nrrd", "none.nhdr", "none.mhd", "none.mha", "none.nii", "none.nii.gz"}) {
    check_error(dir.file(name), "cannot open: no such file");
  }
  check_error(
      [&] {
        return load_raw(dir.file("none.raw"), {.dims = {1, 1, 1}});
      },
      dir.file("none.raw"), "cannot open: no such file");
  std::filesystem::create_directory(dir.file("folder.nrrd"));
  check_error(dir.file("folder.nrrd"), "not a regular file");

  write_file(dir.file("empty.nrrd"), {});
  check_error(dir.file("empty.nrrd"), "bad magic");
  write_file(dir.file("empty.mha"), {});
  check_error(dir.file("empty.mha"), "missing required field 'ElementDataFile'");
  write_file(dir.file("empty.nii"), {});
  check_error(dir.file("empty.nii"), "truncated header");
}

TEST_CASE("NRRD: bad headers") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Int16);
  const auto raw = voxel_bytes(s, false);
  const std::string good = nrrd_header(s, {});
  const std::string spacings = with_line(good, "space directions", "spacings: 0.5 0.75 2");
  const auto path = dir.file("bad.nrrd");
  const auto check = [&](const std::string& header, std::string_view phrase) {
    CAPTURE(header);
    write_file(path, header + "\n", raw);
    check_error(path, phrase);
  };

  check(with_line(good, "NRRD0004", "NRRD0009"), "bad magic");
  check(with_line(good, "NRRD0004", "P5 512 512"), "bad magic");
  check(with_line(good, "sizes", "sizes 5 4 3"), "malformed header line 5: 'sizes 5 4 3'");
  check(with_line(good, "sizes", ": 5 4 3"), "malformed header line");
  for (const auto* field : {"type", "dimension", "sizes", "encoding", "endian"}) {
    check(with_line(good, field, ""), fmt::format("missing required field '{}'", field));
  }
  check(with_line(good, "type", "type: longlong"), "unsupported type 'longlong'");
  check(with_line(good, "type", "type: block"), "unsupported type");
  check(with_line(good, "dimension", "dimension: 4"), "4-D data not supported");
  check(with_line(good, "dimension", "dimension: 2"), "unsupported dimension 2");
  check(with_line(good, "dimension", "dimension: three"), "malformed 'dimension'");
  check(with_line(good, "sizes", "sizes: 5 0 3"), "size of axis 1 must be positive, got 0");
  check(with_line(good, "sizes", "sizes: 5 4 -3"), "size of axis 2 must be positive, got -3");
  check(with_line(good, "sizes", "sizes: 5 4"), "malformed 'sizes': expected 3 values, got 2");
  check(with_line(good, "sizes", "sizes: 5 4 3 1"), "malformed 'sizes': expected 3 values, got 4");
  check(with_line(good, "sizes", "sizes: 5 4 x"), "malformed 'sizes': 'x' is not an integer");
  check(with_line(good, "sizes", "sizes: 5 4 3.0"), "is not an integer");
  check(with_line(good, "sizes", "sizes: 99999999999999999999 4 3"), "is not an integer");
  check(with_line(good, "sizes", "sizes: 9223372036854775807 9223372036854775807 2"), "too many voxels");
  check(with_line(with_line(good, "sizes", "sizes: 2048 2048 1024"), "type", "type: double"),
        "exceeds the limit of 16 GiB");
  check(with_line(good, "space directions", "space directions: (0.5,0,0) (0.5,0,0) (0,0,2)"), "not independent");
  check(with_line(good, "space dimension", "space: right-anterior-superior-time"), "unsupported space");
  check(with_line(good, "space directions", "space directions: none (0,0.75,0) (0,0,2)"), "is not a vector");
  check(with_line(good, "space directions", "space directions: (0.5,0,0) (0,0.75,0)"), "expected 3 vectors");
  check(with_line(good, "space directions", "space directions: (0.5,0,0) (0,0.75) (0,0,2)"), "expected 3 values");
  check(with_line(good, "space directions", "space directions: (0.5,0,0) (0,0,0) (0,0,2)"),
        "spacing must be positive and finite, axis 1");
  check(with_line(spacings, "spacings", "spacings: 0.5 -1 2"), "spacing must be positive and finite");
  check(with_line(spacings, "spacings", "spacings: nan 1 2"), "spacing must be positive and finite, axis 0 has nan");
  check(with_line(spacings, "spacings", "spacings: 1 1 inf"), "spacing must be positive and finite, axis 2 has inf");
  check(spacings + "space directions: (1,0,0) (0,1,0) (0,0,1)\n", "both 'spacings' and 'space directions'");
  check(with_line(good, "space origin", "space origin: (0,nan,0)"), "origin must be finite, axis 1");
  check(with_line(good, "space origin", "space origin: 0,0,0"), "is not a vector");
  check(with_line(good, "encoding", "encoding: ascii"), "unsupported encoding 'ascii'");
  check(with_line(good, "encoding", "encoding: bzip2"), "unsupported encoding");
  check(with_line(good, "endian", "endian: middle"), "malformed 'endian'");
  check(good + "byte skip: -2\n", "bad 'byte skip' -2");
  check(with_line(good, "encoding", "encoding: gzip") + "byte skip: -1\n", "bad 'byte skip' -1");
  check(good + "line skip: 2\n", "'line skip' not supported");
  check(good + "data file: LIST\n", "multi-file data");
  check(good + "data file: slice%03d.raw 0 2 1\n", "multi-file data");
  check(good + "sizes: 5 4 3\n", "duplicate field 'sizes'");

  write_file(path, good);  // no blank line, so no attached data
  check_error(path, "missing data: no blank line");
  write_file(path, good + "data file: absent.raw\n");
  check_error([&] { return load_volume(path); }, dir.file("absent.raw"), "cannot open: no such file");
  write_file(path, "NRRD0004\n" + std::string(2 << 20, 'x'));
  check_error(path, "header does not end within its first");
}

TEST_CASE("NRRD: endian is optional for one-byte types") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Int8);
  write_file(dir.file("b.nrrd"), with_line(nrrd_header(s, {}), "endian", "") + "\n", voxel_bytes(s, false));
  check_matches(load_volume(dir.file("b.nrrd")), s);
}

TEST_CASE("NRRD: data that does not match the header") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Int16);
  const auto raw = voxel_bytes(s, false);  // 120 bytes
  const std::string header = nrrd_header(s, {}) + "\n";
  const std::string gz_header = nrrd_header(s, {.compressed = true}) + "\n";
  const auto path = dir.file("data.nrrd");
  const auto attached = [&](std::string_view text, std::span<const std::byte> data) {
    write_file(path, text, data);
    return path;
  };
  const auto gz = compress(raw, true);
  auto cut = [](std::vector<std::byte> b, std::size_t n) {
    b.resize(b.size() - n);
    return b;
  };

  const auto raw_start = std::to_string(header.size());
  check_error(attached(header, cut(raw, 1)), "truncated data: file has " + std::to_string(header.size() + 119) +
                                                 " bytes, expected " + raw_start + " + 120 bytes of voxels");
  auto longer = raw;
  longer.push_back(std::byte{0});
  check_error(attached(header, longer), "extra data after the voxels");

  check_error(attached(gz_header, cut(gz, 20)), "truncated compressed data");
  check_error(attached(gz_header, cut(gz, 4)), "truncated compressed data: stream end missing after 120 bytes");
  check_error(attached(gz_header, {}), "truncated compressed data");
  auto trailing = gz;
  trailing.push_back(std::byte{0});
  check_error(attached(gz_header, trailing), "trailing bytes after the compressed stream");
  auto bad_crc = gz;
  bad_crc[bad_crc.size() - 8] ^= std::byte{0xFF};
  check_error(attached(gz_header, bad_crc), "corrupt compressed data");
  auto garbage = gz;
  std::fill(garbage.begin() + 10, garbage.end(), std::byte{0xFF});
  check_error(attached(gz_header, garbage), "corrupt compressed data");
  check_error(attached(with_line(gz_header, "sizes", "sizes: 5 4 2"), gz),
              "compressed data decompresses to more than the 80 bytes expected");
  check_error(attached(with_line(gz_header, "sizes", "sizes: 5 4 4"), gz),
              "compressed data decompresses to only 120 bytes, expected 160");

  SUBCASE("detached data files: too long, too short") {
    for (const bool compressed : {false, true}) {
      CAPTURE(compressed);
      const auto nhdr = write_nrrd(dir, "det", s, {.compressed = compressed, .detached = true});
      const auto data_path = dir.file(compressed ? "det.raw.gz" : "det.raw");
      auto data = bytes_of(data_path);
      data.push_back(std::byte{0x42});
      write_file(data_path, {}, data);
      check_error([&] { return load_volume(nhdr); }, data_path,
                  compressed ? "trailing bytes" : "extra data after the voxels: file has 121 bytes, expected 0 + 120");
      write_file(data_path, {}, cut(data, 3));
      check_error([&] { return load_volume(nhdr); }, data_path, "truncated");
    }
  }
  SUBCASE("NaN and Inf voxels, found after the byte swap") {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const auto f32 = write_nrrd(dir, "f32", float_sample_with(ScalarType::Float32, 7, nan), {.big_endian = true});
    check_error(f32, "non-finite voxel value nan at index 7 (x 2, y 1, z 0)");
    const auto f64 = write_nrrd(dir, "f64", float_sample_with(ScalarType::Float64, 59, -inf), {.compressed = true});
    check_error(f64, "non-finite voxel value -inf at index 59 (x 4, y 3, z 2)");
  }
}

TEST_CASE("MetaImage: bad headers and data") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Int16);
  const auto raw = voxel_bytes(s, false);
  const std::string good = metaimage_header(s, {}, "LOCAL");
  const auto path = dir.file("bad.mha");
  const auto check = [&](const std::string& header, std::string_view phrase, std::span<const std::byte> data) {
    CAPTURE(header);
    write_file(path, header, data);
    check_error(path, phrase);
  };
  const auto check_header = [&](const std::string& header, std::string_view phrase) { check(header, phrase, raw); };
  const auto before_data = [&](std::string_view line) {
    return with_line(good, "ElementDataFile", std::string(line) + "\nElementDataFile = LOCAL");
  };

  check(with_line(good, "ElementDataFile", ""), "missing required field 'ElementDataFile'", {});
  for (const auto* field : {"NDims", "DimSize", "ElementType"}) {
    check_header(with_line(good, field, ""), fmt::format("missing required field '{}'", field));
  }
  check_header(with_line(good, "DimSize", "DimSize 5 4 3"), "malformed header line 9: 'DimSize 5 4 3'");
  check_header(with_line(good, "DimSize", " = 5 4 3"), "malformed header line");
  check_header(with_line(good, "NDims", "NDims = 4"), "4-D data not supported");
  check_header(with_line(good, "NDims", "NDims = 2"), "unsupported dimension 2");
  check_header(with_line(good, "DimSize", "DimSize = 5 4 3 2"), "malformed 'DimSize': expected 3 values, got 4");
  check_header(with_line(good, "DimSize", "DimSize = 5 0 3"), "size of axis 1 must be positive");
  check_header(with_line(good, "DimSize", "DimSize = 1099511627776 1 1"), "too many voxels");
  check_header(with_line(good, "ElementType", "ElementType = MET_LONG_LONG"), "unsupported type 'MET_LONG_LONG'");
  check_header(with_line(good, "ElementNumberOfChannels", "ElementNumberOfChannels = 3"),
               "ElementNumberOfChannels is 3");
  check_header(with_line(good, "ElementSpacing", "ElementSpacing = 1 -1 1"), "spacing must be positive and finite");
  check_header(with_line(good, "ElementSpacing", "ElementSpacing = 1 nan 1"), "spacing must be positive and finite");
  check_header(with_line(good, "Offset", "Offset = 0 inf 0"), "origin must be finite");
  check_header(with_line(good, "TransformMatrix", "TransformMatrix = 0 0 0 0 1 0 0 0 1"), "direction of axis 0");
  check_header(with_line(good, "TransformMatrix", "TransformMatrix = 1 0 0"), "expected 9 values");
  check_header(with_line(good, "CompressedData", "CompressedData = maybe"), "'maybe' is not True or False");
  check_header(with_line(good, "BinaryData ", "BinaryData = False"), "ASCII data");
  check_header(before_data("HeaderSize = -2"), "bad 'HeaderSize' -2");
  check_header(before_data("NDims = 3"), "duplicate field 'NDims'");
  check_header(with_line(good, "ElementDataFile", "ElementDataFile = LIST"), "multi-file data");
  check_header(with_line(good, "ElementDataFile", "ElementDataFile = slice%03d.raw 1 3 1"), "multi-file data");

  auto cut = raw;
  cut.pop_back();
  check(good, "truncated data", cut);
  auto longer = raw;
  longer.push_back(std::byte{1});
  check(good, "extra data after the voxels", longer);

  const auto zlib = compress(raw, false);
  const std::string compressed = with_line(good, "CompressedData", "CompressedData = True");
  check(compressed, "truncated compressed data", std::span(zlib).first(zlib.size() - 10));
  check(compressed, "truncated compressed data: stream end missing", std::span(zlib).first(zlib.size() - 2));
  check(with_line(compressed, "DimSize", "DimSize = 5 4 4"), "decompresses to only 120 bytes, expected 160", zlib);
  check(with_line(compressed, "DimSize", "DimSize = 5 4 2"), "decompresses to more than the 80 bytes", zlib);
  check(with_line(compressed, "ElementDataFile", "CompressedDataSize = 17\nElementDataFile = LOCAL"),
        fmt::format("header says 17 bytes of compressed data, file has {}", zlib.size()), zlib);
  check(with_line(compressed, "ElementDataFile", "HeaderSize = 4\nElementDataFile = LOCAL"),
        "HeaderSize with CompressedData not supported", zlib);

  const auto mhd = dir.file("bad.mhd");
  write_file(mhd, metaimage_header(s, {}, "absent.raw"));
  check_error([&] { return load_volume(mhd); }, dir.file("absent.raw"), "cannot open: no such file");
  write_file(mhd, metaimage_header(s, {}, "present.raw"));
  write_file(dir.file("present.raw"), {}, longer);
  check_error([&] { return load_volume(mhd); }, dir.file("present.raw"), "extra data after the voxels");
}

TEST_CASE("NIfTI: bad headers and data") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Float32);
  for (const bool gz : {false, true}) {
    CAPTURE(gz);
    const auto path = dir.file(gz ? "bad.nii.gz" : "bad.nii");
    const auto good = nifti_header(s, true);
    const auto check = [&](const std::function<void(std::vector<std::byte>&)>& edit, std::string_view phrase) {
      auto header = good;
      edit(header);
      write_nifti(path, header, s, true, gz);
      check_error(path, phrase);
    };
    const auto set16 = [](std::size_t at, std::int16_t v) {
      return [=](std::vector<std::byte>& h) { poke(h, at, v, true); };
    };
    const auto set_float = [](std::size_t at, float v) {
      return [=](std::vector<std::byte>& h) { poke(h, at, v, true); };
    };
    const float nan = std::numeric_limits<float>::quiet_NaN();

    check([](auto& h) { poke<std::int32_t>(h, 0, 541, true); },
          "bad magic: sizeof_hdr is neither 348 (NIfTI-1) nor 540 (NIfTI-2)");
    // NIfTI-2's size with NIfTI-1's header behind it.
    check([](auto& h) { poke<std::int32_t>(h, 0, 540, true); }, "expected 'n+2' for a NIfTI-2 file (sizeof_hdr 540)");
    check([](auto& h) { std::memcpy(h.data() + 344, "ni1\0", 4); }, "header/image pairs");
    check([](auto& h) { std::memcpy(h.data() + 344, "n+2\0", 4); }, "bad magic 'n+2?'");
    check(set16(40, 0), "dim[0] is 0, must be 1..7");
    check(set16(40, 8), "dim[0] is 8, must be 1..7");
    check(set16(40, 2), "unsupported dimension 2");
    check(
        [](auto& h) {
          poke<std::int16_t>(h, 40, 4, true);
          poke<std::int16_t>(h, 48, 2, true);
        },
        "4-D data not supported");
    check(
        [](auto& h) {
          poke<std::int16_t>(h, 40, 5, true);
          poke<std::int16_t>(h, 50, 3, true);
        },
        "5-D data not supported");
    check(set16(44, 0), "size of axis 1 must be positive, got 0");
    check(set16(46, -3), "size of axis 2 must be positive, got -3");
    check(set16(70, 128), "unsupported type: NIfTI datatype 128");
    check(set16(70, 1024), "unsupported type: NIfTI datatype 1024");
    check(set16(72, 16), "bitpix 16 does not match datatype 16 (float32)");
    check(set_float(84, 0.0f), "spacing must be positive and finite, axis 1 has 0");
    check(set_float(80, -2.0f), "spacing must be positive and finite, axis 0 has -2");
    check(set_float(88, nan), "spacing must be positive and finite, axis 2 has nan");
    check(set_float(108, 100.0f), "bad vox_offset 100");
    check(set_float(108, 352.5f), "bad vox_offset 352.5");
    check(set_float(108, nan), "bad vox_offset nan");
    check(set_float(108, 1e30f), "bad vox_offset");
    check(set_float(112, nan), "scl_slope nan and scl_inter 0 must be finite");
    check(set_float(116, std::numeric_limits<float>::infinity()), "must be finite");
    check(set_float(272, std::numeric_limits<float>::infinity()),
          "origin must be finite, axis 1 has -inf");  // RAS y, negated in LPS
    check(set_float(108, 400.0f), gz ? "compressed data decompresses to only" : "truncated data");
    check([](auto& h) { h.resize(360); },
          gz ? "compressed data decompresses to more than" : "extra data after the voxels");
    const auto bad_voxel = float_sample_with(ScalarType::Float32, 3, nan);
    write_nifti(path, good, bad_voxel, true, gz);
    check_error(path, "non-finite voxel value nan at index 3 (x 3, y 0, z 0)");

    auto short_file = nifti_header(s, false);
    short_file.resize(100);
    write_file(path, {}, gz ? compress(short_file, true) : short_file);
    check_error(path, gz ? "compressed data decompresses to only 100 bytes, expected 348"
                         : "truncated header: file has 100 bytes");
  }
  const auto gz_path = write_nifti(dir.file("cut.nii.gz"), nifti_header(s, false), s, false, true);
  auto gz = bytes_of(gz_path);
  gz.resize(gz.size() - 30);
  write_file(gz_path, {}, gz);
  check_error(gz_path, "truncated compressed data");
}

TEST_CASE("raw: file size must match the spec exactly") {
  TempDir dir;
  const auto path = dir.file("r.raw");
  write_file(path, {}, std::vector<std::byte>(129));
  const RawSpec spec{.dims = {5, 4, 3}, .type = ScalarType::Int16, .header_bytes = 10};
  const auto load = [&](RawSpec sp) { return [=] { return load_raw(path, sp); }; };
  check_error(load(spec), path, "truncated data: file has 129 bytes, expected 10 + 120 bytes of voxels = 130");
  write_file(path, {}, std::vector<std::byte>(131));
  check_error(load(spec), path, "extra data after the voxels: file has 131 bytes, expected 10 + 120 bytes of voxels");
  write_file(path, {}, std::vector<std::byte>(130));
  CHECK(load_raw(path, spec).voxels.size() == 120);

  RawSpec bad = spec;
  bad.dims = {5, 0, 3};
  check_error(load(bad), path, "size of axis 1 must be positive");
  bad = spec;
  bad.spacing = {1, 1, 0};
  check_error(load(bad), path, "spacing must be positive and finite, axis 2");
  bad = spec;
  bad.origin = {std::numeric_limits<double>::quiet_NaN(), 0, 0};
  check_error(load(bad), path, "origin must be finite");
  bad = {.dims = {5, 2, 3}, .type = ScalarType::Float32, .header_bytes = 10};
  const auto f = float_sample_with(ScalarType::Float32, 29, std::numeric_limits<double>::infinity());
  auto data = std::vector<std::byte>(10);
  const auto voxels = voxel_bytes(f, false);
  data.insert(data.end(), voxels.begin(), voxels.begin() + 120);
  write_file(path, {}, data);
  check_error(load(bad), path, "non-finite voxel value inf at index 29 (x 4, y 1, z 2)");
}

TEST_CASE("lying headers fail fast, before allocating anything") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::UInt8);
  const auto raw = voxel_bytes(s, false);
  const auto start = std::chrono::steady_clock::now();

  // 2^40 voxels: over the voxel limit whatever the data.
  const std::string huge = with_line(nrrd_header(s, {}), "sizes", "sizes: 1048576 1048576 1");
  write_file(dir.file("huge.nrrd"), huge + "\n", raw);
  check_error(dir.file("huge.nrrd"), "too many voxels");
  RawSpec spec{.dims = {1 << 20, 1 << 20, 1}};
  check_error([&] { return load_raw(dir.file("huge.nrrd"), spec); }, dir.file("huge.nrrd"), "too many voxels");
  auto nifti = nifti_header(s, false);
  for (int a = 0; a < 3; ++a) poke<std::int16_t>(nifti, 42 + 2 * a, 32767, false);
  write_nifti(dir.file("huge.nii.gz"), nifti, s, false, true);
  check_error(dir.file("huge.nii.gz"), "too many voxels");

  // 8 GiB: within the limits, but far more than the file can hold.
  const std::string big = with_line(nrrd_header(s, {}), "sizes", "sizes: 2048 2048 2048");
  write_file(dir.file("big.nrrd"), big + "\n", raw);
  check_error(dir.file("big.nrrd"), "truncated data");
  write_file(dir.file("bigz.nrrd"), with_line(big, "encoding", "encoding: gzip") + "\n", compress(raw, true));
  check_error(dir.file("bigz.nrrd"), "cannot decompress to the 8589934592 bytes expected");
  write_file(dir.file("big.mha"), with_line(metaimage_header(s, {}, "LOCAL"), "DimSize", "DimSize = 2048 2048 2048"),
             raw);
  check_error(dir.file("big.mha"), "truncated data");
  for (int a = 0; a < 3; ++a) poke<std::int16_t>(nifti, 42 + 2 * a, 2048, false);
  write_nifti(dir.file("big.nii.gz"), nifti, s, false, true);
  check_error(dir.file("big.nii.gz"), "cannot decompress to the 8589934944 bytes expected");

  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
}

TEST_CASE("garbage never crashes a loader: every truncation and random bytes flipped") {
  TempDir dir;
  const Sample s = make_sample(ScalarType::Float32);
  std::vector<std::string> files = {
      write_nrrd(dir, "t1", s, {}),
      write_nrrd(dir, "t2", s, {.compressed = true, .big_endian = true}),
      write_metaimage(dir, "t3", s, {}),
      write_metaimage(dir, "t4", s, {.compressed = true}),
      write_nifti(dir.file("t5.nii"), nifti_header(s, false), s, false, false),
      write_nifti(dir.file("t6.nii.gz"), nifti_header(s, true), s, true, true),
  };
  std::mt19937 random(12345);
  for (const auto& original : files) {
    CAPTURE(original);
    const auto bytes = bytes_of(original);
    const auto extension = original.substr(original.find('.'));
    const auto path = dir.file("garbage" + extension);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      write_file(path, {}, std::span(bytes).first(n));
      CHECK_THROWS_AS(load_volume(path), VolumeError);
    }
    for (int round = 0; round < 300; ++round) {
      auto flipped = bytes;
      for (int k = 0; k < 3; ++k) flipped[random() % flipped.size()] = static_cast<std::byte>(random());
      write_file(path, {}, flipped);
      try {
        load_volume(path);
      } catch (const VolumeError&) {
      }
    }
  }
}
