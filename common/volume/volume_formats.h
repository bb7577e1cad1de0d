// The volume formats vrc tells by their file names, one row each.
// load_volume() dispatches by this table, and `vrc render --help`, the error
// for a name no row has, the volume fuzzer's file names and its seeds read
// it: a new format is a row here, its loader's file and its test. DICOM is
// told by content (a folder, a DICOMDIR, files marked "DICM"; dicom.h), raw
// data by the --raw-* flags: neither has a row.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/volume/volume_io.h"

namespace vrc {

struct VolumeFormat {
  std::string_view name;
  std::array<std::string_view, 2> suffixes;                           // lower case; "" where a format has one
  Volume (*load)(const std::string& path, const LoadLimits& limits);  // in the file's axes
};

extern const std::array<VolumeFormat, 3> kVolumeFormats;

// The row whose suffix ends `path` (case-insensitively), or none.
const VolumeFormat* volume_format_of(const std::string& path);
// Every suffix, in the table's order (the fuzzer picks its file's name by index).
std::vector<std::string_view> volume_suffixes();
// ".nrrd .nhdr .mhd .mha .nii .nii.gz"
std::string volume_suffix_list();

}  // namespace vrc
