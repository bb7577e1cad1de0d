// DICOM series as vrc reads them: what one file's header says about its
// slice (dicom_file.h reads it), and the stacking of a series' slices into one
// volume's geometry (no I/O here, so tests drive it with made-up headers).
//
// DICOM's patient coordinates are LPS, vrc's own (patient_space.h). A slice's
// ImageOrientationPatient gives the directions of its rows (the column index
// grows along the first) and columns; PixelSpacing is (between rows, between
// columns). The slices are ordered by their ImagePositionPatient along the
// normal, and the slice spacing is taken from those positions, never from
// SliceThickness (which is the slab each slice averages, not the step).
#pragma once

#include <array>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/volume/volume.h"

namespace vrc {

struct DicomSlice {
  std::string file;
  std::string series_uid;   // (0020,000E)
  std::string modality;     // (0008,0060): CT, MR, ...
  std::string description;  // (0008,103E), for the list of series
  std::string transfer_syntax;
  int rows = 0, columns = 0;
  int samples_per_pixel = 1;
  std::string photometric;  // MONOCHROME2, ...
  int bits_allocated = 0, bits_stored = 0, high_bit = 0;
  int pixel_representation = 0;  // 1: signed
  int frames = 1;
  std::optional<glm::dvec3> position;                // ImagePositionPatient
  std::optional<std::array<double, 6>> orientation;  // ImageOrientationPatient
  std::optional<glm::dvec2> pixel_spacing;           // PixelSpacing: between rows, between columns
  std::optional<double> slice_gap;  // SpacingBetweenSlices, else SliceThickness: a one-slice series' depth
  double slope = 1, intercept = 0;  // RescaleSlope, RescaleIntercept
};

// The slices of one series, from all DICOM files found at `where`: those of
// the series `wanted`, or of the only series there is. Throws a VolumeError
// naming `where` and listing the series found when there are several and
// none is wanted, or the wanted one is not there.
std::vector<DicomSlice> pick_series(const std::string& where, const std::vector<DicomSlice>& slices,
                                    const std::string& wanted);

// How far slices may stray from a regular stack before vrc refuses the series:
// the spacing between neighbours from the mean spacing, and the slices'
// directions from one another (about 0.06 degrees).
inline constexpr double kSliceSpacingTolerance = 0.01;  // of the mean spacing
inline constexpr double kDirectionTolerance = 1e-3;     // difference of unit vectors

struct DicomStack {
  std::vector<DicomSlice> slices;         // in volume order: along the slices' normal
  Volume geometry;                        // dims, spacing, origin, directions, type, and the rescale if uniform
  ScalarType stored = ScalarType::UInt8;  // the files' values
  bool uniform_rescale = true;            // false: each slice's own slope and intercept apply (float32 voxels)
};

// Checks that the series is one regular stack of parallel, equal slices of
// grey values, and places it: a VolumeError naming the offending file
// otherwise. The voxels are left for the caller to read.
DicomStack stack_series(std::vector<DicomSlice> series);

}  // namespace vrc
