// Progress of an orbit on stderr: on a terminal one line that updates in
// place (a bar, frame i/N, the last frame's time, the time since the job
// began and an estimate of what is left); otherwise, for logs and pipes, one
// line per frame.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace vrc::cli {

// "1 frame", "3 frames": counts in the progress lines and messages.
std::string plural(std::uint64_t n, const char* word);

class ProgressLine {
 public:
  // `tty`: whether stderr is a terminal (isatty(2)).
  ProgressLine(int total_frames, bool tty);
  ~ProgressLine() { finish(); }
  void status(const std::string& text);  // a line of its own, e.g. "job 1 accepted"
  void frame_done(int frame, double seconds, const std::string& path);
  // Ends an open terminal line so what follows starts on its own.
  void finish();

  // The terminal line after `frame` of `total` frames, `elapsed_s` into the
  // job and `rendering_s` since frame 1 was in (the estimate: the frames
  // since then at their pace; before, the last frame's time for each).
  static std::string terminal_text(int frame, int total, double last_s, double elapsed_s, double rendering_s);

 private:
  using Clock = std::chrono::steady_clock;
  int total_;
  bool tty_;
  bool open_ = false;
  Clock::time_point start_ = Clock::now(), first_frame_{};
};

}  // namespace vrc::cli
