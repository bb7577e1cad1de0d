// The master's one line at a job's end.
#include <doctest/doctest.h>

#include "master/job_summary.h"

using vrc::master::JobSummary;
using vrc::proto::SlaveFrameStats;

namespace {
SlaveFrameStats busy(double s, std::uint64_t received, std::uint64_t from_master) {
  SlaveFrameStats st;
  st.busy_s = s;
  st.bytes_received = received;
  st.bytes_from_master = from_master;
  return st;
}
}  // namespace

TEST_CASE("a job's summary: frames and time, the median imbalance of frames 2.., bytes by where they came from") {
  JobSummary j;
  // Frame 1 (split evenly) is far out of balance and does not count.
  j.add_frame(1, 0.5, {{1, busy(0.4, 3'000'000, 3'000'000)}, {2, busy(0.1, 1'000'000, 1'000'000)}}, 800'000);
  j.add_frame(2, 0.2, {{1, busy(0.11, 500'000, 0)}, {2, busy(0.09, 0, 0)}}, 800'000);        // 1.10
  j.add_frame(3, 0.3, {{1, busy(0.10, 0, 0)}, {2, busy(0.10, 200'000, 100'000)}}, 800'000);  // 1.00
  j.add_frame(4, 0.25, {{1, busy(0.15, 0, 0)}, {2, busy(0.05, 0, 0)}}, 800'000);             // 1.50
  CHECK(j.frames() == 4);
  CHECK(j.median_imbalance() == doctest::Approx(1.10));
  const std::string line = j.line();
  CAPTURE(line);
  CHECK(line.find("4 frames in 1.25 s") == 0);
  CHECK(line.find("frame 1 0.500 s, later ones 0.250 s median") != std::string::npos);
  CHECK(line.find("load imbalance 1.10 (median of frames 2..; worst 1.50)") != std::string::npos);
  CHECK(line.find("bricks 600 kB between slaves and 4.1 MB from the master, results 3.2 MB") != std::string::npos);
}

TEST_CASE("a one-frame job's summary has no later frames and no imbalance to show") {
  JobSummary j;
  j.add_frame(1, 0.5, {{1, busy(0.4, 0, 0)}}, 1000);
  const std::string line = j.line();
  CHECK(line.find("1 frame in 0.50 s, bricks") == 0);
  CHECK(j.median_imbalance() == 0);
}
