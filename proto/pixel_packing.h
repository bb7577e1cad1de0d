// Pixels packed for the wire: a result's colours and weights, and the
// volume's block tables. Rendered frames' background and their weights'
// runs of equal cost pack well: on the sample CT at 2048 x 2048 a frame's
// results are 21.0 MB plain and 3.3 MB packed by LZ4 (bench/scale); zlib at
// level 1 packs them a fifth tighter than LZ4 but 15 to 30 times slower
// both ways (here LZ4 packed at 1.4 GB/s and unpacked at 6.1 GB/s, zlib
// 70-93 and 175-224 MB/s). LZ4 suits a fast link, where the master would
// otherwise spend more time inflating than the link saves; deflate a slow
// one (at 100 Mbit/s a 256 x 256 RGB frame's results alone take 26 ms of
// the master's link). Unpacking checks the exact size the message
// promises, so a lying peer cannot make the receiver allocate more than a
// plain message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/config/cluster_defaults.h"
#include "messages.h"

namespace vrc::proto {

// ComputationResult::packing, VolumeMetaMsg::packing, JobSetup::result_packing
inline constexpr std::uint8_t kPlain = static_cast<std::uint8_t>(PixelPacking::Plain),
                              kDeflated = static_cast<std::uint8_t>(PixelPacking::Deflate),
                              kLz4 = static_cast<std::uint8_t>(PixelPacking::Lz4);
inline bool valid_packing(std::uint8_t p) { return p <= kLz4; }

// Packs `colors` and `weights` in place by `how` (kPlain leaves them), and
// sets `packing` to it.
void pack_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing, std::uint8_t how);
inline void deflate_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing) {
  pack_pixels(colors, weights, packing, kDeflated);
}
// Unpacks them back to `color_bytes` and `weight_bytes` bytes; an error text
// if they are not exactly that, or not of their packing. Plain ones are left alone.
std::string unpack_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing,
                          std::size_t color_bytes, std::size_t weight_bytes);

// A result's colours and weights unpacked to what its ranges hold in an
// image of `image_pixels` pixels of `bpp` bytes: an error text if it claims
// more pixels than the image, weights of another width, or does not unpack
// to exactly that. Plain ones are left alone.
std::string unpack_result(ComputationResult& r, std::uint64_t image_pixels, std::size_t bpp);
// The same into `out` (a plain copy of `r`), whose buffers keep their
// capacity: the master unpacks every result it takes into one.
std::string unpack_result(const ComputationResult& r, ComputationResult& out, std::uint64_t image_pixels,
                          std::size_t bpp);

// The same for a message with colors, weights and packing.
template <class M>
void pack_pixels(M& m, std::uint8_t how) {
  pack_pixels(m.colors, m.weights, m.packing, how);
}
template <class M>
void deflate_pixels(M& m) {
  pack_pixels(m, kDeflated);
}
template <class M>
std::string unpack_pixels(M& m, std::size_t color_bytes, std::size_t weight_bytes) {
  return unpack_pixels(m.colors, m.weights, m.packing, color_bytes, weight_bytes);
}

}  // namespace vrc::proto
