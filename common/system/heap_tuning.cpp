#include "common/system/heap_tuning.h"

#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>

namespace vrc {

namespace {
// The heap's first stretch, advised for huge pages: address space only until
// it is used, and freed at once (the trim threshold keeps it in the heap),
// so later allocations are carved from it. Past it the heap grows as usual.
constexpr std::size_t kHugeHeapBytes = std::size_t{256} << 20;
constexpr std::uintptr_t kPage = 4096;  // madvise's unit; the kernel puts huge pages on the 2 MiB-aligned parts
}  // namespace

void keep_freed_memory_in_heap() {
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  void* p = std::malloc(kHugeHeapBytes);
  if (!p) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kPage - 1) & ~(kPage - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + kHugeHeapBytes) & ~(kPage - 1);
  // Where the kernel has no transparent huge pages this fails and changes nothing.
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  std::free(p);
}

}  // namespace vrc
