// One DICOM file, through GDCM: the header of its slice, its pixels, and the
// images a DICOMDIR lists. dicom_file.cpp is the only source that includes
// GDCM's headers (they are large, and GDCM's own readers assert on some
// malformed files, so vrc uses its parser and codecs only).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "common/volume/dicom_slice.h"

namespace vrc {

// The file's slice header; nullopt if it is DICOM but no image (no Rows: a
// report, an RT plan, a DICOMDIR). A VolumeError naming the file if it
// cannot be parsed as DICOM.
std::optional<DicomSlice> read_dicom_header(const std::string& file);

// The slice's stored values, host byte order, BitsAllocated wide, rows x
// columns of them. A VolumeError naming the file when the pixel data is
// missing, short, or in a transfer syntax GDCM cannot decode.
std::vector<std::byte> read_dicom_pixels(const DicomSlice& slice);

// The files a DICOMDIR lists as images, as paths relative to its folder
// ('/'-separated), in its order.
std::vector<std::string> dicomdir_images(const std::string& dicomdir);

}  // namespace vrc
