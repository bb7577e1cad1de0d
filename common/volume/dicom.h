// DICOM series behind the loader interface (volume_io.h): a folder of slices,
// a DICOMDIR, or one file of a series (its folder is read for the rest).
// The slices are stacked by dicom_slice.h's rules and decoded by GDCM
// (dicom_file.h), every file confined to the data root like a NRRD's data file.
// GDCM runs in a child process (isolated_call.h): on a file that makes it
// abort, the load fails with a message naming the file, and the caller lives.
#pragma once

#include <string>

#include "common/volume/volume.h"
#include "common/volume/volume_io.h"

namespace vrc {

// True for what load_volume() hands to load_dicom(): a folder, a file named
// DICOMDIR, a .dcm/.dicom/.ima file, or a file with DICOM's "DICM" at byte 128.
bool is_dicom_input(const std::string& path);

// limits.series picks one series when the input holds several.
Volume load_dicom(const std::string& path, const LoadLimits& limits = {});

}  // namespace vrc
