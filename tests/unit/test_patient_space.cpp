// Patient space (common/volume/patient_space.h): one anatomy stored under each of
// the 48 signed permutations of axes, in NRRD (LPS and RAS), MetaImage and
// NIfTI-1 and NIfTI-2 (sform and qform), loads as the same LPS array and renders the same
// bytes.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <glm/gtc/quaternion.hpp>

#include "common/render/camera.h"
#include "common/render/frame_setup.h"
#include "common/render/render_image.h"
#include "common/render/transfer_function.h"
#include "common/volume/bricks.h"
#include "common/volume/patient_space.h"
#include "common/volume/volume_io.h"
#include "tests/support/volume_files.h"

using namespace vrc;
using namespace vrc::test;

namespace {

// A signed permutation: stored axis a runs along patient axis along[a], reversed if sign[a] < 0.
struct Axes {
  std::array<int, 3> along;
  std::array<int, 3> sign;
};

std::vector<Axes> all_signed_permutations() {
  std::vector<Axes> out;
  std::array<int, 3> p{0, 1, 2};
  do
    for (int s = 0; s < 8; ++s) out.push_back({p, {s & 1 ? -1 : 1, s & 2 ? -1 : 1, s & 4 ? -1 : 1}});
  while (std::next_permutation(p.begin(), p.end()));
  return out;
}

// The canonical anatomy (LPS axes) as a file would store it under `axes`:
// its dims, spacing, origin, direction columns (LPS) and values.
struct Stored {
  Sample sample;          // dims, spacing, origin and values in stored order
  glm::dmat3 directions;  // unit, LPS
};

Stored store(const Sample& canon, const Axes& axes) {
  Stored st;
  Sample& s = st.sample;
  s.type = canon.type;
  for (int a = 0; a < 3; ++a) {
    s.dims[a] = canon.dims[axes.along[a]];
    s.spacing[a] = canon.spacing[axes.along[a]];
    st.directions[a] = glm::dvec3(0.0);
    st.directions[a][axes.along[a]] = axes.sign[a];
  }
  s.origin = canon.origin;
  for (int a = 0; a < 3; ++a)
    if (axes.sign[a] < 0)
      s.origin[axes.along[a]] += canon.spacing[axes.along[a]] * static_cast<double>(canon.dims[axes.along[a]] - 1);
  s.values.resize(canon.values.size());
  std::array<std::int64_t, 3> i{};
  for (i[2] = 0; i[2] < s.dims[2]; ++i[2])
    for (i[1] = 0; i[1] < s.dims[1]; ++i[1])
      for (i[0] = 0; i[0] < s.dims[0]; ++i[0]) {
        std::array<std::int64_t, 3> c{};
        for (int a = 0; a < 3; ++a) c[axes.along[a]] = axes.sign[a] > 0 ? i[a] : s.dims[a] - 1 - i[a];
        s.values[static_cast<std::size_t>(i[0] + s.dims[0] * (i[1] + s.dims[1] * i[2]))] =
            canon.values[static_cast<std::size_t>(c[0] + canon.dims[0] * (c[1] + canon.dims[1] * c[2]))];
      }
  return st;
}

std::string vec(const glm::dvec3& v) { return fmt::format("({},{},{})", v.x, v.y, v.z); }

std::string write_nrrd_in(const TempDir& dir, const std::string& name, const Stored& st, bool ras) {
  const Sample& s = st.sample;
  const glm::dvec3 flip = ras ? glm::dvec3(-1, -1, 1) : glm::dvec3(1, 1, 1);
  std::string h = fmt::format("NRRD0004\ntype: short\ndimension: 3\nsizes: {} {} {}\nspace: {}\n", s.dims[0], s.dims[1],
                              s.dims[2], ras ? "right-anterior-superior" : "left-posterior-superior");
  h += fmt::format("space directions: {} {} {}\nspace origin: {}\nencoding: raw\nendian: little\n\n",
                   vec(flip * st.directions[0] * s.spacing[0]), vec(flip * st.directions[1] * s.spacing[1]),
                   vec(flip * st.directions[2] * s.spacing[2]), vec(flip * s.origin));
  const auto path = dir.file(name + ".nrrd");
  write_file(path, h, voxel_bytes(s, false));
  return path;
}

std::string write_metaimage_in(const TempDir& dir, const std::string& name, const Stored& st) {
  const Sample& s = st.sample;
  std::string m;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m += fmt::format("{}{}", a || b ? " " : "", st.directions[a][b]);
  const std::string h = fmt::format(
      "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = False\n"
      "TransformMatrix = {}\nOffset = {} {} {}\nElementSpacing = {} {} {}\nDimSize = {} {} {}\n"
      "ElementType = MET_SHORT\nElementDataFile = LOCAL\n",
      m, s.origin[0], s.origin[1], s.origin[2], s.spacing[0], s.spacing[1], s.spacing[2], s.dims[0], s.dims[1],
      s.dims[2]);
  const auto path = dir.file(name + ".mha");
  write_file(path, h, voxel_bytes(s, false));
  return path;
}

// NIfTI with the sform (qform_code 0) or the qform (sform_code 0); both in
// RAS; NIfTI-1, or the same fields as NIfTI-2.
std::string write_nifti_in(const TempDir& dir, const std::string& name, const Stored& st, bool qform,
                           bool nifti2 = false) {
  const Sample& s = st.sample;
  std::vector<std::byte> h = nifti_header(s, false);
  poke<std::int16_t>(h, 252, 0, false);
  const glm::dvec3 ras_origin = ras_to_lps(s.origin);  // its own inverse
  glm::dmat3 ras;                                      // unit directions in RAS
  for (int a = 0; a < 3; ++a) ras[a] = ras_to_lps(st.directions[a]);
  if (!qform) {
    poke<std::int16_t>(h, 254, 1, false);
    for (int row = 0; row < 3; ++row) {
      for (int a = 0; a < 3; ++a)
        poke(h, 280 + 16 * row + 4 * a, static_cast<float>(ras[a][row] * s.spacing[a]), false);
      poke(h, 280 + 16 * row + 12, static_cast<float>(ras_origin[row]), false);
    }
  } else {
    // A rotation and qfac: a reflection reverses the third axis.
    const double qfac = glm::determinant(ras) < 0 ? -1.0 : 1.0;
    glm::dmat3 rot = ras;
    rot[2] *= qfac;
    glm::dquat q = glm::quat_cast(rot);
    if (q.w < 0) q = -q;
    poke<std::int16_t>(h, 252, 1, false);
    poke(h, 76, static_cast<float>(qfac), false);
    poke(h, 256, static_cast<float>(q.x), false);
    poke(h, 260, static_cast<float>(q.y), false);
    poke(h, 264, static_cast<float>(q.z), false);
    for (int a = 0; a < 3; ++a) poke(h, 268 + 4 * a, static_cast<float>(ras_origin[a]), false);
  }
  return write_nifti(dir.file(name + ".nii"), nifti2 ? nifti2_from(h, false) : h, s, false, false);
}

// A 24x24 frame of v under an oblique orbit camera, every channel's bytes.
std::vector<PixelColor> picture(Volume v) {
  const BrickedVolume b = make_bricks(std::move(v), 4);
  OrbitSpec o;
  o.azimuth_deg = 30;
  o.elevation_deg = 20;
  const FrameSetup f(b.meta, load_transfer_function("ct-bone"), RenderSettings{}, orbit_camera(b.meta, o, 1.0), 24, 24);
  return render_image(f, b.bricks, 1).pixels;
}

}  // namespace

