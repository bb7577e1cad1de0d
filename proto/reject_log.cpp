#include "reject_log.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace vrc::proto {

void RejectLog::reject(double now, std::string_view what, Refusal why) {
  ++total_;
  ++by_reason_[static_cast<std::size_t>(why)];
  if (now < last_logged_ + interval_s_) {
    ++held_back_;
    return;
  }
  spdlog::warn("{}: rejected {} ({}; {} rejected in all, {} not logged since the last line)", who_,
               printable(what, 400), refusal_name(why), total_, held_back_);
  last_logged_ = now;
  held_back_ = 0;
}

std::map<std::string, std::uint64_t> refusals_since(const RefusalCounts& before, const RefusalCounts& now) {
  std::map<std::string, std::uint64_t> out;
  for (std::size_t i = 0; i < now.size(); ++i)
    if (now[i] > before[i]) out[kRefusalNames[i]] = now[i] - before[i];
  return out;
}

std::string printable(std::string_view peer_text, std::size_t max_chars) {
  std::string out;
  for (const char c : peer_text) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f && c != '\\') out += c;
    else out += fmt::format("\\x{:02x}", u);
  }
  return out;
}

bool RateLimit::allow(double now, std::uint64_t& held_back) {
  if (now >= window_ + interval_s_) {
    window_ = now;
    in_window_ = 0;
  }
  if (in_window_ >= burst_) {
    ++held_back_;
    return false;
  }
  ++in_window_;
  held_back = std::exchange(held_back_, 0);
  return true;
}

}  // namespace vrc::proto
