#include "image_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/image/image_write.h"

namespace vrc::cli {

namespace {

struct Accumulator {
  double sum_sq = 0.0, max_abs = 0.0;
  void add(double d) {
    sum_sq += d * d;
    max_abs = std::max(max_abs, std::abs(d));
  }
  ErrorStats finish(std::size_t n, double peak) const {
    ErrorStats e;
    e.rmse = n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0;
    e.psnr = e.rmse > 0.0 ? 20.0 * std::log10(peak / e.rmse) : std::numeric_limits<double>::infinity();
    e.max_abs = max_abs;
    return e;
  }
};

}  // namespace

ImageError image_error(const Image& image, const Image& reference) {
  if (image.width != reference.width || image.height != reference.height ||
      image.pixels.size() != reference.pixels.size())
    throw std::invalid_argument("image_error: the images differ in size");
  Accumulator linear, eight;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const PixelColor& a = image.pixels[i];
    const PixelColor& b = reference.pixels[i];
    for (const auto& [x, y] : {std::pair{a.r, b.r}, std::pair{a.g, b.g}, std::pair{a.b, b.b}}) {
      linear.add(static_cast<double>(x) - static_cast<double>(y));
      eight.add(static_cast<double>(to_8bit(x)) - static_cast<double>(to_8bit(y)));
    }
  }
  const std::size_t n = 3 * image.pixels.size();
  return {linear.finish(n, 1.0), eight.finish(n, 255.0)};
}

}  // namespace vrc::cli
