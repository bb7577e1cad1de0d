// Volume loaders. Each throws VolumeError with one line naming the file and
// the problem; none trusts a header's sizes before checking them against the
// data it actually has.
#pragma once

#include <string>

#include "common/volume/volume.h"
#include "common/volume/volume_checks.h"

namespace vrc {

// What a loader may read: at most max_voxel_bytes of voxels (a header asking
// for more fails before anything is allocated) and, when confine_to is set,
// only files below that folder, the data file a header names and every file
// of a DICOM series included.
struct LoadLimits {
  std::uint64_t max_voxel_bytes = kMaxVolumeBytes;
  std::string confine_to;
  std::string series;  // DICOM: the SeriesInstanceUID to read where the input holds several
};

// Headerless raw files need their geometry from the command line.
struct RawSpec {
  std::array<std::int64_t, 3> dims{0, 0, 0};
  ScalarType type = ScalarType::UInt8;
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  glm::dvec3 origin{0.0, 0.0, 0.0};
  bool big_endian = false;
  std::size_t header_bytes = 0;  // bytes to skip at the start
};

// Picks the loader by the file's suffix (volume_formats.h), else DICOM
// (dicom.h) for a folder, a DICOMDIR, .dcm files and files marked "DICM".
Volume load_volume(const std::string& path, const LoadLimits& limits = {});
Volume load_nrrd(const std::string& path, const LoadLimits& limits = {});
Volume load_metaimage(const std::string& path, const LoadLimits& limits = {});
Volume load_nifti(const std::string& path, const LoadLimits& limits = {});
Volume load_raw(const std::string& path, const RawSpec& spec);

}  // namespace vrc
