// What a submitted job must satisfy before the master queues it: sane
// numbers, the configured limits (common/config/limits.h), and, once its dataset is
// loaded, that every message the job will need fits through the sockets, so a
// job that cannot run is refused at once instead of stalling. Each check
// throws ProtocolError with the reason the client is given.
#pragma once

#include "common/config/limits.h"
#include "common/volume/bricks.h"
#include "proto/messages.h"

namespace vrc::master {

// Before loading anything: image size, frames, camera numbers, brick size,
// and that a frame's delivery fits one message with `slaves` slaves (those
// known at submission; start_frame caps later frames' by the same measure).
void check_submission(const proto::SubmitJob& m, const Limits& limits, std::size_t slaves);
// The largest FrameDelivery of the job with `slaves` slaves in a frame.
std::uint64_t delivery_bytes(const proto::SubmitJob& m, std::size_t slaves);
// After loading, before bricking: the bricks' count and their bytes with
// ghosts (Limits::max_bricks, max_volume_bytes), so that a tiny brick size
// is refused before it builds gigabytes of bricks.
void check_bricking(const std::string& path, const Volume& volume, int brick_size, const Limits& limits);
// The longest message the master must take: a job's submission (its
// azimuths, up to max_frames, and transfer function), a slave's statistics
// (its bricks, up to max_bricks) or a result (kMaxResultPixels). Its socket
// refuses anything longer, so a peer that has not even said Hello cannot make
// it buffer max_message_bytes a connection.
std::uint64_t master_inbound_bytes(const Limits& limits);
// After loading: the dataset's size, its bricks and its JobSetup as
// messages. Returns the dataset's metadata as every slave's JobSetup carries
// it (its tables deflated once for all of them).
proto::VolumeMetaMsg check_dataset(const proto::SubmitJob& m, const BrickedVolume& volume, const Limits& limits);

}  // namespace vrc::master
