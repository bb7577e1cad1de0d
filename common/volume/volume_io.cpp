#include "common/volume/volume_io.h"

#include <cstdio>

#include "common/volume/dicom.h"
#include "common/volume/patient_space.h"
#include "common/volume/text_header.h"
#include "common/volume/volume_checks.h"
#include "common/volume/volume_formats.h"

namespace vrc {

namespace {
// Every volume reaches the renderer with its axes along +L, +P, +S; an
// oblique one resampled, which stderr is told (the picture is interpolated once more).
Volume in_lps_axes(Volume v, const std::string& path, const LoadLimits& limits) {
  const glm::dmat3 directions = unit_directions(path, v.directions);
  if (to_lps_axes(v, path, limits.max_voxel_bytes))
    std::fprintf(stderr,
                 "%s: oblique directions (%g,%g,%g) (%g,%g,%g) (%g,%g,%g) in LPS: resampled onto an "
                 "axis-aligned grid of %lld x %lld x %lld voxels of %g x %g x %g mm\n",
                 path.c_str(), directions[0].x, directions[0].y, directions[0].z, directions[1].x, directions[1].y,
                 directions[1].z, directions[2].x, directions[2].y, directions[2].z, static_cast<long long>(v.dims[0]),
                 static_cast<long long>(v.dims[1]), static_cast<long long>(v.dims[2]), v.spacing.x, v.spacing.y,
                 v.spacing.z);
  return v;
}
}  // namespace

Volume load_volume(const std::string& path, const LoadLimits& limits) {
  if (const VolumeFormat* f = volume_format_of(path)) return in_lps_axes(f->load(path, limits), path, limits);
  if (is_dicom_input(path)) return in_lps_axes(load_dicom(path, limits), path, limits);
  fail(path, "unknown volume format; vrc reads " + volume_suffix_list() +
                 " and DICOM (a folder of slices, a DICOMDIR, .dcm files); headerless raw data needs --raw-dims and "
                 "the other --raw-* options");
}

}  // namespace vrc
