// Rejected input, logged at most once a second however fast a peer sends it
// (DESIGN.md, invariant 4): each line names what was refused and how many
// rejections the log held back since the last one. Sans-IO: the caller gives
// the time, so the state machines use their own clock.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace vrc::proto {

class RejectLog {
 public:
  // `who` starts each line: "master", "slave slave-2", ...
  explicit RejectLog(std::string who, double interval_s = 1.0) : who_(std::move(who)), interval_s_(interval_s) {}

  void reject(double now, std::string_view what);
  std::uint64_t total() const { return total_; }

 private:
  std::string who_;
  double interval_s_;
  double last_logged_ = -1e300;
  std::uint64_t total_ = 0, held_back_ = 0;
};

}  // namespace vrc::proto
