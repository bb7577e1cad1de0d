// DICOM series: the sample CT written as a series (scripts/ct-to-dicom) and
// recompressed (gdcmconv) is the NRRD's volume; pydicom's real test files
// decode in every transfer syntax, stack by position, and the series vrc
// must refuse are refused with one line naming the file. The stacking rules
// on made-up headers at the end.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/render/auto_transfer_function.h"
#include "common/volume/dicom_slice.h"
#include "common/volume/volume_io.h"
#include "tests/support/data_files.h"
#include "tests/support/volume_files.h"

using namespace vrc;
using test::data_file;
using test::TempDir;
namespace fs = std::filesystem;

namespace {

constexpr const char* kCt5nSeries = "1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6";

std::string pydicom(const std::string& relative) { return data_file("pydicom/" + relative); }

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The pixels of an uncompressed explicit little-endian file, found without
// GDCM (PixelData's tag, VR OW, two reserved bytes, a 4-byte length), to
// check GDCM's decoding against.
std::vector<std::int16_t> raw_int16(const std::string& path, std::size_t count) {
  const std::vector<char> b = bytes_of(path);
  const std::string tag("\xe0\x7f\x10\x00OW\0\0", 8);
  const auto at = std::search(b.begin(), b.end(), tag.begin(), tag.end());
  REQUIRE(at != b.end());
  const std::size_t start = static_cast<std::size_t>(at - b.begin()) + 12;
  REQUIRE(b.size() >= start + 2 * count);
  std::vector<std::int16_t> out(count);
  std::memcpy(out.data(), b.data() + start, 2 * count);
  return out;
}

std::vector<std::int16_t> slice_of(const Volume& v, std::int64_t k) {
  REQUIRE(v.type == ScalarType::Int16);
  const std::size_t n = static_cast<std::size_t>(v.dims[0] * v.dims[1]);
  std::vector<std::int16_t> out(n);
  std::memcpy(out.data(), v.voxels.data() + static_cast<std::size_t>(k) * n * 2, n * 2);
  return out;
}

void write_bytes(const std::string& path, const std::vector<char>& b, std::size_t count) {
  fs::create_directories(fs::path(path).parent_path());
  test::write_file(path, std::string_view(b.data(), count));
}

void copy_into(const std::string& dir, const std::vector<std::string>& files) {
  fs::create_directories(dir);
  for (const std::string& f : files) fs::copy_file(f, fs::path(dir) / fs::path(f).filename());
}

void check_same_volume(const Volume& a, const Volume& b) {
  CHECK(a.dims == b.dims);
  CHECK(a.spacing == b.spacing);
  CHECK(a.origin == b.origin);
  CHECK(a.directions == b.directions);
  CHECK(a.type == b.type);
  CHECK(a.value_scale == b.value_scale);
  CHECK(a.value_offset == b.value_offset);
  CHECK(a.voxels == b.voxels);
}

doctest::Contains has(const std::string& phrase) { return doctest::Contains(phrase.c_str()); }

LoadLimits series(const std::string& uid) {
  LoadLimits l;
  l.series = uid;
  return l;
}

}  // namespace

TEST_CASE("DICOM: the sample CT as a series, plain and JPEG-LS, is the NRRD's volume, sorted by position") {
  const Volume nrrd = load_volume(data_file("cranium/cranium.nhdr"));
  const Volume series_folder = load_volume(data_file("cranium-dicom"));
  check_same_volume(series_folder, nrrd);
  CHECK(series_folder.modality == "CT");
  // IM0001 is the top slice: sorted by name the skull would stand on its head.
  check_same_volume(load_volume(data_file("cranium-dicom/IM0050.dcm")), nrrd);
  check_same_volume(load_volume(data_file("cranium-dicom-jpegls")), nrrd);
  CHECK(bytes_of(data_file("cranium-dicom-jpegls/IM0001.dcm")).size() <
        bytes_of(data_file("cranium-dicom/IM0001.dcm")).size() / 2);
}

