// The process's peak resident memory, for the statistics: `vrc render`'s, and
// each daemon's in a job's stats.json (a slave holds only the bricks it needs).
#pragma once

#include <cstdint>

namespace vrc {

// The most resident memory this process has had since it started, in bytes
// (getrusage's ru_maxrss): anonymous and file-backed pages alike, so a
// memory-mapped volume counts as far as it was read.
std::uint64_t peak_rss_bytes();

}  // namespace vrc
