#include <doctest/doctest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/system/heap_tuning.h"

namespace {
// The VmFlags line of the mapping in /proc/self/smaps that holds `p`, or "" if none does.
std::string vm_flags_of(const void* p) {
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= at && at < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

bool huge_pages_on_request() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(f, mode);
  return mode.find("[always]") != std::string::npos || mode.find("[madvise]") != std::string::npos;
}
}  // namespace

TEST_CASE("the heap keeps what is freed, in a stretch advised for huge pages") {
  vrc::keep_freed_memory_in_heap();
  // A frame's worth of buffers, allocated after: from the heap, not mapped on
  // their own, and, freed and asked for again, from the same memory.
  auto* frame = new std::vector<char>(8 << 20, 1);
  const void* first = frame->data();
  // Its middle: the stretch begins at the first whole page after malloc's header.
  const std::string flags = vm_flags_of(frame->data() + frame->size() / 2);
  REQUIRE_FALSE(flags.empty());
  if (huge_pages_on_request()) CHECK_MESSAGE(flags.find(" hg") != std::string::npos, flags);
  else MESSAGE("this kernel gives no transparent huge pages on request; the advice is not checked");
  delete frame;
  std::vector<char> again(8 << 20, 2);
  CHECK(static_cast<const void*>(again.data()) == first);
}