TEST_CASE("DICOM: pydicom's CT5N, five slices given top first, stack bottom up with their rescale to HU") {
  const Volume v = load_volume(pydicom("dicomdirtests/98892001/CT5N"));
  CHECK(v.dims == std::array<std::int64_t, 3>{16, 16, 5});
  CHECK(v.spacing.x == doctest::Approx(0.488281));
  CHECK(v.spacing.y == doctest::Approx(0.488281));
  CHECK(v.spacing.z == doctest::Approx(2.5));
  CHECK(v.origin.x == doctest::Approx(-72.2));
  CHECK(v.origin.y == doctest::Approx(-143.0));
  CHECK(v.origin.z == doctest::Approx(-1.2375));  // file 3353, the lowest
  CHECK(v.directions == glm::dmat3(1.0));
  CHECK(v.value_scale == 1.0);
  CHECK(v.value_offset == -1024.0);
  CHECK(v.modality == "CT");
  const char* bottom_up[] = {"3353", "3023", "2693", "2392", "2062"};
  for (int k = 0; k < 5; ++k) {
    CAPTURE(k);
    CHECK(slice_of(v, k) == raw_int16(pydicom(std::string("dicomdirtests/98892001/CT5N/") + bottom_up[k]), 256));
  }
  // One file of the series stands for the series.
  check_same_volume(load_volume(pydicom("dicomdirtests/98892001/CT5N/2693")), v);
}

TEST_CASE("DICOM: MR_small in six transfer syntaxes decodes to the values of the uncompressed file") {
  const std::vector<std::int16_t> want = raw_int16(pydicom("MR_small.dcm"), 64 * 64);
  for (const char* name : {"MR_small.dcm", "MR_small_implicit.dcm", "MR_small_bigendian.dcm", "MR_small_RLE.dcm",
                           "MR_small_jpeg_ls_lossless.dcm", "MR_small_jp2klossless.dcm"}) {
    CAPTURE(name);
    TempDir dir;  // alone: the test files' folder holds each slice in many encodings
    copy_into(dir.file("s"), {pydicom(name)});
    const Volume v = load_volume(dir.file("s/") + name);
    CHECK(v.dims == std::array<std::int64_t, 3>{64, 64, 1});
    CHECK(v.modality == "MR");
    CHECK(slice_of(v, 0) == want);
  }
}

TEST_CASE("DICOM: a DICOMDIR lists its series; --series picks one, in every encoding of the DICOMDIR") {
  const Volume folder = load_volume(pydicom("dicomdirtests/98892001/CT5N"));
  for (const char* name : {"DICOMDIR", "DICOMDIR-implicit", "DICOMDIR-bigEnd", "DICOMDIR-reordered"}) {
    CAPTURE(name);
    const std::string dicomdir = pydicom(std::string("dicomdirtests/") + name);
    CHECK_THROWS_WITH_AS(load_volume(dicomdir), has(dicomdir + ": holds 13 series; pick one with --series UID: "),
                         VolumeError);
    CHECK_THROWS_WITH_AS(load_volume(dicomdir), has(std::string(kCt5nSeries) + " (CT, 5 slices, "), VolumeError);
    check_same_volume(load_volume(dicomdir, series(kCt5nSeries)), folder);
  }
}

