#include "volume_io.h"

#include "text_header.h"
#include "volume_checks.h"

namespace vrc {

Volume load_volume(const std::string& path, const LoadLimits& limits) {
  const std::string name = lower(path);
  if (name.ends_with(".nrrd") || name.ends_with(".nhdr")) return load_nrrd(path, limits);
  if (name.ends_with(".mhd") || name.ends_with(".mha")) return load_metaimage(path, limits);
  if (name.ends_with(".nii") || name.ends_with(".nii.gz")) return load_nifti(path, limits);
  fail(path,
       "unknown volume format; supported extensions are .nrrd .nhdr .mhd .mha .nii .nii.gz "
       "(headerless raw data needs --raw-dims and the other --raw-* options)");
}

}  // namespace vrc
