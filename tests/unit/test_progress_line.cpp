// The orbit's progress line on a terminal: bar, frame, times, and an estimate of what is left.
#include <doctest/doctest.h>

#include "client/progress_line.h"

using vrc::cli::ProgressLine;

TEST_CASE("the progress line: elapsed time, and what is left at the pace since frame 1") {
  // Frame 1 alone: the last frame's time for each frame to come.
  CHECK(ProgressLine::terminal_text(1, 10, 0.5, 2.0, 0.0) ==
        "[###...........................] frame 1/10  last 0.500 s  0:02 elapsed, about 0:05 left");
  // Frames 2..5 took 8 s: 2 s a frame for the 5 to come.
  CHECK(ProgressLine::terminal_text(5, 10, 2.0, 70.0, 8.0) ==
        "[###############...............] frame 5/10  last 2.000 s  1:10 elapsed, about 0:10 left");
  // Hours, and nothing left at the end.
  CHECK(ProgressLine::terminal_text(10, 10, 1.0, 3723.0, 9.0) ==
        "[##############################] frame 10/10  last 1.000 s  1:02:03 elapsed");
}
