// The real data sets the project renders, as scripts/prepare-data lays them
// out under $VRC_DATA_DIR. Absent files fail the tests: CI prepares them.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>

#include "common/volume/volume_io.h"
#include "tests/support/data_files.h"

using namespace vrc;

using test::data_file;

TEST_CASE("real data: cranium CT, detached NRRD header over InVesalius' matrix.dat") {
  const Volume v = load_volume(data_file("cranium/cranium.nhdr"));
  CHECK(v.dims == std::array<std::int64_t, 3>{256, 256, 108});
  CHECK(v.type == ScalarType::Int16);
  CHECK(v.spacing.x == doctest::Approx(0.9570312));
  CHECK(v.spacing.y == doctest::Approx(0.9570312));
  CHECK(v.spacing.z == doctest::Approx(1.5));
  CHECK(v.origin == glm::dvec3(0.0));
  // The project's plist claims -1024..3033; the voxels themselves reach 2986.
  const auto range = v.value_range();
  CHECK(range[0] == -1024.0);
  CHECK(range[1] == 2986.0);
  CHECK(v.value_at(0, 0, 0) == -998.0);
}

TEST_CASE("real data: T1 MRI, NIfTI-1 .nii.gz from the ITK examples") {
  const Volume v = load_volume(data_file("mri/KmeansTest_T1UCharRaw.nii.gz"));
  // A coronal series: its sform (code 1) takes i to the patient's left (2 mm),
  // j to superior (2 mm) and k to anterior (3 mm), voxel (0,0,0) at RAS
  // (0, -254, 0). In LPS axes: 128 columns left, 62 slices back from
  // anterior, 128 rows up; the new voxel (0,0,0) is the last slice's, 183 mm
  // further anterior.
  CHECK(v.dims == std::array<std::int64_t, 3>{128, 62, 128});
  // Despite "UChar" in its name the header says DT_INT16 (bitpix 16), holding 0..255.
  CHECK(v.type == ScalarType::Int16);
  CHECK(v.spacing == glm::dvec3(2.0, 3.0, 2.0));
  CHECK(v.value_scale == 1.0);
  CHECK(v.value_offset == 0.0);
  CHECK(v.origin == glm::dvec3(0.0, 254.0 - 61 * 3.0, 0.0));
  CHECK(v.directions == glm::dmat3(1.0));
  const auto range = v.value_range();
  CHECK(range[0] == 0.0);
  CHECK(range[1] == 255.0);
}