TEST_CASE("DICOM: the series vrc refuses, each with one line naming the file") {
  const auto refused = [](const std::string& path, const std::string& phrase, const LoadLimits& limits = {}) {
    CAPTURE(path);
    CHECK_THROWS_WITH_AS(load_volume(path, limits), has(phrase), VolumeError);
  };
  SUBCASE("slices with a gap: CT2's first slice lies 202.5 mm below the other three") {
    const std::string dir = pydicom("dicomdirtests/77654033/CT2");
    refused(dir, dir + "/17136: is 202.5 mm from the slice before it (" + dir +
                     "/17106), the series' slices 1.25 mm apart: uneven slice spacing");
  }
  SUBCASE("slices of different orientations: MR700") {
    const std::string dir = pydicom("dicomdirtests/98892003/MR700");
    refused(dir, dir + "/4528: is not parallel to " + dir + "/4467");
  }
  SUBCASE("two series in one folder, unless --series picks one") {
    TempDir root;
    const std::string ct5n = pydicom("dicomdirtests/98892001/CT5N"), ct2n = pydicom("dicomdirtests/98892001/CT2N");
    copy_into(root.file("mixed"), {ct5n + "/2062", ct5n + "/2392", ct5n + "/2693", ct5n + "/3023", ct5n + "/3353",
                                   ct2n + "/6293", ct2n + "/6924"});
    refused(root.file("mixed"), root.file("mixed") + ": holds 2 series; pick one with --series UID: ");
    refused(root.file("mixed"), "(CT, 2 slices, 'Scout'); " + std::string(kCt5nSeries) + " (CT, 5 slices");
    CHECK(load_volume(root.file("mixed"), series(kCt5nSeries)).dims == std::array<std::int64_t, 3>{16, 16, 5});
    refused(root.file("mixed"), root.file("mixed") + ": has no series '1.2.3'; it has ", series("1.2.3"));
    refused(root.file("mixed/2062"),
            root.file("mixed/2062") + ": belongs to the series '" + kCt5nSeries + "', not to '1.2.3'", series("1.2.3"));
  }
  SUBCASE("one slice twice") {
    TempDir root;
    const std::string ct5n = pydicom("dicomdirtests/98892001/CT5N");
    copy_into(root.file("twice"), {ct5n + "/2062", ct5n + "/2392"});
    fs::copy_file(ct5n + "/2062", root.file("twice/2062-again"));
    refused(root.file("twice"), "2062-again: lies at the position of " + root.file("twice/2062"));
  }
  SUBCASE("a slice without pixel data, and one cut short inside it") {
    TempDir root;
    const std::string src = pydicom("dicomdirtests/98892001/CT5N/2062");
    std::vector<char> b = bytes_of(src);
    // The last element is PixelData: 12 bytes of tag, VR and length, then 512 bytes.
    write_bytes(root.file("none/2062"), b, b.size() - 524);
    refused(root.file("none"), root.file("none/2062") + ": has no pixel data (7FE0,0010)");
    write_bytes(root.file("short/2062"), b, b.size() - 100);
    refused(root.file("short"),
            root.file("short/2062") + ": is cut short: its elements need 3936 bytes, the file has 3836");
  }
  SUBCASE("pixel data GDCM cannot decode") {
    TempDir root;
    std::vector<char> b = bytes_of(pydicom("MR_small_jpeg_ls_lossless.dcm"));
    // Zeroes over the JPEG-LS frame header after the start-of-image marker.
    const std::string soi("\xff\xd8\xff", 3);
    const auto at = std::search(b.begin(), b.end(), soi.begin(), soi.end());
    REQUIRE(at != b.end());
    std::fill(at + 2, at + 40, '\0');
    write_bytes(root.file("j/MR.dcm"), b, b.size());
    refused(root.file("j/MR.dcm"), root.file("j/MR.dcm") +
                                       ": its pixel data cannot be decoded (transfer syntax "
                                       "1.2.840.10008.1.2.4.80");
  }
  SUBCASE("a transfer syntax GDCM does not know") {
    TempDir root;
    std::vector<char> b = bytes_of(pydicom("MR_small.dcm"));
    const std::string uid("1.2.840.10008.1.2.1\0", 20);  // explicit little-endian, in the meta group
    const auto at = std::search(b.begin(), b.end(), uid.begin(), uid.end());
    REQUIRE(at != b.end());
    at[18] = '9';
    write_bytes(root.file("ts/MR.dcm"), b, b.size());
    refused(root.file("ts/MR.dcm"), root.file("ts/MR.dcm") +
                                        ": transfer syntax '1.2.840.10008.1.2.9' is not one "
                                        "vrc (GDCM) can read");
  }
  SUBCASE("colour and multi-frame images") {
    TempDir root;
    copy_into(root.file("rgb"), {pydicom("SC_rgb_small_odd.dcm")});
    refused(root.file("rgb"), "SC_rgb_small_odd.dcm: is a colour image (PhotometricInterpretation 'RGB'");
    copy_into(root.file("frames"), {pydicom("SC_rgb_rle_2frame.dcm")});
    refused(root.file("frames"), "SC_rgb_rle_2frame.dcm: holds 2 frames: multi-frame DICOM is not supported");
  }
  SUBCASE("a folder with no DICOM image, and a DICOM file that is no image") {
    TempDir root;
    write_bytes(root.file("notes/README.txt"), {}, 0);
    refused(root.file("notes"), root.file("notes") + ": holds no DICOM images (subfolders are not searched");
    refused(pydicom("rtplan.dcm"), pydicom("rtplan.dcm") + ": is neither a DICOM image nor a DICOMDIR");
    refused(root.file("gone.dcm"), root.file("gone.dcm") + ": cannot open: no such file or folder");
  }
}

