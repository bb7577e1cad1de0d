// Patient space: where a volume's voxels lie in the patient.
//
// vrc works in LPS, DICOM's patient coordinates: +x towards the patient's
// left, +y posterior, +z superior, in mm. A loader reads the file's geometry
// in full into Volume::directions (the unit vector of each index axis, in
// LPS) and Volume::origin (voxel (0,0,0), in LPS), converting from the file's
// own space (NIfTI and NRRD's right-anterior-superior: x and y negated).
// Before anything renders, to_lps_axes() turns the voxel array so that its
// index axes run along +L, +P and +S: an exact reordering, so one anatomy
// stored under any of the 48 signed permutations of axes becomes the same
// array, the same bricks and the same picture. Directions that are not a
// signed permutation (oblique slices) are resampled onto an axis-aligned
// grid instead (each patient axis at the spacings of the index axes along
// it): the anatomy in its place, at the price of one trilinear
// interpolation of the stored values.
#pragma once

#include <glm/mat3x3.hpp>
#include <string>

#include "common/volume/volume.h"
#include "common/volume/volume_checks.h"

namespace vrc {

// Columns of `directions` scaled to unit length; a VolumeError naming `path`
// if one is zero, not finite, or the three are not independent.
glm::dmat3 unit_directions(const std::string& path, const glm::dmat3& directions);

// RAS (NIfTI, NRRD right-anterior-superior) to LPS: x and y negated.
glm::dvec3 ras_to_lps(const glm::dvec3& p);

// Reorders v's voxels, dims, spacing and origin so that its directions
// become the identity; true if that took resampling (oblique directions),
// whose grid must fit `max_bytes` (else a VolumeError naming `path`).
bool to_lps_axes(Volume& v, const std::string& path, std::uint64_t max_bytes = kMaxVolumeBytes);

}  // namespace vrc
