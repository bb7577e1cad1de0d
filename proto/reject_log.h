// Rejected input, logged at most once a second however fast a peer sends it
// (DESIGN.md, invariant 4): each line names what was refused and how many
// rejections the log held back since the last one. Counted by reason
// (refusal.h). Sans-IO: the caller gives the time, so the state machines use
// their own clock.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>

#include "refusal.h"

namespace vrc::proto {

using RefusalCounts = std::array<std::uint64_t, static_cast<std::size_t>(Refusal::kCount)>;

class RejectLog {
 public:
  // `who` starts each line: "master", "slave slave-2", ...
  explicit RejectLog(std::string who, double interval_s = 1.0) : who_(std::move(who)), interval_s_(interval_s) {}

  // `what` may quote a peer's text: control characters in it are escaped.
  void reject(double now, std::string_view what, Refusal why);
  std::uint64_t total() const { return total_; }
  std::uint64_t count(Refusal why) const { return by_reason_[static_cast<std::size_t>(why)]; }
  const RefusalCounts& counts() const { return by_reason_; }

 private:
  std::string who_;
  double interval_s_;
  double last_logged_ = -1e300;
  std::uint64_t total_ = 0, held_back_ = 0;
  RefusalCounts by_reason_{};
};

// A log line's share of a peer's text: printable ASCII as it is, anything
// else (escape sequences, newlines that would forge a line, bytes of other
// encodings) as \xNN, and at most `max_chars` of it.
std::string printable(std::string_view peer_text, std::size_t max_chars = 200);

// The reasons counted in `now` beyond `before`, by name (the statistics' and
// `vrc status`'s "rejected"): none where nothing more was refused.
std::map<std::string, std::uint64_t> refusals_since(const RefusalCounts& before, const RefusalCounts& now);

// At most `burst` lines per `interval_s` for an event that a peer can repeat
// at will ("late pixels dropped", "joined"): a line says how many were held
// back before it.
class RateLimit {
 public:
  explicit RateLimit(double interval_s = 1.0, std::uint32_t burst = 1) : interval_s_(interval_s), burst_(burst) {}
  // True if this event may be logged now; `held_back` is then the number of
  // events suppressed since the last logged one.
  bool allow(double now, std::uint64_t& held_back);

 private:
  double interval_s_;
  std::uint32_t burst_;
  double window_ = -1e300;
  std::uint32_t in_window_ = 0;
  std::uint64_t held_back_ = 0;
};

}  // namespace vrc::proto
