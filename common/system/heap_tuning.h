// Keeps freed memory in the process's heap, backed by huge pages.
//
// Every frame allocates and frees megabytes (results, encoded messages,
// delivered frames). Above glibc's default threshold those go back to the
// kernel at once and fault in again, page by page, on the next frame, on
// the cores that should be rendering.
//
// And a page fault is dear on the virtual machines vrc runs on: 11-16 us a
// 4 KiB page on the development VM, against 0.6-1.5 us a 4 KiB page when
// the kernel fills a 2 MiB huge page at once. Transparent huge pages are
// usually enabled for memory that asks (the "madvise" mode), so the heap asks.
#pragma once

namespace vrc {

// Call first thing in main(), before the heap holds anything.
void keep_freed_memory_in_heap();

}  // namespace vrc
