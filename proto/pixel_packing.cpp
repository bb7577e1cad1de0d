#include "pixel_packing.h"

#include <zlib.h>

#include "pixel_weights.h"

namespace vrc::proto {

namespace {

std::vector<char> deflated(const std::vector<char>& in) {
  uLongf n = compressBound(static_cast<uLong>(in.size()));
  std::vector<char> out(n);
  compress2(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(in.data()),
            static_cast<uLong>(in.size()), 1);
  out.resize(n);
  return out;
}

bool inflated(std::vector<char>& bytes, std::size_t expected) {
  std::vector<char> out(expected);
  uLongf n = static_cast<uLongf>(expected);
  // Z_BUF_ERROR: the stream holds more than expected; Z_DATA_ERROR: not zlib.
  if (uncompress(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(bytes.data()),
                 static_cast<uLong>(bytes.size())) != Z_OK ||
      n != expected)
    return false;
  bytes = std::move(out);
  return true;
}

}  // namespace

void deflate_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing) {
  colors = deflated(colors);
  weights = deflated(weights);
  packing = kDeflated;
}

std::string inflate_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing,
                           std::size_t color_bytes, std::size_t weight_bytes) {
  if (packing == kPlain) return {};
  if (packing != kDeflated) return "unknown packing " + std::to_string(packing);
  if (!inflated(colors, color_bytes) || !inflated(weights, weight_bytes))
    return "deflated colours or weights that do not inflate to the bytes their pixels take";
  packing = kPlain;
  return {};
}

std::string inflate_result(ComputationResult& r, std::uint64_t image_pixels, std::size_t bpp) {
  const std::uint64_t pixels = pixel_count(r.ranges);
  if (pixels > image_pixels || !valid_weight_bytes(r.weight_bytes))
    return "more pixels than the image, or weights that are not 2 or 4 bytes";
  return inflate_pixels(r, pixels * bpp, pixels * r.weight_bytes);
}

}  // namespace vrc::proto
