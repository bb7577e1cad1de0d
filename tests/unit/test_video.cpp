// Videos through the FFmpeg module (common/image/video_write.h), decoded
// back: every frame there, of the right size, close to what went in.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "common/image/video_write.h"
#include "tests/support/video_read.h"
#include "tests/support/volume_files.h"

using namespace vrc;

namespace {
// Frames like a render's: a dark background, a soft disc that moves, a ramp.
std::vector<std::vector<std::uint8_t>> moving_disc(int w, int h, int n) {
  std::vector<std::vector<std::uint8_t>> frames;
  for (int f = 0; f < n; ++f) {
    std::vector<std::uint8_t> rgb(std::size_t{3} * w * h);
    const double cx = w * (0.3 + 0.4 * f / n), cy = h * 0.5, r = h * 0.3;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double d = std::hypot(x - cx, y - cy) / r;
        const double v = d < 1 ? 1 - d * d : 0;
        std::uint8_t* p = &rgb[3 * (std::size_t{1} * y * w + x)];
        p[0] = static_cast<std::uint8_t>(20 + 200 * v);
        p[1] = static_cast<std::uint8_t>(20 + 180 * v + 30.0 * x / w);
        p[2] = static_cast<std::uint8_t>(30 + 120 * v);
      }
    frames.push_back(std::move(rgb));
  }
  return frames;
}
}  // namespace

TEST_CASE("MP4, WebM and GIF: every frame decodes back, of its size, within the stated PSNR") {
  const int w = 96, h = 64, n = 7;
  const auto frames = moving_disc(w, h, n);
  test::TempDir dir;
  // H.264 at CRF 18 and VP9 at CRF 24 keep colour at half resolution; GIF has 3-3-2 bits of colour, dithered.
  for (const auto& [name, codec, bound] :
       {std::tuple{"v.mp4", "h264", 35.0}, {"v.webm", "vp9", 32.0}, {"v.gif", "gif", 18.0}}) {
    const std::string label = name;
    CAPTURE(label);
    const std::string path = dir.file(name);
    VideoWriter video(path, w, h, 24);
    for (const auto& f : frames) video.add(f.data());
    video.close();
    const test::DecodedVideo back = test::read_video(path);
    CHECK(back.codec == codec);
    CHECK(back.width == w);
    CHECK(back.height == h);
    REQUIRE(back.frames.size() == frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const double db = test::psnr(frames[i], back.frames[i]);
      CAPTURE(i);
      CAPTURE(db);
      CHECK(db >= bound);
    }
  }
}

TEST_CASE("a video's name and size are checked before anything is written") {
  CHECK(video_refusal("a.mp4", 64, 48).empty());
  CHECK(video_refusal("a.gif", 63, 47).empty());
  CHECK(video_refusal("a.mov", 64, 48) == "a.mov: a video is .mp4 (H.264), .webm (VP9) or .gif");
  CHECK(video_refusal("a.webm", 63, 48) ==
        "a.webm: H.264 and VP9 need an even width and height, not 63x48 (or write a .gif)");
  CHECK_THROWS_WITH(VideoWriter("a.avi", 64, 48, 24), "a.avi: a video is .mp4 (H.264), .webm (VP9) or .gif");
  test::TempDir dir;
  CHECK_THROWS_WITH_AS(VideoWriter(dir.file("none/a.mp4"), 64, 48, 24), doctest::Contains("cannot create it"),
                       std::runtime_error);
}
