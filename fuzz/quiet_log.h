// The state machines log what they refuse; a fuzz run formats every line (so
// formatting is fuzzed too) but writes none of them.
#pragma once

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <memory>

namespace vrc::fuzz {

inline void quiet_log() {
  static const bool done = [] {
    spdlog::set_default_logger(
        std::make_shared<spdlog::logger>("fuzz", std::make_shared<spdlog::sinks::null_sink_mt>()));
    spdlog::set_level(spdlog::level::trace);
    return true;
  }();
  (void)done;
}

}  // namespace vrc::fuzz
