#include "common/system/peak_memory.h"

#include <sys/resource.h>

namespace vrc {

std::uint64_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024;
}

}  // namespace vrc
