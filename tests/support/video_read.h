// Videos decoded back, for the tests: every frame as 8-bit RGB, with FFmpeg
// (the one test file that includes it), and the PSNR between two frames.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vrc::test {

struct DecodedVideo {
  int width = 0, height = 0;
  std::string codec;                              // "h264", "vp9", "gif"
  std::vector<std::vector<std::uint8_t>> frames;  // RGB, 3 bytes a pixel
};

// Throws std::runtime_error if the file does not decode.
DecodedVideo read_video(const std::string& path);

// Peak signal-to-noise ratio over R, G, B of two 8-bit images, in dB (infinite when equal).
double psnr(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b);

}  // namespace vrc::test
