#include "volume_io.h"

#include "patient_space.h"
#include "text_header.h"
#include "volume_checks.h"

namespace vrc {

namespace {
// Every volume reaches the renderer with its axes along +L, +P, +S.
Volume in_lps_axes(Volume v, const std::string& path) {
  to_lps_axes(v, path);
  return v;
}
}  // namespace

Volume load_volume(const std::string& path, const LoadLimits& limits) {
  const std::string name = lower(path);
  if (name.ends_with(".nrrd") || name.ends_with(".nhdr")) return in_lps_axes(load_nrrd(path, limits), path);
  if (name.ends_with(".mhd") || name.ends_with(".mha")) return in_lps_axes(load_metaimage(path, limits), path);
  if (name.ends_with(".nii") || name.ends_with(".nii.gz")) return in_lps_axes(load_nifti(path, limits), path);
  fail(path,
       "unknown volume format; supported extensions are .nrrd .nhdr .mhd .mha .nii .nii.gz "
       "(headerless raw data needs --raw-dims and the other --raw-* options)");
}

}  // namespace vrc