TEST_CASE("to_lps_axes: a reversed and swapped array becomes the LPS one, the origin moving to its new first voxel") {
  Volume v;
  v.dims = {2, 3, 1};
  v.type = ScalarType::UInt8;
  v.spacing = {0.5, 2.0, 1.0};
  v.origin = {10, 20, 30};
  // Index axis 0 runs posterior (+y), axis 1 towards the patient's right (-x).
  v.directions = glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
  for (std::uint8_t k = 0; k < 6; ++k) v.voxels.push_back(std::byte{k});  // value = i + 2 j
  to_lps_axes(v, "test");
  CHECK(v.dims == std::array<std::int64_t, 3>{3, 2, 1});
  CHECK(v.spacing == glm::dvec3(2.0, 0.5, 1.0));
  CHECK(v.origin == glm::dvec3(10 - 2 * 2.0, 20, 30));  // old j = 2 is the new x = 0
  CHECK(v.directions == glm::dmat3(1.0));
  // New (x, y) holds old (i = y, j = 2 - x).
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      CHECK(std::to_integer<int>(v.voxels[static_cast<std::size_t>(x + 3 * y)]) == y + 2 * (2 - x));
}

TEST_CASE("one anatomy under each of the 48 signed permutations of axes, in every format, loads and renders the same") {
  TempDir dir;
  Sample canon = make_sample(ScalarType::Int16);
  canon.dims = {6, 5, 4};
  canon.values.clear();
  for (std::int64_t i = 0; i < 6 * 5 * 4; ++i) canon.values.push_back(static_cast<double>(i * 37 % 101) * 30 - 500);
  const Volume want = [&] {
    Volume v;
    v.dims = canon.dims;
    v.type = canon.type;
    v.spacing = canon.spacing;
    v.origin = canon.origin;
    v.voxels = voxel_bytes(canon, std::endian::native == std::endian::big);
    return v;
  }();
  const std::vector<PixelColor> want_picture = picture(want);  // a copy: want stays
  int n = 0;
  for (const Axes& axes : all_signed_permutations()) {
    const Stored st = store(canon, axes);
    const std::string name = fmt::format("p{}", n++);
    for (const std::string& path :
         {write_nrrd_in(dir, name + "lps", st, false), write_nrrd_in(dir, name + "ras", st, true),
          write_metaimage_in(dir, name, st), write_nifti_in(dir, name + "s", st, false),
          write_nifti_in(dir, name + "q", st, true), write_nifti_in(dir, name + "s2", st, false, true),
          write_nifti_in(dir, name + "q2", st, true, true)}) {
      CAPTURE(path);
      CAPTURE(axes.along);
      CAPTURE(axes.sign);
      const Volume v = load_volume(path);
      CHECK(v.dims == want.dims);
      CHECK(v.spacing == want.spacing);
      CHECK(v.origin == want.origin);
      CHECK(v.directions == glm::dmat3(1.0));
      REQUIRE(v.voxels == want.voxels);
      const std::vector<PixelColor> got = picture(v);
      REQUIRE(got.size() == want_picture.size());
      CHECK(std::memcmp(got.data(), want_picture.data(), got.size() * sizeof(PixelColor)) == 0);
    }
  }
  CHECK(n == 48);
}

