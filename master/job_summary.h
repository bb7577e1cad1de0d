// The one line a long-running master logs at a job's end: what a person
// watching the cluster's log wants of it (frames, time, balance, bytes
// moved) without reading its stats.json. Fed frame by frame as they go out.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "proto/messages.h"

namespace vrc::master {

class JobSummary {
 public:
  // A delivered frame: its wall time, the statistics of the slaves that
  // reported, and the bytes of its results as they came.
  void add_frame(std::uint32_t frame, double wall_s, const std::map<proto::SlaveId, proto::SlaveFrameStats>& stats,
                 std::uint64_t result_bytes);
  // "35 frames in 1.92 s (frame 1 0.105 s, later ones 0.053 s median), load imbalance 1.04 ..."
  std::string line() const;

  std::uint32_t frames() const { return frames_; }
  // The median over frames 2.. of the busiest slave's busy time over the mean
  // (frame 1 is split evenly, with nothing to go by); 0 without such frames.
  double median_imbalance() const;

 private:
  std::uint32_t frames_ = 0;
  double wall_s_ = 0, first_wall_s_ = 0;
  std::vector<double> later_walls_, imbalances_;
  std::uint64_t result_bytes_ = 0, slave_bytes_ = 0, master_bytes_ = 0;
};

}  // namespace vrc::master
