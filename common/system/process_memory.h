// The process's memory: its peak, for the statistics (`vrc render`'s, and
// each daemon's in a job's stats.json), and pages handed back as soon as a
// large buffer's front is done with (bricking a dataset of gigabytes).
#pragma once

#include <cstddef>
#include <cstdint>

namespace vrc {

// The most resident memory this process has had since it started, in bytes
// (getrusage's ru_maxrss).
std::uint64_t peak_rss_bytes();

// Hands the whole pages within [p, p + n) back to the system
// (madvise(MADV_DONTNEED)). They stay mapped, and read as zeros if read
// again: only for heap memory that will not be read again before it is freed.
void discard_pages(std::byte* p, std::size_t n);

}  // namespace vrc
