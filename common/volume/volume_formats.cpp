#include "common/volume/volume_formats.h"

#include "common/volume/text_header.h"

namespace vrc {

const std::array<VolumeFormat, 3> kVolumeFormats{{
    {"NRRD", {".nrrd", ".nhdr"}, &load_nrrd},
    {"MetaImage", {".mhd", ".mha"}, &load_metaimage},
    {"NIfTI", {".nii", ".nii.gz"}, &load_nifti},
}};

const VolumeFormat* volume_format_of(const std::string& path) {
  const std::string name = lower(path);
  for (const VolumeFormat& f : kVolumeFormats)
    for (std::string_view s : f.suffixes)
      if (!s.empty() && name.ends_with(s)) return &f;
  return nullptr;
}

std::vector<std::string_view> volume_suffixes() {
  std::vector<std::string_view> out;
  for (const VolumeFormat& f : kVolumeFormats)
    for (std::string_view s : f.suffixes)
      if (!s.empty()) out.push_back(s);
  return out;
}

std::string volume_suffix_list() {
  std::string out;
  for (std::string_view s : volume_suffixes()) out += (out.empty() ? "" : " ") + std::string(s);
  return out;
}

}  // namespace vrc