namespace {

// A 40^3 LPS volume of air (-1000) with one ball of bone (2000) around `at` (voxels).
Volume marker_at(glm::dvec3 at) {
  Volume v;
  v.dims = {40, 40, 40};
  v.type = ScalarType::Int16;
  v.voxels.resize(40 * 40 * 40 * sizeof(std::int16_t));
  auto* p = reinterpret_cast<std::int16_t*>(v.voxels.data());
  for (int z = 0; z < 40; ++z)
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) *p++ = glm::length(glm::dvec3(x, y, z) - at) < 4.0 ? 2000 : -1000;
  return v;
}

// The centre of the visible pixels of a 48x48 frame from `view`, as fractions of the width (left 0) and height (top 0).
glm::dvec2 seen_at(Volume v, const char* view) {
  const BrickedVolume b = make_bricks(std::move(v), 8);
  OrbitSpec o;
  REQUIRE(patient_view(view, o.azimuth_deg, o.elevation_deg));
  const FrameSetup f(b.meta, load_transfer_function("ct-bone"), RenderSettings{}, orbit_camera(b.meta, o, 1.0), 48, 48);
  const Image img = render_image(f, b.bricks, 1);
  glm::dvec2 sum(0.0);
  double n = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x)
      if (img.pixels[static_cast<std::size_t>(y * 48 + x)].a > 0.1f) {
        sum += glm::dvec2(x + 0.5, y + 0.5);
        n += 1;
      }
  REQUIRE(n > 0);
  return sum / (48.0 * n);
}

}  // namespace

TEST_CASE("--view: a marker on the patient's left, front or head appears where a radiologist expects it") {
  const glm::dvec3 left{34, 20, 20}, front{20, 6, 20}, head{20, 20, 34};  // LPS: +x left, -y anterior, +z superior
  // Facing the patient (anterior) their left is on the viewer's right; from behind, on the left.
  CHECK(seen_at(marker_at(left), "anterior").x > 0.6);
  CHECK(seen_at(marker_at(left), "posterior").x < 0.4);
  // From the patient's left side the front is on the viewer's left; from the right side, on the right.
  CHECK(seen_at(marker_at(front), "left").x < 0.4);
  CHECK(seen_at(marker_at(front), "right").x > 0.6);
  // The head is up from every side.
  for (const char* side : {"anterior", "posterior", "left", "right"}) {
    CAPTURE(side);
    CHECK(seen_at(marker_at(head), side).y < 0.4);
  }
  // From below (as axial images are read) the front is up and the patient's left on the viewer's right; from above, the
  // front is up and the left on the viewer's left.
  CHECK(seen_at(marker_at(front), "inferior").y < 0.4);
  CHECK(seen_at(marker_at(left), "inferior").x > 0.6);
  CHECK(seen_at(marker_at(front), "superior").y < 0.4);
  CHECK(seen_at(marker_at(left), "superior").x < 0.4);
  double az, el;
  CHECK_FALSE(patient_view("lateral", az, el));
}

namespace {
// A smooth anatomy in patient space (LPS mm): a Gaussian blob of 1000 in a background of 0.
double anatomy(const glm::dvec3& p) {
  const glm::dvec3 d = p - glm::dvec3(13.0, 11.0, 7.5);
  return 1000.0 * std::exp(-glm::dot(d, d) / (2.0 * 4.0 * 4.0));
}
}  // namespace

