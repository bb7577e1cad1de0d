// vrc orbit --video and vrc render --frames --video: the video's frames are
// the PNGs on disk, each within the stated PSNR (the real CT, real daemons).
#include <doctest/doctest.h>

#include "common/image/image_read.h"
#include "tests/support/data_files.h"
#include "tests/support/integration_process.h"
#include "tests/support/video_read.h"
#include "tests/support/volume_files.h"

using namespace vrc;

namespace {
// Frames frame_0001.png ... of `dir` against the video's, in order.
void check_video_shows(const std::string& video, const std::string& dir, std::size_t frames, double bound) {
  const test::DecodedVideo v = test::read_video(video);
  REQUIRE(v.frames.size() == frames);
  double worst = 1e9;
  for (std::size_t i = 0; i < frames; ++i) {
    int w = 0, h = 0;
    const auto png = read_rgb8(fmt::format("{}/frame_{:04d}.png", dir, i + 1), &w, &h);
    REQUIRE(w == v.width);
    REQUIRE(h == v.height);
    worst = std::min(worst, test::psnr(png, v.frames[i]));
  }
  MESSAGE(video, ": ", frames, " frames, the worst ", worst, " dB from its PNG");
  CHECK(worst >= bound);
}
}  // namespace

TEST_CASE("vrc orbit --video: an MP4 of the frames on disk; vrc render --frames --video: a GIF and a WebM") {
  const std::string ct = test::data_file("cranium/cranium.nhdr");
  test::TempDir dir;
  const auto orbit = test::run({VRC_BIN, "orbit", ct, "--local", "2", "--frames", "8", "--size", "160x120",
                                "--orientation-marker", "--out", dir.file("orbit"), "--video", dir.file("orbit.mp4")},
                               120);
  REQUIRE_MESSAGE(orbit.exit_code == 0, orbit.err);
  CHECK(orbit.out.find("wrote " + dir.file("orbit.mp4") + " (24 frames a second)") != std::string::npos);
  check_video_shows(dir.file("orbit.mp4"), dir.file("orbit"), 8, 35.0);
  for (const auto& [name, bound] : {std::pair{"render.gif", 25.0}, {"render.webm", 35.0}}) {
    const auto render = test::run({VRC_BIN, "render", ct, "--frames", "4", "--size", "96x64", "--out",
                                   dir.file("render"), "--video", dir.file(name), "--fps", "10"},
                                  120);
    REQUIRE_MESSAGE(render.exit_code == 0, render.err);
    check_video_shows(dir.file(name), dir.file("render"), 4, bound);
  }
}
