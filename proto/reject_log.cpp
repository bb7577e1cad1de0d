#include "reject_log.h"

#include <spdlog/spdlog.h>

namespace vrc::proto {

void RejectLog::reject(double now, std::string_view what) {
  ++total_;
  if (now < last_logged_ + interval_s_) {
    ++held_back_;
    return;
  }
  spdlog::warn("{}: rejected {} ({} rejected in all, {} not logged since the last line)", who_, what, total_,
               held_back_);
  last_logged_ = now;
  held_back_ = 0;
}

}  // namespace vrc::proto
