// Progress of an orbit on stderr: on a terminal one line that updates in
// place (a bar, frame i/N, the last frame's time); otherwise, for logs and
// pipes, one line per frame.
#pragma once

#include <string>

namespace vrc::cli {

class ProgressLine {
 public:
  // `tty`: whether stderr is a terminal (isatty(2)).
  ProgressLine(int total_frames, bool tty);
  ~ProgressLine() { finish(); }
  void status(const std::string& text);  // a line of its own, e.g. "job 1 accepted"
  void frame_done(int frame, double seconds, const std::string& path);
  // Ends an open terminal line so what follows starts on its own.
  void finish();

 private:
  int total_;
  bool tty_;
  bool open_ = false;
};

}  // namespace vrc::cli
