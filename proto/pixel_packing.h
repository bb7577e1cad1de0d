// Pixels deflated for the wire (zlib, level 1): a result's or a delivered
// frame's colours and weights. On a slow link the pixels set the frame time
// (at 100 Mbit/s a 256x256 8-bit RGB frame's delivery alone takes 26 ms of
// the master's link, which the next frame's work queues behind), and a
// rendered frame's background and its weights' runs of equal cost deflate
// some 6 times. Inflating checks the exact size the message promises, so a
// lying peer cannot make the receiver allocate more than a plain message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "messages.h"

namespace vrc::proto {

// ComputationResult::packing, FrameDelivery::packing
inline constexpr std::uint8_t kPlain = 0, kDeflated = 1;

// Deflates `colors` and `weights` in place; `packing` becomes kDeflated.
void deflate_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing);
// Inflates them back to `color_bytes` and `weight_bytes` bytes; an error
// text if they are not exactly that, or not zlib. Plain ones are left alone.
std::string inflate_pixels(std::vector<char>& colors, std::vector<char>& weights, std::uint8_t& packing,
                           std::size_t color_bytes, std::size_t weight_bytes);

// A result's colours and weights inflated to what its ranges hold in an
// image of `image_pixels` pixels of `bpp` bytes: an error text if it claims
// more pixels than the image, weights of another width, or does not inflate
// to exactly that. Plain ones are left alone.
std::string inflate_result(ComputationResult& r, std::uint64_t image_pixels, std::size_t bpp);

// The same for a message with colors, weights and packing.
template <class M>
void deflate_pixels(M& m) {
  deflate_pixels(m.colors, m.weights, m.packing);
}
template <class M>
std::string inflate_pixels(M& m, std::size_t color_bytes, std::size_t weight_bytes) {
  return inflate_pixels(m.colors, m.weights, m.packing, color_bytes, weight_bytes);
}

}  // namespace vrc::proto
