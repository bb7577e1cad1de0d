#include "progress_line.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vrc::cli {

std::string plural(std::uint64_t n, const char* word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

ProgressLine::ProgressLine(int total_frames, bool tty) : total_(std::max(1, total_frames)), tty_(tty) {}

void ProgressLine::status(const std::string& text) {
  finish();
  std::fprintf(stderr, "%s\n", text.c_str());
  std::fflush(stderr);
}

namespace {
// 0:07, 12:30, 1:02:03.
std::string clock_text(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
}
}  // namespace

std::string ProgressLine::terminal_text(int frame, int total, double last_s, double elapsed_s, double rendering_s) {
  constexpr int kBar = 30;
  total = std::max(1, total);
  const int filled = std::clamp(frame * kBar / total, 0, kBar);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kBar, '.');
  const int left = std::max(0, total - frame);
  const double eta = frame > 1 ? rendering_s / (frame - 1) * left : last_s * left;
  std::string text =
      fmt::format("[{}] frame {}/{}  last {:.3f} s  {} elapsed", bar, frame, total, last_s, clock_text(elapsed_s));
  if (left > 0) text += ", about " + clock_text(eta) + " left";
  return text;
}

void ProgressLine::frame_done(int frame, double seconds, const std::string& path) {
  if (!tty_) {
    std::fprintf(stderr, "frame %d/%d  %.3f s  %s\n", frame, total_, seconds, path.c_str());
    return;
  }
  const Clock::time_point now = Clock::now();
  if (frame <= 1 || first_frame_ == Clock::time_point{}) first_frame_ = now;
  const auto since = [now](Clock::time_point t) { return std::chrono::duration<double>(now - t).count(); };
  std::fprintf(stderr, "\r\033[K%s", terminal_text(frame, total_, seconds, since(start_), since(first_frame_)).c_str());
  std::fflush(stderr);
  open_ = true;
}

void ProgressLine::finish() {
  if (open_) std::fputc('\n', stderr);
  open_ = false;
}

}  // namespace vrc::cli
