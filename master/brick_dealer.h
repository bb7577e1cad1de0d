// The initial distribution: before a job's first frame the master, the
// source of the data, deals the bricks out as slabs matched to the slaves'
// image bands, so most rays start with their data at hand.
#pragma once

#include <cstdint>
#include <vector>

#include "common/frame_setup.h"
#include "proto/messages.h"

namespace vrc::master {

// For each brick, the position (in neighbour order) of the slave whose band
// its centre projects into, or -1 for bricks the transfer function makes
// transparent: those are never sent ("leave out what a scene does not need").
std::vector<int> deal_bricks(const FrameSetup& frame, const std::vector<proto::PixelRange>& bands);

}  // namespace vrc::master
