// Keeps freed memory in the process's heap.
//
// Every frame allocates and frees megabytes (results, encoded messages,
// delivered frames). Above glibc's default threshold those go back to the
// kernel at once and fault in again, page by page, on the next frame, on
// the cores that should be rendering.
#pragma once

#include <malloc.h>

namespace vrc {

inline void keep_freed_memory_in_heap() {
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace vrc
