#include "common/volume/dicom_slice.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <map>

#include "common/volume/volume_checks.h"

namespace vrc {

namespace {

std::string vec(const glm::dvec3& v) { return fmt::format("({:g}, {:g}, {:g})", v.x, v.y, v.z); }

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// A slice's row and column directions, of unit length and perpendicular.
struct Axes {
  glm::dvec3 row, column;
};
Axes axes_of(const DicomSlice& s) {
  const auto& o = *s.orientation;
  const glm::dvec3 row{o[0], o[1], o[2]}, column{o[3], o[4], o[5]};
  if (!finite(row) || !finite(column) || glm::length(row) < 0.5 || glm::length(column) < 0.5)
    fail(s.file, fmt::format("ImageOrientationPatient {} {} is not two directions", vec(row), vec(column)));
  Axes a{glm::normalize(row), glm::normalize(column)};
  if (std::abs(glm::dot(a.row, a.column)) > kDirectionTolerance)
    fail(s.file, fmt::format("ImageOrientationPatient's row {} and column {} directions are not perpendicular",
                             vec(row), vec(column)));
  return a;
}

ScalarType type_of(const DicomSlice& s) {
  const bool sign = s.pixel_representation == 1;
  switch (s.bits_allocated) {
    case 8:
      return sign ? ScalarType::Int8 : ScalarType::UInt8;
    case 16:
      return sign ? ScalarType::Int16 : ScalarType::UInt16;
    default:
      return sign ? ScalarType::Int32 : ScalarType::UInt32;
  }
}

// What one slice must be on its own to become part of a volume.
void check_slice(const DicomSlice& s) {
  if (s.frames != 1)
    fail(s.file, fmt::format("holds {} frames: multi-frame DICOM is not supported, only series of single-frame "
                             "slices",
                             s.frames));
  if (s.samples_per_pixel != 1 || (s.photometric != "MONOCHROME1" && s.photometric != "MONOCHROME2"))
    fail(s.file, fmt::format("is a colour image (PhotometricInterpretation {}, {} samples per pixel): vrc renders "
                             "grey values only",
                             quote(s.photometric), s.samples_per_pixel));
  if (s.rows <= 0 || s.columns <= 0) fail(s.file, fmt::format("has {} rows and {} columns", s.rows, s.columns));
  if (s.bits_allocated != 8 && s.bits_allocated != 16 && s.bits_allocated != 32)
    fail(s.file, fmt::format("BitsAllocated {} is not supported (8, 16 or 32)", s.bits_allocated));
  if (s.bits_stored < 1 || s.bits_stored > s.bits_allocated || s.high_bit != s.bits_stored - 1)
    fail(s.file, fmt::format("BitsStored {} and HighBit {} do not fit BitsAllocated {} (vrc reads the low bits)",
                             s.bits_stored, s.high_bit, s.bits_allocated));
  if (s.pixel_representation != 0 && s.pixel_representation != 1)
    fail(s.file, fmt::format("PixelRepresentation {} is neither 0 nor 1", s.pixel_representation));
  if (!s.position) fail(s.file, "has no ImagePositionPatient (0020,0032): not a slice placed in the patient");
  if (!finite(*s.position)) fail(s.file, fmt::format("ImagePositionPatient {} is not finite", vec(*s.position)));
  if (!s.orientation) fail(s.file, "has no ImageOrientationPatient (0020,0037): not a slice placed in the patient");
  if (!s.pixel_spacing) fail(s.file, "has no PixelSpacing (0028,0030)");
  const glm::dvec2 p = *s.pixel_spacing;
  if (!(std::isfinite(p.x) && std::isfinite(p.y) && p.x > 0 && p.y > 0))
    fail(s.file, fmt::format("PixelSpacing ({:g}, {:g}) is not two positive sizes", p.x, p.y));
  if (!std::isfinite(s.slope) || s.slope == 0 || !std::isfinite(s.intercept))
    fail(s.file, fmt::format("RescaleSlope {:g} and RescaleIntercept {:g} do not map values", s.slope, s.intercept));
}

// What every slice must share with the first.
void check_alike(const DicomSlice& s, const Axes& a, const DicomSlice& first, const Axes& first_axes) {
  if (s.rows != first.rows || s.columns != first.columns)
    fail(s.file, fmt::format("is {} x {} pixels, {} is {} x {}: not one series of equal slices", s.columns, s.rows,
                             first.file, first.columns, first.rows));
  if (s.bits_allocated != first.bits_allocated || s.pixel_representation != first.pixel_representation)
    fail(s.file, fmt::format("stores {}-bit {} values, {} {}-bit {}", s.bits_allocated,
                             s.pixel_representation ? "signed" : "unsigned", first.file, first.bits_allocated,
                             first.pixel_representation ? "signed" : "unsigned"));
  const glm::dvec2 d = glm::abs(*s.pixel_spacing - *first.pixel_spacing);
  if (std::max(d.x / first.pixel_spacing->x, d.y / first.pixel_spacing->y) > kSliceSpacingTolerance)
    fail(s.file, fmt::format("has PixelSpacing ({:g}, {:g}), {} ({:g}, {:g})", s.pixel_spacing->x, s.pixel_spacing->y,
                             first.file, first.pixel_spacing->x, first.pixel_spacing->y));
  if (glm::length(a.row - first_axes.row) > kDirectionTolerance ||
      glm::length(a.column - first_axes.column) > kDirectionTolerance)
    fail(s.file, fmt::format("is not parallel to {}: its rows run along {} and columns along {}, there {} and {} "
                             "(a localizer, or slices of several orientations in one series)",
                             first.file, vec(a.row), vec(a.column), vec(first_axes.row), vec(first_axes.column)));
}

}  // namespace

std::vector<DicomSlice> pick_series(const std::string& where, const std::vector<DicomSlice>& slices,
                                    const std::string& wanted) {
  std::map<std::string, std::vector<DicomSlice>> by_uid;
  for (const DicomSlice& s : slices) by_uid[s.series_uid].push_back(s);
  if (by_uid.empty()) fail(where, "holds no DICOM images");
  if (!wanted.empty()) {
    if (auto it = by_uid.find(wanted); it != by_uid.end()) return it->second;
  } else if (by_uid.size() == 1) {
    return by_uid.begin()->second;
  }
  std::string list;
  for (const auto& [uid, series] : by_uid)
    list += fmt::format("{}{} ({}, {} slice{}{})", list.empty() ? "" : "; ", uid.empty() ? "(none)" : uid,
                        series.front().modality.empty() ? "no modality" : series.front().modality, series.size(),
                        series.size() == 1 ? "" : "s",
                        series.front().description.empty() ? "" : ", " + quote(series.front().description));
  if (!wanted.empty()) fail(where, fmt::format("has no series {}; it has {}", quote(wanted), list));
  fail(where, fmt::format("holds {} series; pick one with --series UID: {}", by_uid.size(), list));
}

DicomStack stack_series(std::vector<DicomSlice> series) {
  for (const DicomSlice& s : series) check_slice(s);
  const Axes first_axes = axes_of(series.front());
  for (const DicomSlice& s : series) check_alike(s, axes_of(s), series.front(), first_axes);

  const glm::dvec3 normal = glm::cross(first_axes.row, first_axes.column);
  const auto along = [&](const DicomSlice& s) { return glm::dot(*s.position, normal); };
  std::stable_sort(series.begin(), series.end(), [&](const DicomSlice& a, const DicomSlice& b) {
    return along(a) < along(b) || (along(a) == along(b) && a.file < b.file);
  });

  DicomStack out;
  const DicomSlice& first = series.front();
  glm::dvec3 step = normal;
  double depth = first.slice_gap.value_or(1.0);
  const std::size_t n = series.size();
  if (n > 1) {
    const glm::dvec3 mean = (*series.back().position - *first.position) / static_cast<double>(n - 1);
    depth = glm::length(mean);
    // Gaps are measured against the typical step, which one gap does not move.
    std::vector<double> steps;
    for (std::size_t k = 1; k < n; ++k) steps.push_back(glm::length(*series[k].position - *series[k - 1].position));
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double typical = sorted[sorted.size() / 2];
    // Repeats first, then gaps, then drift: each names what is wrong, not a symptom of it.
    for (std::size_t k = 1; k < n; ++k)
      if (!(glm::dot(*series[k].position - *series[k - 1].position, normal) > kSliceSpacingTolerance * typical))
        fail(series[k].file, fmt::format("lies at the position of {} ({}): two slices in one place (a repeated "
                                         "slice, or two acquisitions in one series)",
                                         series[k - 1].file, vec(*series[k].position)));
    for (std::size_t k = 1; k < n; ++k)
      if (std::abs(steps[k - 1] - typical) > kSliceSpacingTolerance * typical)
        fail(series[k].file, fmt::format("is {:g} mm from the slice before it ({}), the series' slices {:g} mm "
                                         "apart: uneven slice spacing (a gap or a missing slice), which vrc does "
                                         "not resample",
                                         steps[k - 1], series[k - 1].file, typical));
    for (std::size_t k = 1; k < n; ++k) {
      const glm::dvec3 d = *series[k].position - *series[k - 1].position;
      if (glm::length(d - mean) > kSliceSpacingTolerance * depth)
        fail(series[k].file, fmt::format("is off the line the series' slices are stacked along: {} from the slice "
                                         "before it ({}), {} on average",
                                         vec(d), series[k - 1].file, vec(mean)));
    }
    step = mean / depth;
  }
  if (!(std::isfinite(depth) && depth > 0)) fail(first.file, fmt::format("gives a slice spacing of {:g} mm", depth));

  Volume& v = out.geometry;
  v.dims = {first.columns, first.rows, static_cast<std::int64_t>(n)};
  v.spacing = {first.pixel_spacing->y, first.pixel_spacing->x, depth};
  v.origin = *first.position;
  v.directions = glm::dmat3(first_axes.row, first_axes.column, step);
  v.type = out.stored = type_of(first);
  for (const DicomSlice& s : series)
    out.uniform_rescale = out.uniform_rescale && s.slope == first.slope && s.intercept == first.intercept;
  if (out.uniform_rescale) {
    v.value_scale = first.slope;
    v.value_offset = first.intercept;
  } else {
    v.type = ScalarType::Float32;
  }
  out.slices = std::move(series);
  return out;
}

}  // namespace vrc
