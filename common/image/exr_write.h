// EXR files (float RGBA) through the OpenImageIO module, opened on first use.
#pragma once

#include <string>

#include "common/render/render_image.h"

namespace vrc {

// Throws std::runtime_error naming where it looked unless the module loads:
// for a command to fail before its work rather than at the first EXR.
void require_exr_module();
// Throws std::runtime_error, also when the module cannot be found or opened.
void write_exr(const std::string& path, const Image& img);

}  // namespace vrc
