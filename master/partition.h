// The master's image-space decomposition: contiguous scanline ranges, one per
// slave in neighbour order.
#pragma once

#include <cstdint>
#include <vector>

#include "proto/messages.h"

namespace vrc::master {

// Frame 1: equal ranges, the last taking the remainder (40000 over 3: 13333, 13333, 13334).
std::vector<proto::PixelRange> equal_ranges(std::uint32_t pixels, std::size_t slaves);

// Later frames (view coherence): ranges of equal total weight, where a pixel's
// weight is its cost in the previous frame. Every range keeps at least one
// pixel while there are pixels enough.
std::vector<proto::PixelRange> weighted_ranges(const std::vector<std::uint32_t>& weights, std::size_t slaves);

// Ranges whose sizes follow `shares` (non-negative, in any unit: range i gets
// shares[i] / their sum of the pixels), each keeping at least one pixel while
// there are pixels enough; no shares at all: equal ranges. The Equalizer-style
// split that bench/scale compares with the paper's.
std::vector<proto::PixelRange> proportional_ranges(std::uint32_t pixels, const std::vector<double>& shares);

}  // namespace vrc::master