TEST_CASE("DICOM: damaged files end in a VolumeError naming them, never in a crash of the caller") {
  // Cut inside the file meta group: GDCM, as Debian builds it, asserts on this.
  TempDir root;
  const std::vector<char> mr = bytes_of(pydicom("MR_small.dcm"));
  write_bytes(root.file("cut/MR.dcm"), mr, 200);
  CHECK_THROWS_WITH_AS(load_volume(root.file("cut/MR.dcm")), has(root.file("cut/MR.dcm") + ": "), VolumeError);
  // Bytes overwritten and files cut short at random (seeded): a volume or a
  // VolumeError, each time, and this process still here. (Some take GDCM
  // seconds: it allocates what a damaged length says before it reads.)
  const char* sources[] = {"dicomdirtests/98892001/CT5N/2062",
                           "MR_small.dcm",
                           "MR_small_RLE.dcm",
                           "MR_small_jpeg_ls_lossless.dcm",
                           "MR_small_jp2klossless.dcm",
                           "MR_small_bigendian.dcm",
                           "MR_small_implicit.dcm",
                           "CT_small.dcm"};
  std::uint64_t state = 12345;
  const auto next = [&](std::uint64_t n) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (state >> 33) % n;
  };
  int loaded = 0, refused = 0;
  for (int i = 0; i < 100; ++i) {
    std::vector<char> b = bytes_of(pydicom(sources[next(std::size(sources))]));
    for (int edits = 1 + static_cast<int>(next(6)); edits > 0; --edits) {
      if (next(4) == 0) b.resize(next(b.size()) + 1);
      else b[next(b.size())] = static_cast<char>(next(256));
    }
    const std::string file = root.file(fmt::format("m{}/x.dcm", i));
    write_bytes(file, b, b.size());
    try {
      load_volume(file);
      ++loaded;
    } catch (const VolumeError& e) {
      CHECK_MESSAGE(std::string(e.what()).starts_with(file + ": "), e.what());
      ++refused;
    }
  }
  MESSAGE(loaded, " damaged files loaded, ", refused, " refused");
}

TEST_CASE("DICOM: every file of a series stays below the data root, through links too") {
  TempDir root, outside;
  const std::string ct5n = pydicom("dicomdirtests/98892001/CT5N");
  copy_into(root.file("ct"), {ct5n + "/2062", ct5n + "/2392", ct5n + "/2693", ct5n + "/3023"});
  copy_into(outside.file("x"), {ct5n + "/3353"});
  LoadLimits confined;
  confined.confine_to = root.path().string();
  CHECK(load_volume(root.file("ct"), confined).dims[2] == 4);
  fs::create_symlink(outside.file("x/3353"), root.file("ct/3353"));
  CHECK_THROWS_WITH_AS(load_volume(root.file("ct"), confined),
                       has(root.file("ct") + ": its file '" + root.file("ct/3353") + "' is outside the data root"),
                       VolumeError);
  CHECK(load_volume(root.file("ct")).dims[2] == 5);  // unconfined (vrc render), the link is followed
  // A DICOMDIR's images too: here its patient folder is a link out of the root.
  copy_into(root.file("dd"), {pydicom("dicomdirtests/DICOMDIR")});
  for (const char* patient : {"77654033", "98892003"})
    fs::copy(pydicom(std::string("dicomdirtests/") + patient), root.file(std::string("dd/") + patient),
             fs::copy_options::recursive);
  fs::create_symlink(pydicom("dicomdirtests/98892001"), root.file("dd/98892001"));
  confined.series = kCt5nSeries;
  CHECK_THROWS_WITH_AS(load_volume(root.file("dd/DICOMDIR"), confined), doctest::Contains("is outside the data root"),
                       VolumeError);
}

TEST_CASE("DICOM: the Modality picks the transfer function before the values do") {
  IntensityStats ct{0, 4000, 10, 3000, "CT"};  // a CT stored without its rescale: no value below -500
  CHECK(auto_transfer_function(ct).tf.name == "ct-bone");
  IntensityStats mr{-1000, 3000, 10, 2000, "MR"};  // an MRI with negative values (a subtraction, say)
  CHECK(auto_transfer_function(mr).tf.name == "mri-brain (auto)");
  mr.modality.clear();
  CHECK(auto_transfer_function(mr).tf.name == "ct-bone");  // the values alone say CT
}

