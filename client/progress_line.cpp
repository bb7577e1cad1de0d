#include "progress_line.h"

#include <algorithm>
#include <cstdio>

namespace vrc::cli {

ProgressLine::ProgressLine(int total_frames, bool tty) : total_(std::max(1, total_frames)), tty_(tty) {}

void ProgressLine::status(const std::string& text) {
  finish();
  std::fprintf(stderr, "%s\n", text.c_str());
  std::fflush(stderr);
}

void ProgressLine::frame_done(int frame, double seconds, const std::string& path) {
  if (!tty_) {
    std::fprintf(stderr, "frame %d/%d  %.3f s  %s\n", frame, total_, seconds, path.c_str());
    return;
  }
  constexpr int kBar = 30;
  const int filled = std::clamp(frame * kBar / total_, 0, kBar);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kBar, '.');
  std::fprintf(stderr, "\r\033[K[%s] frame %d/%d  last %.3f s", bar.c_str(), frame, total_, seconds);
  std::fflush(stderr);
  open_ = true;
}

void ProgressLine::finish() {
  if (open_) std::fputc('\n', stderr);
  open_ = false;
}

}  // namespace vrc::cli
