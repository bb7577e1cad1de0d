// What a cluster accepts: from clients (the master refuses a job past these,
// with the reason) and off the wire (every socket refuses a longer message).
// The defaults keep one job, or one message, from taking a machine's memory;
// the config's [limits] and VRC_MAX_* change them (README: Config).
#pragma once

#include <cstdint>

namespace vrc {

struct Limits {
  std::uint64_t max_image_pixels = std::uint64_t{8} << 20;     // width x height of a job's frames
  std::uint32_t max_frames = 100000;                           // frames of one job
  std::uint64_t max_volume_bytes = std::uint64_t{4} << 30;     // voxel bytes of a dataset the master loads
  std::uint64_t max_message_bytes = std::uint64_t{256} << 20;  // ZMQ_MAXMSGSIZE of every socket
  std::uint32_t max_jobs_per_client = 4;                       // queued or running, per client connection
  // Bricks of a job's dataset at its brick size, checked before any is built:
  // a brick carries 3 voxels of ghosts a side, so tiny bricks multiply the
  // volume (at --brick-size 1, 64 times) and every brick costs bookkeeping.
  std::uint32_t max_bricks = 1 << 18;
};

}  // namespace vrc
