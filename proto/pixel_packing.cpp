#include "pixel_packing.h"

#include <lz4.h>
#include <zlib.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "common/config/cluster_config.h"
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

// The unpackers write `expected` bytes into `out`, which keeps its capacity
// (a caller that unpacks many results reuses one buffer); false if `in` is
// not of its packing or does not unpack to exactly that many bytes.
bool inflated(const std::vector<char>& in, std::size_t expected, std::vector<char>& out) {
  out.resize(expected);
  uLongf n = static_cast<uLongf>(expected);
  // Z_BUF_ERROR: the stream holds more than expected; Z_DATA_ERROR: not zlib.
  return uncompress(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(in.data()),
                    static_cast<uLong>(in.size())) == Z_OK &&
         n == expected;
}

// LZ4's block format counts in ints: what is packed must fit one (a
// result's colours are at most kMaxResultPixels of 16 bytes).
std::vector<char> lz4_packed(const std::vector<char>& in) {
  if (in.size() > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE)) throw std::length_error("too many bytes for LZ4");
  const int size = static_cast<int>(in.size());
  std::vector<char> out(static_cast<std::size_t>(LZ4_compressBound(size)));
  const int n = LZ4_compress_default(in.data(), out.data(), size, static_cast<int>(out.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

bool lz4_unpacked(const std::vector<char>& in, std::size_t expected, std::vector<char>& out) {
  constexpr std::size_t kMax = std::numeric_limits<int>::max();
  if (expected > kMax || in.size() > kMax) return false;
  out.resize(expected);
  // Negative for input that is not LZ4 or would write past `expected` bytes.
  const int n = LZ4_decompress_safe(in.data(), out.data(), static_cast<int>(in.size()), static_cast<int>(expected));
  return n >= 0 && static_cast<std::size_t>(n) == expected;
}

// Unpacks packed colours and weights into colors_out and weights_out.
std::string unpack_into(const std::vector<char>& colors, const std::vector<char>& weights, std::uint8_t packing,
                        std::size_t color_bytes, std::size_t weight_bytes, std::vector<char>& colors_out,
                        std::vector<char>& weights_out) {
  bool ok = false;
  if (packing == kDeflated)
    ok = inflated(colors, color_bytes, colors_out) && inflated(weights, weight_bytes, weights_out);
  else if (packing == kLz4)
    ok = lz4_unpacked(colors, color_bytes, colors_out) && lz4_unpacked(weights, weight_bytes, weights_out);
  else return "unknown packing " + std::to_string(packing);
  if (!ok)
    return std::string(packing_name(packing)) + " colours or weights that do not unpack to the bytes their pixels take";
  return {};
}

}  // namespace

void pack_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing, std::uint8_t how) {
  if (how == kDeflated) {
    colors = deflated(colors);
    weights = deflated(weights);
  } else if (how == kLz4) {
    colors = lz4_packed(colors);
    weights = lz4_packed(weights);
  } else {
    how = kPlain;
  }
  packing = how;
}

std::string unpack_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing,
                          std::size_t color_bytes, std::size_t weight_bytes) {
  if (packing == kPlain) return {};
  std::vector<char> c, w;
  if (std::string err = unpack_into(colors, weights, packing, color_bytes, weight_bytes, c, w); !err.empty())
    return err;
  colors = std::move(c);
  weights = std::move(w);
  packing = kPlain;
  return {};
}

namespace {
bool claims_fit(const ComputationResult& r, std::uint64_t image_pixels) {
  return pixel_count(r.ranges) <= image_pixels && valid_weight_bytes(r.weight_bytes);
}
constexpr const char* kClaimsTooMuch = "more pixels than the image, or weights that are not 2 or 4 bytes";
}  // namespace

std::string unpack_result(const ComputationResult& r, ComputationResult& out, std::uint64_t image_pixels,
                          std::size_t bpp) {
  if (!claims_fit(r, image_pixels)) return kClaimsTooMuch;
  if (r.packing == kPlain) {
    out = r;
    return {};
  }
  const std::uint64_t pixels = pixel_count(r.ranges);
  std::vector<char> colors = std::move(out.colors), weights = std::move(out.weights);  // for their capacity
  if (std::string err =
          unpack_into(r.colors, r.weights, r.packing, pixels * bpp, pixels * r.weight_bytes, colors, weights);
      !err.empty())
    return err;
  out = {r.job, r.frame, r.from, r.ranges, std::move(colors), r.weight_bytes, std::move(weights), r.issue, kPlain};
  return {};
}

std::string unpack_result(ComputationResult& r, std::uint64_t image_pixels, std::size_t bpp) {
  if (r.packing == kPlain) return claims_fit(r, image_pixels) ? std::string() : kClaimsTooMuch;
  ComputationResult out;
  std::string err = unpack_result(r, out, image_pixels, bpp);
  if (err.empty()) r = std::move(out);
  return err;
}

}  // namespace vrc::proto