TEST_CASE("an oblique volume is resampled onto an axis-aligned grid: the same anatomy in its place, and its picture") {
  TempDir dir;
  // Slices turned 30 degrees about the superior axis, 1 mm voxels.
  const double c = std::cos(0.5235987755982988), s = std::sin(0.5235987755982988);
  const glm::dvec3 d0(c, s, 0), d1(-s, c, 0), d2(0, 0, 1), origin(6.0, -4.0, 0.0);
  const std::int64_t n0 = 24, n1 = 24, n2 = 16;
  std::vector<std::byte> raw;
  for (std::int64_t k = 0; k < n2; ++k)
    for (std::int64_t j = 0; j < n1; ++j)
      for (std::int64_t i = 0; i < n0; ++i)
        append(raw, static_cast<float>(anatomy(origin + d0 * double(i) + d1 * double(j) + d2 * double(k))), false);
  const std::string path = dir.file("oblique.nrrd");
  write_file(path,
             fmt::format("NRRD0004\ntype: float\ndimension: 3\nsizes: {} {} {}\nspace: left-posterior-superior\n"
                         "space directions: ({:.17g},{:.17g},0) ({:.17g},{:.17g},0) (0,0,1)\nspace origin: (6,-4,0)\n"
                         "encoding: raw\nendian: little\n\n",
                         n0, n1, n2, c, s, -s, c),
             raw);
  const Volume v = load_volume(path);
  CHECK(v.directions == glm::dmat3(1.0));
  CHECK(v.spacing == glm::dvec3(1.0));
  // The grid covers the turned box: x from 6 - 23 sin 30, y from -4.
  CHECK(v.origin.x == doctest::Approx(6.0 - 23 * s));
  CHECK(v.origin.y == doctest::Approx(-4.0));
  // Each new voxel holds the anatomy at its own patient position (within trilinear interpolation's error).
  double worst = 0;
  Volume direct = v;  // the anatomy sampled on the new grid itself: what the resampling stands for
  auto* out = reinterpret_cast<float*>(direct.voxels.data());
  for (std::int64_t z = 0; z < v.dims[2]; ++z)
    for (std::int64_t y = 0; y < v.dims[1]; ++y)
      for (std::int64_t x = 0; x < v.dims[0]; ++x) {
        const glm::dvec3 p = v.origin + glm::dvec3(x, y, z);
        const double want = anatomy(p);
        *out++ = static_cast<float>(want);
        const glm::dvec3 f(glm::dot(p - origin, d0), glm::dot(p - origin, d1), glm::dot(p - origin, d2));
        if (f.x >= 0 && f.y >= 0 && f.z >= 0 && f.x <= n0 - 1 && f.y <= n1 - 1 && f.z <= n2 - 1)
          worst = std::max(worst, std::abs(v.value_at(x, y, z) - want));
      }
  CHECK(worst < 40.0);  // of a peak of 1000
  // Rendered from the front, the resampled volume's picture is the directly sampled one's, nearly;
  // the stored array taken as axis-aligned (the rotation ignored) is not.
  const auto rmse = [](const std::vector<PixelColor>& a, const std::vector<PixelColor>& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i].r - b[i].r) * (a[i].r - b[i].r);
    return std::sqrt(sum / static_cast<double>(a.size()));
  };
  const auto front = [](Volume vol) {
    const BrickedVolume b = make_bricks(std::move(vol), 8);
    OrbitSpec o;
    o.fit = Box{glm::dvec3(0, -10, 0), glm::dvec3(30, 25, 16)};  // the same frame for all three
    TransferFunction tf;
    tf.color = {{0, glm::dvec3(1.0)}, {1000, glm::dvec3(1.0)}};
    tf.opacity = {{0, 0.0}, {1000, 0.3}};
    return render_image(FrameSetup(b.meta, tf, RenderSettings{}, orbit_camera(b.meta, o, 1.0), 32, 32), b.bricks, 1)
        .pixels;
  };
  Volume ignored;
  ignored.dims = {n0, n1, n2};
  ignored.type = ScalarType::Float32;
  ignored.origin = origin;
  ignored.voxels = raw;
  const auto resampled_picture = front(v), direct_picture = front(direct), ignored_picture = front(ignored);
  const double err = rmse(resampled_picture, direct_picture), wrong = rmse(ignored_picture, direct_picture);
  MESSAGE("RMSE against the direct sampling: resampled " << err << ", rotation ignored " << wrong);
  CHECK(err < 0.01);
  CHECK(wrong > 5 * err);
}
