// The initial distribution: before a job's first frame the master, the
// source of the data, deals the bricks out as slabs matched to the slaves'
// image bands, so most rays start with their data at hand.
#pragma once

#include <cstdint>
#include <vector>

#include "common/render/frame_setup.h"
#include "proto/messages.h"

namespace vrc::master {

// For each band (slave position in neighbour order), the bricks whose centre
// projects into it, in the order its rays are likely to need them: by the
// first image row of the band the brick's box covers, then front to back.
// The slave starts computing before its bricks arrive, so the first it needs
// should come first. Bricks the transfer function makes transparent are in
// no list: they are never sent ("leave out what a scene does not need").
std::vector<std::vector<BrickId>> deal_bricks(const FrameSetup& frame, const std::vector<proto::PixelRange>& bands);

}  // namespace vrc::master
