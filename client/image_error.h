// How far an image is from a reference: over the R, G and B channels of every
// pixel (the colour over the background, as written to PNG), for the float
// output and for its 8-bit rounding.
#pragma once

#include "common/render/render_image.h"

namespace vrc::cli {

struct ErrorStats {
  double rmse = 0.0;
  double psnr = 0.0;  // dB against the range's peak; +inf when rmse is 0
  double max_abs = 0.0;
};

struct ImageError {
  ErrorStats linear;  // float output, peak 1
  ErrorStats eight;   // 8-bit output (to_8bit of both images), peak 255
};

// Throws std::invalid_argument if the sizes differ.
ImageError image_error(const Image& image, const Image& reference);

}  // namespace vrc::cli