namespace {
DicomSlice made_up(const std::string& file, glm::dvec3 position) {
  DicomSlice s;
  s.file = file;
  s.series_uid = "1.2";
  s.rows = 4;
  s.columns = 3;
  s.photometric = "MONOCHROME2";
  s.bits_allocated = s.bits_stored = 16;
  s.high_bit = 15;
  s.pixel_representation = 1;
  s.position = position;
  s.orientation = std::array<double, 6>{1, 0, 0, 0, 1, 0};
  s.pixel_spacing = glm::dvec2(0.5, 0.25);  // between rows, between columns
  return s;
}
}  // namespace

TEST_CASE("DICOM stacking: geometry from the positions, gantry tilt kept, rescales, and what breaks a stack") {
  SUBCASE("spacing between columns is x's, between rows y's, the step z's") {
    const DicomStack s = stack_series({made_up("b", {0, 0, 3}), made_up("a", {0, 0, 0}), made_up("c", {0, 0, 6})});
    CHECK(s.slices.front().file == "a");
    CHECK(s.slices.back().file == "c");
    CHECK(s.geometry.dims == std::array<std::int64_t, 3>{3, 4, 3});
    CHECK(s.geometry.spacing == glm::dvec3(0.25, 0.5, 3.0));
    CHECK(s.geometry.directions == glm::dmat3(1.0));
    CHECK(s.uniform_rescale);
  }
  SUBCASE("a tilted gantry: each slice shifted along the columns, the step is the slices' own") {
    const DicomStack s = stack_series({made_up("a", {0, 0, 0}), made_up("b", {0, 1, 2}), made_up("c", {0, 2, 4})});
    CHECK(s.geometry.spacing.z == doctest::Approx(std::sqrt(5.0)));
    CHECK(s.geometry.directions[2].y == doctest::Approx(1 / std::sqrt(5.0)));
    CHECK(s.geometry.directions[2].z == doctest::Approx(2 / std::sqrt(5.0)));
  }
  SUBCASE("one slice: its depth is SpacingBetweenSlices or SliceThickness") {
    DicomSlice one = made_up("a", {0, 0, 0});
    one.slice_gap = 1.25;
    CHECK(stack_series({one}).geometry.spacing.z == 1.25);
    one.slice_gap.reset();
    CHECK(stack_series({one}).geometry.spacing.z == 1.0);
  }
  SUBCASE("slices that differ in rescale become float32 values") {
    DicomSlice b = made_up("b", {0, 0, 1});
    b.slope = 2;
    const DicomStack s = stack_series({made_up("a", {0, 0, 0}), b});
    CHECK_FALSE(s.uniform_rescale);
    CHECK(s.geometry.type == ScalarType::Float32);
    CHECK(s.stored == ScalarType::Int16);
  }
  SUBCASE("refusals") {
    const auto refused = [](std::vector<DicomSlice> series, const std::string& phrase) {
      CHECK_THROWS_WITH_AS(stack_series(std::move(series)), has(phrase), VolumeError);
    };
    DicomSlice skew = made_up("s", {0, 0, 1});
    skew.orientation = std::array<double, 6>{1, 0, 0, 0.1, 1, 0};
    refused({skew},
            "s: ImageOrientationPatient's row (1, 0, 0) and column (0.1, 1, 0) directions are not perpendicular");
    DicomSlice small = made_up("b", {0, 0, 1});
    small.rows = 2;
    refused({made_up("a", {0, 0, 0}), small}, "b: is 3 x 2 pixels, a is 3 x 4");
    DicomSlice unplaced = made_up("u", {0, 0, 0});
    unplaced.position.reset();
    refused({unplaced}, "u: has no ImagePositionPatient (0020,0032)");
    refused({made_up("a", {0, 0, 0}), made_up("b", {0, 0, 1}), made_up("c", {0, 0, 2.5}), made_up("d", {0, 0, 3.5})},
            "c: is 1.5 mm from the slice before it (b), the series' slices 1 mm apart");
    // Steps of equal length, zig-zagging about the line through the first and last slice.
    refused({made_up("a", {0, 0, 0}), made_up("b", {0.1, 0, 1}), made_up("c", {0, 0, 2})},
            "b: is off the line the series' slices are stacked along");
    DicomSlice bits = made_up("h", {0, 0, 0});
    bits.bits_stored = 12;  // HighBit 15: the values sit in the high bits
    refused({bits}, "h: BitsStored 12 and HighBit 15 do not fit BitsAllocated 16");
  }
}
